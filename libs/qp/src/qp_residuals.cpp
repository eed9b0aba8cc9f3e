// Residuals, objective and termination tests, always measured on the original
// (unscaled) problem.
#include "qp_solver_impl.hpp"

#include <algorithm>
#include <cmath>

namespace ironflight::qp {

using detail::infNorm;
using detail::kInf;

// Support function of [l, u] in direction y (bounds that y does not load are skipped).
double QpSolver::Impl::support(const VectorXd& y) const {
  double s = 0.0;
  for (int i = 0; i < m; ++i) {
    if (y[i] > 0) s += y[i] * prob.u[i];
    else if (y[i] < 0) s += y[i] * prob.l[i];
  }
  return s;
}

VectorXd QpSolver::Impl::originalY(const VectorXd& z_scaled, double divisor) const {
  VectorXd y = VectorXd::Zero(m);
  for (int k = 0; k < mc; ++k) y[stacked_row[k]] += stacked_sign[k] * E[k] * z_scaled[k] / (c * divisor);
  return y;
}

QpSolver::Impl::Evaluation QpSolver::Impl::evaluate(const VectorXd& xs, const VectorXd& zs, double tau) const {
  Evaluation e;
  e.x = (D.array() * xs.array()).matrix() / tau;
  e.y = originalY(zs, tau);
  const VectorXd Px = Porig(e.x);
  const VectorXd Ax = prob.A * e.x;
  const VectorXd Aty = prob.A.transpose() * e.y;
  double proj_norm = 0.0;
  for (int i = 0; i < m; ++i) {
    const double v = Ax[i];
    const double proj = std::clamp(v, prob.l[i], prob.u[i]);
    e.pres = std::max(e.pres, std::abs(v - proj));
    proj_norm = std::max(proj_norm, std::abs(proj));
  }
  e.dres = infNorm(Px + prob.q + Aty);
  const double xPx = e.x.dot(Px);
  e.objective = 0.5 * xPx + prob.q.dot(e.x);
  const double dual_objective = -0.5 * xPx - support(e.y);
  e.gap = std::abs(e.objective - dual_objective);
  const double ea = set.eps_abs, er = set.eps_rel;
  const double tol_p = ea + er * std::max(infNorm(Ax), proj_norm);
  const double tol_d = ea + er * std::max({infNorm(Px), infNorm(Aty), infNorm(prob.q)});
  const double tol_g = ea + er * std::max(std::abs(e.objective), std::abs(dual_objective));
  e.converged = std::isfinite(e.pres) && std::isfinite(e.dres) && std::isfinite(e.gap) && e.pres <= tol_p &&
                e.dres <= tol_d && e.gap <= tol_g;
  e.score = std::max({e.pres / tol_p, e.dres / tol_d, e.gap / tol_g});
  if (!std::isfinite(e.score)) e.score = kInf;
  return e;
}

}  // namespace ironflight::qp
