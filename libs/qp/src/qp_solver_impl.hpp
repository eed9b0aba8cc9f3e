// Internal: QpSolver::Impl, shared by the solver's translation units.
//
// Primal-dual interior-point QP solver on the homogeneous self-dual embedding.
//
// Internally the constraints are stacked in conic form
//   A_c x + s = b,  s ∈ K,  K = {0}^{m_eq} × R₊^{m_ineq}
// one row per equality (l = u), one row  a_iᵀx + s = u_i  per finite upper
// bound and one row  −a_iᵀx + s = −l_i  per finite lower bound (free rows are
// dropped). The embedding (as in Clarabel, Goulart & Chen 2024) adds τ, κ ≥ 0:
//   P x + A_cᵀ z + q τ = 0
//   A_c x + s − b τ = 0
//   qᵀx + bᵀz + κ + xᵀPx / τ = 0,   s∘z = 0, τκ = 0.
// τ > 0 at the limit gives the optimum (x/τ, z/τ); τ → 0 gives a certificate
// of primal (bᵀz < 0, A_cᵀz ≈ 0) or dual (qᵀx < 0, P x ≈ 0, A_c x ∈ −K)
// infeasibility. See docs/qp.md for the derivation of the Newton step.
//
// One file per part (all members of Impl):
//   qp_solver.cpp          the public API (QpSolver, solveQp, toString)
//   qp_validate.cpp        validateProblem()
//   qp_setup.cpp           stacked rows of the conic form, fullSetup()
//   qp_scaling.cpp         Ruiz equilibration and cost scaling
//   qp_kkt.cpp             KKT pattern, assembly, factorisation, refined and bordered solves
//   qp_residuals.cpp       residuals and termination tests on the original problem
//   qp_infeasibility.cpp   primal and dual infeasibility certificates
//   qp_interior_point.cpp  starting point and the predictor-corrector iteration (run())
//   qp_polish.cpp          active-set polishing
#pragma once

#include "ironflight/qp/qp_solver.hpp"

#include "kkt_ldl.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace ironflight::qp {

using Eigen::VectorXd;

namespace detail {

constexpr double kInfinityThreshold = 1e20;  // |bound| at or above this is infinite
constexpr double kInf = std::numeric_limits<double>::infinity();

// True if the bound is finite in the solver's sense (|v| < kInfinityThreshold).
inline bool isFiniteBound(double v) { return std::abs(v) < kInfinityThreshold; }

// ‖v‖∞, 0 for an empty vector.
inline double infNorm(const VectorXd& v) { return v.size() ? v.lpNorm<Eigen::Infinity>() : 0.0; }

}  // namespace detail

struct QpSolver::Impl {
  QpProblem prob;  // original data, compressed
  QpSettings set;
  bool valid = false;
  std::string invalid_message = "setup() was not called";
  int n = 0, m = 0, mc = 0, m_nonneg = 0;
  int symbolic_count = 0;

  // Stacked rows.
  std::vector<int> row_kind;                   // per original row
  std::vector<int> stacked_row, stacked_sign;  // per stacked row: original row, ±1
  std::vector<char> stacked_eq;
  VectorXd b;  // stacked right-hand side (original units)

  // Original upper triangle of P with explicit diagonal; sources into prob.P.
  SparseMatrix Pu;
  std::vector<int> pu_src;
  // Stacked A_c (mc×n) and its transpose; sources into prob.A.
  SparseMatrix Ac, AcT;
  std::vector<int> ac_src, act_src;

  // Scaling: x = D x̃, z = E z̃ / c, s = s̃ / E, cost × c.
  VectorXd D, E;
  double c = 1.0;
  SparseMatrix Ps, Acs, AcTs;  // scaled (Ps: upper with diagonal)
  // Ps, Acs, AcTs have the patterns of Pu, Ac, AcT (false after buildPu() / buildStacked()).
  bool scaled_patterns_current = false;
  VectorXd qs, bs;

  // KKT pattern and slots.
  std::vector<int> Kp, Ki;
  std::vector<double> Kx;
  std::vector<int> k_of_P, k_of_AcT, k_of_zdiag, pdiag_pos;  // pdiag_pos[j]: index in Ps values
  detail::KktLdl kkt;
  // solve() calls since the pattern's analysis: the second one tries nested dissection (run()).
  int solves_on_pattern = 0;
  double reg = 1e-8, reg_primal = 1e-10;  // δ of the dual and the primal block of the current factor
  // δ_p / δ of the first factorisation attempt (factorKkt()).
  static constexpr double kPrimalRegularizationRatio = 1e-2;
  // Per run(): a refined solve on a factor with the small δ_p ended above its tolerance (K singular or too
  // ill-conditioned for it), so the following factorisations of this run() use δ_p = δ.
  bool refinement_stalled = false, small_primal_reg = true;
  // Factorisations (of any run()) that skip the small δ_p after a failed pivot with it.
  static constexpr int kSmallRegHoldoff = 50;
  int small_reg_holdoff = 0;
  // Non-empty only while polishing: row_mask[k] = 0 removes stacked row k
  // from the KKT matrix (its entries are zeroed, the pattern is kept).
  std::vector<char> row_mask;

  // Bordered solves (active-set corrections of polish(), qp_kkt.cpp).
  static constexpr int kMaxBorderRows = 32;  // beyond this a new factorisation is cheaper
  std::vector<int> border_rows;              // stacked rows whose status differs from K0's
  std::vector<char> border_added;            // per border row: 1 added, 0 released
  std::vector<int> border_slot;              // per stacked row: its column of border_f, −1 none
  Eigen::MatrixXd border_f;                  // cached columns of F (factor ordering)
  int border_f_cols = 0;
  Eigen::MatrixXd border_f_packed;  // F of the current border (its columns in border order)
  Eigen::MatrixXd border_fd;        // D⁻¹ F of the current border
  Eigen::PartialPivLU<Eigen::MatrixXd> border_lu;
  VectorXd border_u;  // workspace of applyInverse

  VectorXd ws_r, ws_kv, ws_vnew;          // refinement workspaces
  int factor_count = 0, solve_count = 0;  // of the current run()

  bool has_warm = false;
  VectorXd warm_x, warm_y;

  // ---- setup (qp_setup.cpp) --------------------------------------------------
  // Upper triangle of P with an explicit diagonal: pattern Pu, sources pu_src, pdiag_pos.
  void buildPu();
  // Copies the values of prob.P into Pu.
  void fillPuValues();
  // row_kind of every original row from its bounds.
  void classifyRows();
  // Stacked rows (stacked_row/sign/eq, mc, m_nonneg) and the patterns of Ac, AcT.
  void buildStacked();
  // Copies the values of prob.A, with the stacked signs, into Ac and AcT.
  void fillStackedValues();
  // Stacked right-hand side b from prob.l, prob.u.
  void fillB();
  // Validates prob and rebuilds everything (stacking, scaling, KKT analysis).
  void fullSetup();
  // New values of P and A (QpSolver::updateMatrices); a new pattern rebuilds everything. vector_update_follows
  // (updateValues): validation and the scaled data are left to the vector update that follows.
  void updateMatrices(const SparseMatrix& P, const SparseMatrix& A, bool vector_update_follows);

  // ---- scaling (qp_scaling.cpp) ----------------------------------------------
  // Passes of computeScaling(true): an MPC's matrices change little from cycle to cycle.
  static constexpr int kRefreshScalingPasses = 2;
  // Ruiz equilibration D, E (from scratch, or refreshed from the current ones), then the cost scaling.
  void computeScaling(bool from_current = false);
  // Cost scaling c from the current D.
  void computeCostScaling();
  // Scaled data Ps, Acs, AcTs, qs, bs from D, E, c.
  void applyScaling();

  // ---- KKT system (qp_kkt.cpp) -------------------------------------------------
  // KKT pattern [Ps, AcTsᵀ; ·, −W] and its symbolic analysis.
  void buildKktPattern();
  // Static regularisation δ of the KKT factorisation (scaled problem).
  double nominalReg() const { return set.static_regularization; }
  // Ps x with Ps the scaled P (upper triangle stored).
  VectorXd Psym(const VectorXd& x) const { return Ps.selfadjointView<Eigen::Upper>() * x; }
  // Kx = values of K(W) + diag(δ_p I, −δI) (rows masked off by row_mask decoupled).
  void assembleK(const VectorXd& W, double delta_primal, double delta);
  // Factors K(W) with static regularisation, raising it if a pivot fails.
  bool factorKkt(const VectorXd& W);
  // out = K(W) · v (no regularisation).
  void multiplyK(const VectorXd& W, const VectorXd& v, VectorXd& out) const;
  // Forgets the border and the cached forward halves F.
  void clearBorder();
  // Border of the rows where `active` differs from `factored`; false: factorise instead.
  bool setBorder(const std::vector<char>& active, const std::vector<char>& factored);
  // b ← K⁻¹ b with the factor (bordered if a border is set).
  void applyInverse(VectorXd& b);
  // Solves K(W) v = rhs: LDLᵀ of K_δ + iterative refinement against K.
  VectorXd solveKkt(const VectorXd& W, const VectorXd& rhs);

  // ---- residuals on the original problem (qp_residuals.cpp) -----------------
  struct Evaluation {
    VectorXd x, y;
    double objective = 0, pres = 0, dres = 0, gap = 0;
    bool converged = false;
    double score = detail::kInf;  // max over the three tests of residual / tolerance
  };
  // Support function of [l, u] in direction y (bounds that y does not load are skipped).
  double support(const VectorXd& y) const;
  // Original multipliers y of the scaled stacked z, divided by `divisor` (τ).
  VectorXd originalY(const VectorXd& z_scaled, double divisor) const;
  // P x with the original P (upper triangle stored).
  VectorXd Porig(const VectorXd& x) const { return Pu.selfadjointView<Eigen::Upper>() * x; }
  // Residuals, objective and termination tests of the scaled iterate (xs, zs)/τ on the original problem.
  Evaluation evaluate(const VectorXd& xs, const VectorXd& zs, double tau) const;

  // ---- infeasibility detection (qp_infeasibility.cpp) ------------------------
  // True if zs gives a primal infeasibility certificate (then in cert, original y, ‖·‖∞ = 1).
  bool primalInfeasible(const VectorXd& zs, VectorXd& cert) const;
  // True if xs gives a dual infeasibility certificate (then in cert, original x, ‖·‖∞ = 1).
  bool dualInfeasible(const VectorXd& xs, VectorXd& cert) const;

  // ---- the interior-point iteration (qp_interior_point.cpp) ------------------
  using Clock = std::chrono::steady_clock;
  // Iterate of the embedding (scaled).
  struct Iterate {
    VectorXd x, s, z;
    double tau = 1.0, kappa = 1.0;
  };
  // Residuals of the embedding at an iterate (scaled) and the terms the Newton system reuses.
  struct EmbeddingResiduals {
    VectorXd Px, rx, rz;               // P x, dual and primal residuals
    double xPx = 0, rtau = 0, mu = 0;  // xᵀPx, residual of the τ row, complementarity measure
  };
  // Second KKT solve of the Newton system, K v2 = [−q; b], and the denominator of the τ elimination.
  struct TauElimination {
    VectorXd v2x, v2z, qPx;  // qPx = q + 2Px/τ
    double denom = 0;
  };
  // Search direction of the embedding.
  struct Direction {
    VectorXd dx, dz, ds;
    double dtau = 0, dkappa = 0;
  };

  // The solve: starting point, iteration, termination.
  QpResult run();
  // QpResult of a solve started at t0 that ends with evaluation e after iters iterations.
  QpResult finish(Clock::time_point t0, QpStatus status, const Evaluation& e, int iters, std::string message) const;
  // Starting point from the warm start; s_raw, z_raw: its slacks and multipliers before the margin.
  void warmStartPoint(Iterate& pt, VectorXd& s_raw, VectorXd& z_raw);
  // Starting point from two regularised least-squares solves; false if the factorisation fails.
  bool coldStartPoint(Iterate& pt);
  // The predictor-corrector iteration from pt until a termination test ends it.
  QpResult interiorPoint(Iterate& pt, Clock::time_point t0);
  // Residuals of the embedding at pt.
  EmbeddingResiduals embeddingResiduals(const Iterate& pt) const;
  // The result if a termination test ends the solve at pt (last: its evaluation, polished if converged).
  std::optional<QpResult> checkTermination(const Iterate& pt, Evaluation& last, int iter, Clock::time_point t0);
  // v2 and the τ-elimination denominator on the current factor of K(W).
  TauElimination eliminateTau(const Iterate& pt, const EmbeddingResiduals& r, const VectorXd& W);
  // d = direction for residual weight eta and complementarity targets rs (per row), rkappa.
  void direction(const Iterate& pt, const EmbeddingResiduals& r, const TauElimination& te, const VectorXd& W,
                 double eta, const VectorXd& rs, double rkappa, Direction& d);
  // Mehrotra predictor-corrector: the corrected direction in d; returns its step length.
  double predictorCorrector(const Iterate& pt, const EmbeddingResiduals& r, const TauElimination& te, const VectorXd& W,
                            Direction& d);
  // Largest step along (ds, dz, dtau, dkappa) keeping s, z, τ, κ nonnegative. Defined here so that it is
  // inlined into predictorCorrector() (two calls per iteration).
  double maxStep(const VectorXd& s, const VectorXd& ds, const VectorXd& z, const VectorXd& dz, double tau, double dtau,
                 double kappa, double dkappa) const {
    const double *sp = s.data(), *dsp = ds.data(), *zp = z.data(), *dzp = dz.data();  // see predictorCorrector()
    double a = detail::kInf;
    for (int k = 0; k < mc; ++k) {
      if (stacked_eq[k]) continue;
      if (dsp[k] < 0) a = std::min(a, -sp[k] / dsp[k]);
      if (dzp[k] < 0) a = std::min(a, -zp[k] / dzp[k]);
    }
    if (dtau < 0) a = std::min(a, -tau / dtau);
    if (dkappa < 0) a = std::min(a, -kappa / dkappa);
    return a;
  }

  // ---- polishing (qp_polish.cpp) ---------------------------------------------
  static constexpr int kIterateRounds = 3;           // correction rounds polishing an iterate
  static constexpr int kWarmActiveSetRounds = 10;    // correction rounds on the warm start's active set
  static constexpr double kWarmActivityRatio = 1e3;  // activity_ratio of the warm start's active set
  // Solves on the active set guessed from (s, z); replaces best and returns true if that passes the tests better.
  bool polish(const VectorXd& s, const VectorXd& z, Evaluation& best, int max_rounds = kIterateRounds,
              double activity_ratio = 1.0);
};

}  // namespace ironflight::qp
