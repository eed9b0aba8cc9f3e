// Infeasibility detection: certificates of primal and dual infeasibility from
// the iterate of the embedding (they emerge as τ → 0, see qp_solver_impl.hpp).
#include "qp_solver_impl.hpp"

#include <algorithm>
#include <cmath>

namespace ironflight::qp {

using detail::infNorm;
using detail::isFiniteBound;

// Primal infeasibility: y with support(y) < 0 and ‖Aᵀy‖₁ ≤ ε·(−support(y)).
// Then yᵀAx ≥ −‖Aᵀy‖₁‖x‖∞ > support(y) ≥ yᵀAx for every feasible x with
// ‖x‖∞ ≤ 1/ε: no feasible point exists in that box.
bool QpSolver::Impl::primalInfeasible(const VectorXd& zs, VectorXd& cert) const {
  VectorXd y = originalY(zs, 1.0);
  const double ny = infNorm(y);
  if (!(ny > 0) || !std::isfinite(ny)) return false;
  y /= ny;
  const double sup = support(y);
  if (!(sup < 0)) return false;
  const double aty = (prob.A.transpose() * y).lpNorm<1>();
  if (aty <= set.eps_infeasible * (-sup)) {
    cert = y;
    return true;
  }
  return false;
}

// Dual infeasibility: direction d with qᵀd < 0 and
// ‖P d‖₁ + ‖recession violation of A d‖∞ ≤ ε·(−qᵀd).
bool QpSolver::Impl::dualInfeasible(const VectorXd& xs, VectorXd& cert) const {
  VectorXd d = (D.array() * xs.array()).matrix();
  const double nd = infNorm(d);
  if (!(nd > 0) || !std::isfinite(nd)) return false;
  d /= nd;
  const double qd = prob.q.dot(d);
  if (!(qd < 0)) return false;
  const VectorXd Ad = prob.A * d;
  double viol = 0.0;
  for (int i = 0; i < m; ++i) {
    if (isFiniteBound(prob.u[i])) viol = std::max(viol, Ad[i]);
    if (isFiniteBound(prob.l[i])) viol = std::max(viol, -Ad[i]);
  }
  const double pd = Porig(d).lpNorm<1>();
  if (pd + viol <= set.eps_infeasible * (-qd)) {
    cert = d;
    return true;
  }
  return false;
}

}  // namespace ironflight::qp
