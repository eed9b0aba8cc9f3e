// The interior-point iteration: starting point (cold or warm), residuals of the
// embedding, termination, Newton system with the τ elimination, Mehrotra
// predictor-corrector step.
#include "qp_solver_impl.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <utility>

namespace ironflight::qp {

using detail::infNorm;
using detail::kInf;

QpResult QpSolver::Impl::run() {
  const Clock::time_point t0 = Clock::now();
  factor_count = solve_count = 0;
  refinement_stalled = false;
  small_primal_reg = true;
  if (!valid) {
    QpResult res;
    res.status = QpStatus::InvalidProblem;
    res.message = invalid_message;
    return res;
  }
  // A second solve on the same pattern shows that it is being reused (an MPC):
  // then the costlier nested-dissection ordering, which pays for itself after
  // a few solves, is tried once. A one-off solve keeps the AMD ordering of setup().
  if (++solves_on_pattern == 2) kkt.tryNestedDissection(Kp, Ki);

  Iterate pt;
  pt.x.resize(n);
  pt.s = VectorXd::Zero(mc);
  pt.z = VectorXd::Zero(mc);

  // ---- starting point
  if (has_warm) {
    VectorXd s_raw, z_raw;
    warmStartPoint(pt, s_raw, z_raw);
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
        return finish(t0, QpStatus::Solved, direct, 0, "solved (active set of the warm start)");
      }
    }
  } else if (!coldStartPoint(pt)) {
    Evaluation zero;
    zero.x = VectorXd::Zero(n);
    zero.y = VectorXd::Zero(m);
    return finish(t0, QpStatus::NumericalFailure, zero, 0, "KKT factorisation failed at the starting point");
  }
  return interiorPoint(pt, t0);
}

QpResult QpSolver::Impl::finish(Clock::time_point t0, QpStatus status, const Evaluation& e, int iters,
                                std::string message) const {
  QpResult res;
  res.status = status;
  res.x = e.x;
  res.y = e.y;
  res.objective = e.objective;
  res.primal_residual = e.pres;
  res.dual_residual = e.dres;
  res.duality_gap = e.gap;
  res.iterations = iters;
  res.factorizations = factor_count;
  res.kkt_solves = solve_count;
  res.message = std::move(message);
  res.solve_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return res;
}

void QpSolver::Impl::warmStartPoint(Iterate& pt, VectorXd& s_raw, VectorXd& z_raw) {
  pt.x = (warm_x.array() / D.array()).matrix();
  const VectorXd Ax = Acs * pt.x;
  const double margin = set.warm_start_margin;
  s_raw.resize(mc);
  z_raw.resize(mc);
  for (int k = 0; k < mc; ++k) {
    const double yk = warm_y[stacked_row[k]];
    const double zk = c * (stacked_sign[k] > 0 ? yk : -yk) / E[k];  // original z = E z̃ / c
    s_raw[k] = bs[k] - Ax[k];
    z_raw[k] = zk;
    if (stacked_eq[k]) {
      pt.s[k] = 0.0;
      pt.z[k] = zk;
    } else {
      pt.s[k] = std::max(s_raw[k], margin);
      pt.z[k] = std::max(zk, margin);
    }
  }
  has_warm = false;
}

bool QpSolver::Impl::coldStartPoint(Iterate& pt) {
  VectorXd W(mc);
  for (int k = 0; k < mc; ++k) W[k] = stacked_eq[k] ? 0.0 : 1.0;
  if (!factorKkt(W)) return false;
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
  pt.x = vp.head(n);
  VectorXd &s = pt.s, &z = pt.z;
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
  return true;
}

QpResult QpSolver::Impl::interiorPoint(Iterate& pt, Clock::time_point t0) {
  VectorXd W(mc);
  Evaluation last;
  int stalled = 0;
  for (int iter = 0;; ++iter) {
    // ---- residuals of the embedding (scaled)
    const EmbeddingResiduals r = embeddingResiduals(pt);
    if (!pt.x.allFinite() || !pt.z.allFinite() || !pt.s.allFinite() || !std::isfinite(pt.tau) ||
        !std::isfinite(pt.kappa)) {
      return finish(t0, QpStatus::NumericalFailure, last, iter, "iterates became non-finite");
    }

    // ---- termination, always checked on the original problem
    last = evaluate(pt.x, pt.z, pt.tau);
    if (set.verbose) {
      std::printf("iter %3d  obj % .6e  pres %.2e  dres %.2e  gap %.2e  mu %.2e  tau %.2e  kappa %.2e\n", iter,
                  last.objective, last.pres, last.dres, last.gap, r.mu, pt.tau, pt.kappa);
    }
    if (std::optional<QpResult> done = checkTermination(pt, last, iter, t0)) return std::move(*done);

    // ---- Newton system
    const double *s = pt.s.data(), *z = pt.z.data();  // raw pointers in hot loops: see predictorCorrector()
    for (int k = 0; k < mc; ++k) W[k] = stacked_eq[k] ? 0.0 : s[k] / z[k];
    if (!factorKkt(W)) {
      return finish(t0, QpStatus::NumericalFailure, last, iter, "KKT factorisation failed");
    }
    const TauElimination te = eliminateTau(pt, r, W);
    Direction d;
    const double alpha = predictorCorrector(pt, r, te, W, d);

    pt.x += alpha * d.dx;
    pt.z += alpha * d.dz;
    pt.s += alpha * d.ds;
    pt.tau += alpha * d.dtau;
    pt.kappa += alpha * d.dkappa;

    stalled = alpha < 1e-10 ? stalled + 1 : 0;
    if (stalled >= 5) {
      last = evaluate(pt.x, pt.z, pt.tau);
      return finish(t0, QpStatus::NumericalFailure, last, iter + 1, "interior-point step length collapsed");
    }
  }
}

QpSolver::Impl::EmbeddingResiduals QpSolver::Impl::embeddingResiduals(const Iterate& pt) const {
  const VectorXd &x = pt.x, &s = pt.s, &z = pt.z;
  const double tau = pt.tau, kappa = pt.kappa;
  VectorXd Px = Psym(x);
  VectorXd rx = Px + AcTs * z + qs * tau;
  VectorXd rz = Acs * x + s - bs * tau;
  const double xPx = x.dot(Px);
  const double rtau = qs.dot(x) + bs.dot(z) + kappa + xPx / tau;
  const double *sp = s.data(), *zp = z.data();  // raw pointers in hot loops: see predictorCorrector()
  double sz = 0.0;
  for (int k = 0; k < mc; ++k) sz += stacked_eq[k] ? 0.0 : sp[k] * zp[k];
  const double mu = (sz + tau * kappa) / (m_nonneg + 1);
  return {std::move(Px), std::move(rx), std::move(rz), xPx, rtau, mu};
}

std::optional<QpResult> QpSolver::Impl::checkTermination(const Iterate& pt, Evaluation& last, int iter,
                                                         Clock::time_point t0) {
  if (last.converged) {
    const bool polished = set.polish && polish(pt.s, pt.z, last);
    return finish(t0, QpStatus::Solved, last, iter, polished ? "solved (polished)" : "solved");
  }
  VectorXd cert;
  // Certificates only emerge as τ → 0 with κ > 0; skipping the checks
  // while τ ≥ κ saves their matrix-vector products on feasible problems.
  const bool may_be_infeasible = pt.tau < pt.kappa;
  if (may_be_infeasible && primalInfeasible(pt.z, cert)) {
    Evaluation e;
    e.x = VectorXd::Zero(n);
    e.y = cert;
    e.objective = std::numeric_limits<double>::quiet_NaN();
    e.pres = kInf;
    e.dres = infNorm(prob.A.transpose() * cert);
    e.gap = kInf;
    return finish(t0, QpStatus::PrimalInfeasible, e, iter,
                  "primal infeasible: certificate y in result.y (A'y ~ 0, support of [l,u] along y < 0)");
  }
  if (may_be_infeasible && dualInfeasible(pt.x, cert)) {
    Evaluation e;
    e.x = cert;
    e.y = VectorXd::Zero(m);
    e.objective = -kInf;
    e.pres = 0.0;
    e.dres = kInf;
    e.gap = kInf;
    return finish(t0, QpStatus::DualInfeasible, e, iter,
                  "dual infeasible (unbounded below): descent direction in result.x (Px ~ 0, q'x < 0)");
  }
  // τ and κ both vanishing: the embedding is heading for its trivial
  // point (ill-posed or nearly infeasible problem, or numerical trouble);
  // neither a solution nor a certificate will follow.
  if (std::max(pt.tau, pt.kappa) < 1e-13) {
    return finish(t0, QpStatus::NumericalFailure, last, iter,
                  "tau and kappa both vanished: ill-posed or nearly infeasible problem");
  }
  if (iter >= set.max_iterations) {
    return finish(t0, QpStatus::IterationLimit, last, iter, "iteration limit reached before convergence");
  }
  if (set.time_limit_s > 0.0 && std::chrono::duration<double>(Clock::now() - t0).count() > set.time_limit_s) {
    return finish(t0, QpStatus::IterationLimit, last, iter, "time limit reached before convergence");
  }
  return std::nullopt;
}

QpSolver::Impl::TauElimination QpSolver::Impl::eliminateTau(const Iterate& pt, const EmbeddingResiduals& r,
                                                            const VectorXd& W) {
  const VectorXd& x = pt.x;
  const double tau = pt.tau;
  VectorXd rhs(n + mc);
  rhs << -qs, bs;
  const VectorXd v2 = solveKkt(W, rhs);
  TauElimination te;
  te.v2x = v2.head(n);
  te.v2z = v2.tail(mc);
  te.qPx = qs + 2.0 * r.Px / tau;
  // Denominator of the τ elimination. Row 3 of the Newton system gives
  //   D = κ/τ + xᵀPx/τ² − (q + 2Px/τ)ᵀv2x − bᵀv2z
  // for whatever v2 the solve returned (so row 3 holds exactly). If
  // K v2 = [−q; b] holds it equals κ/τ + ‖v2x − x/τ‖²_P + v2zᵀWv2z > 0;
  // if rounding makes the first form non-positive, fall back to the
  // second form with the δ terms of K_δ (always positive).
  te.denom = pt.kappa / tau + r.xPx / (tau * tau) - te.qPx.dot(te.v2x) - bs.dot(te.v2z);
  if (!(te.denom > 0.0) || !std::isfinite(te.denom)) {
    const VectorXd w = te.v2x - x / tau;
    te.denom = pt.kappa / tau + w.dot(Psym(w)) + reg_primal * te.v2x.squaredNorm() +
               te.v2z.dot(((W.array() + nominalReg()) * te.v2z.array()).matrix());
  }
  return te;
}

void QpSolver::Impl::direction(const Iterate& pt, const EmbeddingResiduals& r, const TauElimination& te,
                               const VectorXd& W, double eta, const VectorXd& rs, double rkappa, Direction& d) {
  const VectorXd &s = pt.s, &z = pt.z;
  const double tau = pt.tau;
  VectorXd rhs(n + mc);
  rhs.head(n) = -eta * r.rx;
  for (int k = 0; k < mc; ++k) rhs[n + k] = -eta * r.rz[k] + (stacked_eq[k] ? 0.0 : rs[k] / z[k]);
  const VectorXd v1 = solveKkt(W, rhs);
  d.dtau = (eta * r.rtau - rkappa / tau + te.qPx.dot(v1.head(n)) + bs.dot(v1.tail(mc))) / te.denom;
  d.dx = v1.head(n) + d.dtau * te.v2x;
  d.dz = v1.tail(mc) + d.dtau * te.v2z;
  d.ds.resize(mc);
  for (int k = 0; k < mc; ++k) d.ds[k] = stacked_eq[k] ? 0.0 : -(rs[k] + s[k] * d.dz[k]) / z[k];
  d.dkappa = -(rkappa + pt.kappa * d.dtau) / tau;
}

double QpSolver::Impl::predictorCorrector(const Iterate& pt, const EmbeddingResiduals& r, const TauElimination& te,
                                          const VectorXd& W, Direction& d) {
  // The per-row loops read through raw pointers and scalar locals: their reads are conditional, and the
  // compiler does not hoist a vector's data pointer reached through a reference out of such a loop (nor a
  // double member, as the loop stores doubles), which cost ~1 % of the iteration's instructions.
  const double *s = pt.s.data(), *z = pt.z.data();
  const double tau = pt.tau, kappa = pt.kappa, mu = r.mu;
  // Predictor (affine scaling).
  VectorXd rs(mc);
  for (int k = 0; k < mc; ++k) rs[k] = stacked_eq[k] ? 0.0 : s[k] * z[k];
  direction(pt, r, te, W, 1.0, rs, tau * kappa, d);
  const double alpha_aff = std::min(1.0, maxStep(pt.s, d.ds, pt.z, d.dz, tau, d.dtau, kappa, d.dkappa));
  const double sigma = std::pow(1.0 - alpha_aff, 3);
  // Corrector (centring + second-order term).
  const double *ds = d.ds.data(), *dz = d.dz.data();
  for (int k = 0; k < mc; ++k) rs[k] = stacked_eq[k] ? 0.0 : s[k] * z[k] - sigma * mu + ds[k] * dz[k];
  const double rkappa = tau * kappa - sigma * mu + d.dtau * d.dkappa;
  direction(pt, r, te, W, 1.0 - sigma, rs, rkappa, d);
  return std::min(1.0, 0.99 * maxStep(pt.s, d.ds, pt.z, d.dz, tau, d.dtau, kappa, d.dkappa));
}

}  // namespace ironflight::qp
