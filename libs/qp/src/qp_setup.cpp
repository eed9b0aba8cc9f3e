// Setup: the stacked rows of the conic form A_c x + s = b (see qp_solver_impl.hpp)
// and the full rebuild fullSetup() runs after a new problem or a pattern change.
#include "qp_solver_impl.hpp"

#include <cmath>
#include <vector>

namespace ironflight::qp {

namespace {

using detail::isFiniteBound;

// Row kinds of the original constraints (Impl::row_kind holds these codes);
// the stacked pattern depends on them.
constexpr int kFree = 0, kEquality = 1, kUpperOnly = 2, kLowerOnly = 3, kBoth = 4;

int classifyRow(double l, double u) {
  const bool lf = isFiniteBound(l), uf = isFiniteBound(u);
  if (lf && uf && l == u) return kEquality;
  if (lf && uf) return kBoth;
  if (uf) return kUpperOnly;
  if (lf) return kLowerOnly;
  return kFree;
}

// Builds a matrix from triplets whose values are (source index + 1) and
// returns, for every stored entry, the source index (−1: structural zero).
SparseMatrix patternFromIndexTriplets(int rows, int cols, const std::vector<Eigen::Triplet<double>>& t,
                                      std::vector<int>& source) {
  SparseMatrix m(rows, cols);
  m.setFromTriplets(t.begin(), t.end());
  m.makeCompressed();
  source.resize(m.nonZeros());
  for (int p = 0; p < m.nonZeros(); ++p) source[p] = static_cast<int>(std::lround(m.valuePtr()[p])) - 1;
  return m;
}

}  // namespace

void QpSolver::Impl::buildPu() {
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(prob.P.nonZeros() + n);
  for (int j = 0; j < n; ++j) {
    for (int p = prob.P.outerIndexPtr()[j]; p < prob.P.outerIndexPtr()[j + 1]; ++p) {
      const int i = prob.P.innerIndexPtr()[p];
      if (i <= j) t.emplace_back(i, j, p + 1.0);
    }
    t.emplace_back(j, j, 0.0);  // ensure a diagonal slot (regularisation goes there)
  }
  Pu = patternFromIndexTriplets(n, n, t, pu_src);
  scaled_patterns_current = false;
  pdiag_pos.assign(n, -1);
  for (int j = 0; j < n; ++j)
    for (int p = Pu.outerIndexPtr()[j]; p < Pu.outerIndexPtr()[j + 1]; ++p)
      if (Pu.innerIndexPtr()[p] == j) pdiag_pos[j] = p;
}

void QpSolver::Impl::fillPuValues() {
  for (int p = 0; p < Pu.nonZeros(); ++p) Pu.valuePtr()[p] = pu_src[p] >= 0 ? prob.P.valuePtr()[pu_src[p]] : 0.0;
}

void QpSolver::Impl::classifyRows() {
  row_kind.assign(m, kFree);
  for (int i = 0; i < m; ++i) row_kind[i] = classifyRow(prob.l[i], prob.u[i]);
}

void QpSolver::Impl::buildStacked() {
  stacked_row.clear();
  stacked_sign.clear();
  stacked_eq.clear();
  std::vector<int> first(m, -1), second(m, -1);
  for (int i = 0; i < m; ++i) {
    const int k = row_kind[i];
    if (k == kEquality || k == kUpperOnly || k == kBoth) {
      first[i] = static_cast<int>(stacked_row.size());
      stacked_row.push_back(i);
      stacked_sign.push_back(1);
      stacked_eq.push_back(k == kEquality);
    }
    if (k == kLowerOnly || k == kBoth) {
      (first[i] < 0 ? first[i] : second[i]) = static_cast<int>(stacked_row.size());
      stacked_row.push_back(i);
      stacked_sign.push_back(-1);
      stacked_eq.push_back(0);
    }
  }
  mc = static_cast<int>(stacked_row.size());
  m_nonneg = 0;
  for (int k = 0; k < mc; ++k) m_nonneg += stacked_eq[k] ? 0 : 1;
  std::vector<Eigen::Triplet<double>> t, tt;
  for (int j = 0; m > 0 && j < n; ++j) {
    for (int p = prob.A.outerIndexPtr()[j]; p < prob.A.outerIndexPtr()[j + 1]; ++p) {
      const int i = prob.A.innerIndexPtr()[p];
      for (int k : {first[i], second[i]}) {
        if (k < 0) continue;
        t.emplace_back(k, j, p + 1.0);
        tt.emplace_back(j, k, p + 1.0);
      }
    }
  }
  Ac = patternFromIndexTriplets(mc, n, t, ac_src);
  AcT = patternFromIndexTriplets(n, mc, tt, act_src);
  scaled_patterns_current = false;
}

void QpSolver::Impl::fillStackedValues() {
  // Ac is column-major: the row of entry p gives its sign.
  for (int j = 0; j < n; ++j)
    for (int p = Ac.outerIndexPtr()[j]; p < Ac.outerIndexPtr()[j + 1]; ++p)
      Ac.valuePtr()[p] = stacked_sign[Ac.innerIndexPtr()[p]] * prob.A.valuePtr()[ac_src[p]];
  for (int k = 0; k < mc; ++k)
    for (int p = AcT.outerIndexPtr()[k]; p < AcT.outerIndexPtr()[k + 1]; ++p)
      AcT.valuePtr()[p] = stacked_sign[k] * prob.A.valuePtr()[act_src[p]];
}

void QpSolver::Impl::fillB() {
  b.resize(mc);
  for (int k = 0; k < mc; ++k) {
    const int i = stacked_row[k];
    b[k] = stacked_sign[k] > 0 ? prob.u[i] : -prob.l[i];
  }
}

void QpSolver::Impl::fullSetup() {
  valid = false;
  invalid_message = validateProblem(prob);
  if (!invalid_message.empty()) return;
  prob.P.makeCompressed();
  prob.A.makeCompressed();
  n = static_cast<int>(prob.P.rows());
  m = static_cast<int>(prob.A.rows());
  if (m == 0) prob.A.resize(0, n);
  buildPu();
  fillPuValues();
  classifyRows();
  buildStacked();
  fillStackedValues();
  fillB();
  computeScaling();
  applyScaling();
  buildKktPattern();
  valid = true;
  has_warm = false;
}

}  // namespace ironflight::qp
