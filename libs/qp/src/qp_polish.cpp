// Polishing: an equality-constrained solve on a guessed active set, kept only
// if it passes the termination tests better than the iterate it started from.
#include "qp_solver_impl.hpp"

#include <utility>
#include <vector>

namespace ironflight::qp {

using detail::infNorm;

// Polishing: guess the active set from the converged iterate (slack below
// multiplier), solve the equality-constrained KKT system of that guess on
// the same sparsity pattern (active rows: W = 0; inactive rows: entries
// zeroed and W = 1, so z = 0 exactly) and keep the result only if it
// passes the termination tests with a better score than the IPM iterate.
// Removes the √eps inaccuracy of interior points on degenerate problems.
// activity_ratio: a row is guessed active if s < activity_ratio · z (z > 0).
bool QpSolver::Impl::polish(const VectorXd& s, const VectorXd& z, Evaluation& best, int max_rounds,
                            double activity_ratio) {
  std::vector<char> active(mc);
  for (int k = 0; k < mc; ++k) active[k] = stacked_eq[k] || s[k] < (z[k] > 0 ? activity_ratio * z[k] : z[k]);
  VectorXd v;
  // Rounds: a guessed-active row whose multiplier comes out negative is
  // released, a guessed-inactive row that ends up violated is added, and the
  // system is solved again: on the factor of the first round bordered by the
  // rows that changed since (applyInverse), or on a new factorisation once
  // the border would exceed kMaxBorderRows.
  std::vector<char> factored;  // active set of the current factor
  clearBorder();
  for (int round = 0; round < max_rounds; ++round) {
    VectorXd Wp = VectorXd::Zero(mc), rhs(n + mc);
    row_mask.assign(active.begin(), active.end());
    for (int k = 0; k < mc; ++k)
      if (!active[k]) Wp[k] = 1.0;  // decoupled row: z_k = 0
    bool ok = !factored.empty() && setBorder(active, factored);
    if (!ok) {
      clearBorder();
      ok = factorKkt(Wp);
      factored = active;
    }
    if (ok) {
      rhs.head(n) = -qs;
      for (int k = 0; k < mc; ++k) rhs[n + k] = active[k] ? bs[k] : 0.0;
      v = solveKkt(Wp, rhs);
    }
    row_mask.clear();
    border_rows.clear();  // later solves (interior point) use the plain factor; F stays cached
    if (!ok || !v.allFinite()) return false;
    const VectorXd slack = bs - Acs * v.head(n);
    const double ztol = 1e-12 * (1.0 + infNorm(v.tail(mc))), stol = 1e-12 * (1.0 + infNorm(bs));
    bool changed = false;
    for (int k = 0; k < mc; ++k) {
      if (stacked_eq[k]) continue;
      if (active[k] && v[n + k] < -ztol) {
        active[k] = 0;
        changed = true;
      } else if (!active[k] && slack[k] < -stol) {
        active[k] = 1;
        changed = true;
      }
    }
    if (!changed) break;
  }
  VectorXd zp = v.tail(mc);
  for (int k = 0; k < mc; ++k)
    if (!stacked_eq[k] && zp[k] < 0.0) zp[k] = 0.0;  // wrong sign left: clipped, the tests below decide
  Evaluation e = evaluate(v.head(n), zp, 1.0);
  if (set.verbose) {
    std::printf("polish: pres %.2e dres %.2e gap %.2e score %.2e (iterate score %.2e)\n", e.pres, e.dres, e.gap,
                e.score, best.score);
  }
  if (!e.converged || !(e.score <= best.score)) return false;
  best = std::move(e);
  return true;
}

}  // namespace ironflight::qp
