// The interior-point iteration: starting point (cold or warm), residuals of the
// embedding, termination, Newton system with the τ elimination, Mehrotra
// predictor-corrector step.
#include "qp_solver_impl.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

namespace ironflight::qp {

using detail::infNorm;
using detail::kInf;

double QpSolver::Impl::maxStep(const VectorXd& s, const VectorXd& ds, const VectorXd& z, const VectorXd& dz, double tau,
                                double dtau, double kappa, double dkappa) const {
  double a = kInf;
  for (int k = 0; k < mc; ++k) {
    if (stacked_eq[k]) continue;
    if (ds[k] < 0) a = std::min(a, -s[k] / ds[k]);
    if (dz[k] < 0) a = std::min(a, -z[k] / dz[k]);
  }
  if (dtau < 0) a = std::min(a, -tau / dtau);
  if (dkappa < 0) a = std::min(a, -kappa / dkappa);
  return a;
}

QpResult QpSolver::Impl::run() {
  QpResult res;
  const auto t0 = std::chrono::steady_clock::now();
  factor_count = solve_count = 0;
  auto finish = [&](QpStatus st, const Evaluation& e, int iters, std::string msg) {
    res.status = st;
    res.x = e.x;
    res.y = e.y;
    res.objective = e.objective;
    res.primal_residual = e.pres;
    res.dual_residual = e.dres;
    res.duality_gap = e.gap;
    res.iterations = iters;
    res.factorizations = factor_count;
    res.kkt_solves = solve_count;
    res.message = std::move(msg);
    res.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  };
  if (!valid) {
    res.status = QpStatus::InvalidProblem;
    res.message = invalid_message;
    return res;
  }

  VectorXd x(n), s = VectorXd::Zero(mc), z = VectorXd::Zero(mc);
  double tau = 1.0, kappa = 1.0;
  VectorXd W(mc);
  Evaluation last;

  // ---- starting point
  if (has_warm) {
    x = (warm_x.array() / D.array()).matrix();
    const VectorXd Ax = Acs * x;
    const double margin = set.warm_start_margin;
    VectorXd s_raw(mc), z_raw(mc);
    for (int k = 0; k < mc; ++k) {
      const double yk = warm_y[stacked_row[k]];
      const double zk = c * (stacked_sign[k] > 0 ? yk : -yk) / E[k];  // original z = E z̃ / c
      s_raw[k] = bs[k] - Ax[k];
      z_raw[k] = zk;
      if (stacked_eq[k]) {
        s[k] = 0.0;
        z[k] = zk;
      } else {
        s[k] = std::max(s_raw[k], margin);
        z[k] = std::max(zk, margin);
      }
    }
    has_warm = false;
    // Active set of the warm-start point: if it is still the optimal one
    // (an MPC whose constraints did not switch since the last cycle), the
    // polishing solve on it gives the solution with one factorisation. It
    // is kept if it passes the termination tests (score <= 1, as a polished
    // interior-point iterate); otherwise the interior-point method runs
    // from the warm start as usual. The bar was a score of 1e-2 before: it
    // sent the MPC's throttle-boundary cycles to the interior point, whose
    // polishing then returned the very point it had refused.
    // Guess: a row the warm start loads stays active unless its slack is
    // above kWarmActivityRatio times its multiplier. The MPC's rate bounds
    // at node 0 move with the measured joints, so after a cycle they sit at
    // a clear slack although the new optimum presses on them again (s < z
    // missed them cycle after cycle on a recorded flight); multipliers of
    // inactive rows from an interior point (z ~ μ / s) stay far below.
    // Up to kWarmActiveSetRounds rounds: after the first they are bordered
    // solves on its factor, and the recorded flight's corrections come one
    // throttle segment at a time (releasing the bound of segment s exposes
    // the wrong-sign multiplier of segment s + 1). docs/qp.md.
    if (set.polish && set.warm_start_active_set) {
      Evaluation direct;
      direct.score = 1.0;  // polish() keeps its point only if its score is at most this
      if (polish(s_raw, z_raw, direct, kWarmActiveSetRounds, kWarmActivityRatio)) {
        return finish(QpStatus::Solved, direct, 0, "solved (active set of the warm start)");
      }
    }
  } else {
    for (int k = 0; k < mc; ++k) W[k] = stacked_eq[k] ? 0.0 : 1.0;
    if (!factorKkt(W)) {
      last.x = VectorXd::Zero(n);
      last.y = VectorXd::Zero(m);
      return finish(QpStatus::NumericalFailure, last, 0, "KKT factorisation failed at the starting point");
    }
    // Two regularised least-squares problems on the same factorisation
    // (as CVXOPT's conelp): primal  min ½xᵀPx + ½‖s‖², A_c x + s = b  and
    // dual  min ½‖z‖², P x + A_cᵀz + q = 0; then shift s, z into the cone.
    // Keeping q out of the primal solve avoids x ~ q/δ along directions
    // where P and A_c give no curvature (LPs, dual infeasible problems).
    VectorXd rhs(n + mc);
    rhs << VectorXd::Zero(n), bs;
    const VectorXd vp = solveKkt(W, rhs);
    rhs << -qs, VectorXd::Zero(mc);
    const VectorXd vd = solveKkt(W, rhs);
    x = vp.head(n);
    double min_s = kInf, min_z = kInf;
    for (int k = 0; k < mc; ++k) {
      if (stacked_eq[k]) {
        z[k] = vd[n + k];
        continue;
      }
      s[k] = -vp[n + k];
      z[k] = vd[n + k];
      min_s = std::min(min_s, s[k]);
      min_z = std::min(min_z, z[k]);
    }
    for (int k = 0; k < mc; ++k) {
      if (stacked_eq[k]) continue;
      if (min_s <= 1e-8) s[k] += 1.0 - min_s;
      if (min_z <= 1e-8) z[k] += 1.0 - min_z;
    }
  }

  int stalled = 0;
  for (int iter = 0;; ++iter) {
    // ---- residuals of the embedding (scaled)
    const VectorXd Px = Psym(x);
    const VectorXd rx = Px + AcTs * z + qs * tau;
    const VectorXd rz = Acs * x + s - bs * tau;
    const double xPx = x.dot(Px);
    const double rtau = qs.dot(x) + bs.dot(z) + kappa + xPx / tau;
    double sz = 0.0;
    for (int k = 0; k < mc; ++k) sz += stacked_eq[k] ? 0.0 : s[k] * z[k];
    const double mu = (sz + tau * kappa) / (m_nonneg + 1);

    if (!x.allFinite() || !z.allFinite() || !s.allFinite() || !std::isfinite(tau) || !std::isfinite(kappa)) {
      return finish(QpStatus::NumericalFailure, last, iter, "iterates became non-finite");
    }

    // ---- termination, always checked on the original problem
    last = evaluate(x, z, tau);
    if (set.verbose) {
      std::printf("iter %3d  obj % .6e  pres %.2e  dres %.2e  gap %.2e  mu %.2e  tau %.2e  kappa %.2e\n",
                  iter, last.objective, last.pres, last.dres, last.gap, mu, tau, kappa);
    }
    if (last.converged) {
      const bool polished = set.polish && polish(s, z, last);
      return finish(QpStatus::Solved, last, iter, polished ? "solved (polished)" : "solved");
    }
    VectorXd cert;
    // Certificates only emerge as τ → 0 with κ > 0; skipping the checks
    // while τ ≥ κ saves their matrix-vector products on feasible problems.
    const bool may_be_infeasible = tau < kappa;
    if (may_be_infeasible && primalInfeasible(z, cert)) {
      Evaluation e;
      e.x = VectorXd::Zero(n);
      e.y = cert;
      e.objective = std::numeric_limits<double>::quiet_NaN();
      e.pres = kInf;
      e.dres = infNorm(prob.A.transpose() * cert);
      e.gap = kInf;
      return finish(QpStatus::PrimalInfeasible, e, iter,
                    "primal infeasible: certificate y in result.y (A'y ~ 0, support of [l,u] along y < 0)");
    }
    if (may_be_infeasible && dualInfeasible(x, cert)) {
      Evaluation e;
      e.x = cert;
      e.y = VectorXd::Zero(m);
      e.objective = -kInf;
      e.pres = 0.0;
      e.dres = kInf;
      e.gap = kInf;
      return finish(QpStatus::DualInfeasible, e, iter,
                    "dual infeasible (unbounded below): descent direction in result.x (Px ~ 0, q'x < 0)");
    }
    // τ and κ both vanishing: the embedding is heading for its trivial
    // point (ill-posed or nearly infeasible problem, or numerical trouble);
    // neither a solution nor a certificate will follow.
    if (std::max(tau, kappa) < 1e-13) {
      return finish(QpStatus::NumericalFailure, last, iter,
                    "tau and kappa both vanished: ill-posed or nearly infeasible problem");
    }
    if (iter >= set.max_iterations) {
      return finish(QpStatus::IterationLimit, last, iter, "iteration limit reached before convergence");
    }
    if (set.time_limit_s > 0.0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > set.time_limit_s) {
      return finish(QpStatus::IterationLimit, last, iter, "time limit reached before convergence");
    }

    // ---- Newton system
    for (int k = 0; k < mc; ++k) W[k] = stacked_eq[k] ? 0.0 : s[k] / z[k];
    if (!factorKkt(W)) {
      return finish(QpStatus::NumericalFailure, last, iter, "KKT factorisation failed");
    }
    VectorXd rhs(n + mc);
    rhs << -qs, bs;
    const VectorXd v2 = solveKkt(W, rhs);
    const VectorXd v2x = v2.head(n), v2z = v2.tail(mc);
    const VectorXd qPx = qs + 2.0 * Px / tau;
    // Denominator of the τ elimination. Row 3 of the Newton system gives
    //   D = κ/τ + xᵀPx/τ² − (q + 2Px/τ)ᵀv2x − bᵀv2z
    // for whatever v2 the solve returned (so row 3 holds exactly). If
    // K v2 = [−q; b] holds it equals κ/τ + ‖v2x − x/τ‖²_P + v2zᵀWv2z > 0;
    // if rounding makes the first form non-positive, fall back to the
    // second form with the δ terms of K_δ (always positive).
    double denom = kappa / tau + xPx / (tau * tau) - qPx.dot(v2x) - bs.dot(v2z);
    if (!(denom > 0.0) || !std::isfinite(denom)) {
      const VectorXd w = v2x - x / tau;
      denom = kappa / tau + w.dot(Psym(w)) + nominalReg() * v2x.squaredNorm() +
              v2z.dot(((W.array() + nominalReg()) * v2z.array()).matrix());
    }

    // Direction for residual weight eta and complementarity targets rs (per row), rkappa.
    VectorXd dx, dz, ds(mc);
    double dtau = 0, dkappa = 0;
    auto direction = [&](double eta, const VectorXd& rs, double rkappa) {
      VectorXd r(n + mc);
      r.head(n) = -eta * rx;
      for (int k = 0; k < mc; ++k) r[n + k] = -eta * rz[k] + (stacked_eq[k] ? 0.0 : rs[k] / z[k]);
      const VectorXd v1 = solveKkt(W, r);
      dtau = (eta * rtau - rkappa / tau + qPx.dot(v1.head(n)) + bs.dot(v1.tail(mc))) / denom;
      dx = v1.head(n) + dtau * v2x;
      dz = v1.tail(mc) + dtau * v2z;
      for (int k = 0; k < mc; ++k) ds[k] = stacked_eq[k] ? 0.0 : -(rs[k] + s[k] * dz[k]) / z[k];
      dkappa = -(rkappa + kappa * dtau) / tau;
    };

    // Predictor (affine scaling).
    VectorXd rs(mc);
    for (int k = 0; k < mc; ++k) rs[k] = stacked_eq[k] ? 0.0 : s[k] * z[k];
    direction(1.0, rs, tau * kappa);
    const double alpha_aff = std::min(1.0, maxStep(s, ds, z, dz, tau, dtau, kappa, dkappa));
    const double sigma = std::pow(1.0 - alpha_aff, 3);
    // Corrector (centring + second-order term).
    for (int k = 0; k < mc; ++k)
      rs[k] = stacked_eq[k] ? 0.0 : s[k] * z[k] - sigma * mu + ds[k] * dz[k];
    const double rkappa = tau * kappa - sigma * mu + dtau * dkappa;
    direction(1.0 - sigma, rs, rkappa);
    const double alpha = std::min(1.0, 0.99 * maxStep(s, ds, z, dz, tau, dtau, kappa, dkappa));

    x += alpha * dx;
    z += alpha * dz;
    s += alpha * ds;
    tau += alpha * dtau;
    kappa += alpha * dkappa;

    stalled = alpha < 1e-10 ? stalled + 1 : 0;
    if (stalled >= 5) {
      last = evaluate(x, z, tau);
      return finish(QpStatus::NumericalFailure, last, iter + 1, "interior-point step length collapsed");
    }
  }
}

}  // namespace ironflight::qp
