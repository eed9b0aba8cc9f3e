// Sparse convex quadratic program solver (primal-dual interior point).
//
//   minimise    ½ xᵀ P x + qᵀ x
//   subject to  l ≤ A x ≤ u
//
// Inputs (QpProblem):
//   P  n×n, symmetric positive semidefinite. Give either the upper triangle
//      only, or the full symmetric matrix (then it is checked for symmetry).
//      Only the upper triangle (row ≤ col) is used.
//   q  n
//   A  m×n (m may be 0)
//   l, u  m; l_i = u_i is an equality; ±infinity (or |value| ≥ 1e20, treated
//      as infinity) makes a bound one-sided or the row free.
// Outputs (QpResult):
//   status, x (n), y (m) with the sign convention of the Lagrangian
//   ½xᵀPx + qᵀx + yᵀAx:  P x + q + Aᵀ y = 0,  y_i > 0 only where A_i x = u_i,
//   y_i < 0 only where A_i x = l_i.  Residuals are measured on the original
//   (unscaled) problem; Solved is only returned after they pass the tolerances.
//   On PrimalInfeasible, y holds a certificate (Aᵀy ≈ 0, support of [l,u] in
//   direction y < 0), normalised to ‖y‖∞ = 1; on DualInfeasible x holds a
//   direction of unbounded descent (P x ≈ 0, qᵀx < 0, A x in the recession cone
//   of [l,u]), normalised to ‖x‖∞ = 1.
//
// Method: homogeneous self-dual embedding, Mehrotra predictor-corrector,
// Ruiz equilibration, quasi-definite KKT solved by SuiteSparse LDLᵀ with an AMD
// ordering, or nested dissection where that is cheaper once a pattern is solved a second time (symbolic analysis
// once per sparsity pattern), static regularisation and iterative refinement, then an active-set polishing step
// (kept only if it passes the tests better). See docs/qp.md.
//
// Typical MPC use:
//   QpSolver solver;
//   solver.setup(problem, settings);           // symbolic analysis here
//   every cycle: solver.updateVectors(q, l, u); // same sparsity, no re-analysis
//                solver.updateMatrices(P, A);   // optional, same pattern
//                solver.warmStart(previous.x, previous.y);
//                QpResult r = solver.solve();
#pragma once

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include <memory>
#include <string>

namespace ironflight::qp {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

struct QpProblem {
  SparseMatrix P;  // n×n, upper triangle or full symmetric
  Eigen::VectorXd q;
  SparseMatrix A;  // m×n
  Eigen::VectorXd l, u;
};

struct QpSettings {
  int max_iterations = 100;
  double time_limit_s = 0.0;            // > 0: stop with IterationLimit once solve() has run this long
  double eps_abs = 1e-8;                // absolute tolerance on residuals and gap
  double eps_rel = 1e-8;                // relative tolerance (scaled by the data/iterate norms)
  double eps_infeasible = 1e-7;         // tolerance of infeasibility certificates (see docs/qp.md)
  int scaling_iterations = 15;          // Ruiz equilibration passes (0 disables)
  double static_regularization = 1e-8;  // δ added to the KKT diagonal blocks (scaled problem)
  int max_refinement_steps = 10;        // iterative refinement of every KKT solve
  double warm_start_margin = 0.1;       // minimum slack/multiplier of a warm-start point (scaled)
  bool polish = true;                   // active-set polishing of the final iterate (kept only if better)
  // With a warm start (and polish): first solve on the active set of the
  // warm-start point; that solution is returned (0 iterations) if it passes
  // the termination tests, else the interior-point method runs. Off by
  // default (a warm point from an unrelated problem only costs
  // factorisations); on for the MPC's consecutive problems (config/mpc.yaml).
  bool warm_start_active_set = false;
  bool verbose = false;  // one line per iteration on stdout
};

enum class QpStatus {
  Solved,
  PrimalInfeasible,
  DualInfeasible,
  IterationLimit,
  NumericalFailure,
  InvalidProblem,
};

// The enumerator's name ("Solved", ...); "Unknown" for a value outside the enum.
const char* toString(QpStatus status);

struct QpResult {
  QpStatus status = QpStatus::InvalidProblem;
  Eigen::VectorXd x, y;
  double objective = 0.0;        // ½xᵀPx + qᵀx of the returned x (NaN if primal, -inf if dual infeasible)
  double primal_residual = 0.0;  // ‖A x − Π_[l,u](A x)‖∞
  double dual_residual = 0.0;    // ‖P x + q + Aᵀ y‖∞
  double duality_gap = 0.0;      // |xᵀPx + qᵀx + support_[l,u](y)|
  int iterations = 0;
  int factorizations = 0;  // numeric LDLᵀ factorisations of the KKT matrix in this solve (polishing included)
  int kkt_solves = 0;      // triangular solve pairs with the factor (iterative refinement included)
  double solve_time_s = 0.0;
  std::string message;
};

// Empty string if the problem is well formed, else a message naming the bad field.
std::string validateProblem(const QpProblem& problem);

class QpSolver {
 public:
  // Not set up: solve() returns InvalidProblem ("setup() was not called"). Move-only; a moved-from solver may
  // only be assigned to or destroyed.
  QpSolver();
  ~QpSolver();
  QpSolver(QpSolver&&) noexcept;
  QpSolver& operator=(QpSolver&&) noexcept;

  // Validates, scales and does the symbolic analysis of the KKT system.
  // An invalid problem is remembered: solve() then returns InvalidProblem.
  void setup(const QpProblem& problem, const QpSettings& settings = {});
  // New q, l, u with the dimensions of setup(). If a bound changes between
  // finite and infinite (or a row becomes / stops being an equality) the KKT
  // pattern changes and the symbolic analysis is redone, transparently.
  void updateVectors(const Eigen::VectorXd& q, const Eigen::VectorXd& l, const Eigen::VectorXd& u);
  // New values of P and A. Same sparsity pattern as in setup() keeps the
  // symbolic analysis; a different pattern triggers a full setup().
  void updateMatrices(const SparseMatrix& P, const SparseMatrix& A);
  // Shorthands: updateValues(q, l, u) = updateVectors; the five-argument form
  // also calls updateMatrices(P, A).
  void updateValues(const Eigen::VectorXd& q, const Eigen::VectorXd& l, const Eigen::VectorXd& u);
  void updateValues(const Eigen::VectorXd& q, const Eigen::VectorXd& l, const Eigen::VectorXd& u, const SparseMatrix& P,
                    const SparseMatrix& A);
  // Settings for the following solves; a changed scaling_iterations redoes the scaling (not the symbolic analysis).
  void updateSettings(const QpSettings& settings);
  // Initial primal/dual guess for the next solve() only (original units,
  // y with the sign convention above). Without it solve() starts cold.
  void warmStart(const Eigen::VectorXd& x, const Eigen::VectorXd& y);
  // Solves the current problem, from a pending warmStart() guess if there is one, else cold. An invalid problem
  // gives InvalidProblem with the reason in message.
  QpResult solve();

  // The problem and settings as last given to setup() and the update functions (original units, unscaled).
  const QpProblem& problem() const;
  const QpSettings& settings() const;
  // Number of symbolic analyses (AMD + elimination tree) done so far.
  int symbolicAnalysisCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One-shot convenience: setup + solve.
QpResult solveQp(const QpProblem& problem, const QpSettings& settings = {});

}  // namespace ironflight::qp
