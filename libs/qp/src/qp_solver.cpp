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
#include "ironflight/qp/qp_solver.hpp"

#include "kkt_ldl.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace ironflight::qp {

namespace {

constexpr double kInfinityThreshold = 1e20;
constexpr double kInf = std::numeric_limits<double>::infinity();

bool isFiniteBound(double v) { return std::abs(v) < kInfinityThreshold; }

using Eigen::VectorXd;

double infNorm(const VectorXd& v) { return v.size() ? v.lpNorm<Eigen::Infinity>() : 0.0; }

// Row kinds of the original constraints; the stacked pattern depends on them.
enum RowKind : int { kFree = 0, kEquality = 1, kUpperOnly = 2, kLowerOnly = 3, kBoth = 4 };

RowKind classifyRow(double l, double u) {
  const bool lf = isFiniteBound(l), uf = isFiniteBound(u);
  if (lf && uf && l == u) return kEquality;
  if (lf && uf) return kBoth;
  if (uf) return kUpperOnly;
  if (lf) return kLowerOnly;
  return kFree;
}

bool samePattern(const SparseMatrix& a, const SparseMatrix& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.nonZeros() != b.nonZeros()) return false;
  if (!a.isCompressed() || !b.isCompressed()) return false;
  return std::equal(a.outerIndexPtr(), a.outerIndexPtr() + a.outerSize() + 1, b.outerIndexPtr()) &&
         std::equal(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros(), b.innerIndexPtr());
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

const char* toString(QpStatus status) {
  switch (status) {
    case QpStatus::Solved: return "Solved";
    case QpStatus::PrimalInfeasible: return "PrimalInfeasible";
    case QpStatus::DualInfeasible: return "DualInfeasible";
    case QpStatus::IterationLimit: return "IterationLimit";
    case QpStatus::NumericalFailure: return "NumericalFailure";
    case QpStatus::InvalidProblem: return "InvalidProblem";
  }
  return "Unknown";
}

std::string validateProblem(const QpProblem& p) {
  std::ostringstream err;
  const long n = p.P.rows();
  if (n < 1) return "P: no variables (P has 0 rows)";
  if (p.P.cols() != n) {
    err << "P: must be square, is " << p.P.rows() << "x" << p.P.cols();
    return err.str();
  }
  if (p.q.size() != n) {
    err << "q: size " << p.q.size() << " does not match P (" << n << ")";
    return err.str();
  }
  const long m = p.A.rows();
  if (!(p.A.cols() == n || (m == 0 && p.A.cols() == 0))) {
    err << "A: has " << p.A.cols() << " columns, expected " << n;
    return err.str();
  }
  if (p.l.size() != m || p.u.size() != m) {
    err << "l/u: sizes " << p.l.size() << "/" << p.u.size() << " do not match the " << m << " rows of A";
    return err.str();
  }
  bool has_lower = false;
  double pmax = 0.0;
  for (int j = 0; j < p.P.outerSize(); ++j) {
    for (SparseMatrix::InnerIterator it(p.P, j); it; ++it) {
      if (!std::isfinite(it.value())) {
        err << "P(" << it.row() << "," << it.col() << "): not finite";
        return err.str();
      }
      if (it.row() > it.col()) has_lower = true;
      if (it.row() == it.col() && it.value() < 0.0) {
        err << "P(" << it.row() << "," << it.row() << ") = " << it.value()
            << ": negative diagonal, P is not positive semidefinite";
        return err.str();
      }
      pmax = std::max(pmax, std::abs(it.value()));
    }
  }
  if (has_lower) {
    const SparseMatrix pt = p.P.transpose();
    const SparseMatrix diff = p.P - pt;
    double dmax = 0.0;
    for (int j = 0; j < diff.outerSize(); ++j)
      for (SparseMatrix::InnerIterator it(diff, j); it; ++it) dmax = std::max(dmax, std::abs(it.value()));
    if (dmax > 1e-12 * std::max(1.0, pmax)) {
      err << "P: has entries below the diagonal but is not symmetric (max |P - P'| = " << dmax
          << "); give the upper triangle or the full symmetric matrix";
      return err.str();
    }
  }
  for (long i = 0; i < n; ++i) {
    if (!std::isfinite(p.q[i])) {
      err << "q[" << i << "]: not finite";
      return err.str();
    }
  }
  for (int j = 0; j < p.A.outerSize(); ++j) {
    for (SparseMatrix::InnerIterator it(p.A, j); it; ++it) {
      if (!std::isfinite(it.value())) {
        err << "A(" << it.row() << "," << it.col() << "): not finite";
        return err.str();
      }
    }
  }
  for (long i = 0; i < m; ++i) {
    if (std::isnan(p.l[i]) || std::isnan(p.u[i])) {
      err << "l/u[" << i << "]: NaN bound";
      return err.str();
    }
    if (p.l[i] > p.u[i]) {
      err << "l[" << i << "] = " << p.l[i] << " > u[" << i << "] = " << p.u[i];
      return err.str();
    }
    if (p.l[i] >= kInfinityThreshold || p.u[i] <= -kInfinityThreshold) {
      err << "row " << i << ": lower bound +inf or upper bound -inf";
      return err.str();
    }
  }
  return {};
}

struct QpSolver::Impl {
  QpProblem prob;  // original data, compressed
  QpSettings set;
  bool valid = false;
  std::string invalid_message = "setup() was not called";
  int n = 0, m = 0, mc = 0, m_nonneg = 0;
  int symbolic_count = 0;

  // Stacked rows.
  std::vector<int> row_kind;             // per original row
  std::vector<int> stacked_row, stacked_sign;  // per stacked row: original row, ±1
  std::vector<char> stacked_eq;
  VectorXd b;                            // stacked right-hand side (original units)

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
  VectorXd qs, bs;

  // KKT pattern and slots.
  std::vector<int> Kp, Ki;
  std::vector<double> Kx;
  std::vector<int> k_of_P, k_of_AcT, k_of_zdiag, pdiag_pos;  // pdiag_pos[j]: index in Ps values
  detail::KktLdl kkt;
  double reg = 1e-8;

  bool has_warm = false;
  VectorXd warm_x, warm_y;

  // ---- setup helpers -------------------------------------------------------
  void buildPu() {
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
    pdiag_pos.assign(n, -1);
    for (int j = 0; j < n; ++j)
      for (int p = Pu.outerIndexPtr()[j]; p < Pu.outerIndexPtr()[j + 1]; ++p)
        if (Pu.innerIndexPtr()[p] == j) pdiag_pos[j] = p;
  }

  void fillPuValues() {
    for (int p = 0; p < Pu.nonZeros(); ++p) Pu.valuePtr()[p] = pu_src[p] >= 0 ? prob.P.valuePtr()[pu_src[p]] : 0.0;
  }

  void classifyRows() {
    row_kind.assign(m, kFree);
    for (int i = 0; i < m; ++i) row_kind[i] = classifyRow(prob.l[i], prob.u[i]);
  }

  void buildStacked() {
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
  }

  void fillStackedValues() {
    // Ac is column-major: the row of entry p gives its sign.
    for (int j = 0; j < n; ++j)
      for (int p = Ac.outerIndexPtr()[j]; p < Ac.outerIndexPtr()[j + 1]; ++p)
        Ac.valuePtr()[p] = stacked_sign[Ac.innerIndexPtr()[p]] * prob.A.valuePtr()[ac_src[p]];
    for (int k = 0; k < mc; ++k)
      for (int p = AcT.outerIndexPtr()[k]; p < AcT.outerIndexPtr()[k + 1]; ++p)
        AcT.valuePtr()[p] = stacked_sign[k] * prob.A.valuePtr()[act_src[p]];
  }

  void fillB() {
    b.resize(mc);
    for (int k = 0; k < mc; ++k) {
      const int i = stacked_row[k];
      b[k] = stacked_sign[k] > 0 ? prob.u[i] : -prob.l[i];
    }
  }

  // Ruiz equilibration of [P A_cᵀ; A_c 0] followed by a cost scaling.
  // from_current: new values of the same pattern (updateMatrices); the passes
  // start from the current D, E and only kRefreshScalingPasses are run (an
  // MPC's matrices change little from cycle to cycle; 15 passes from scratch
  // were ~10 % of bench_mpc's time once a solve took one factorisation).
  static constexpr int kRefreshScalingPasses = 2;
  void computeScaling(bool from_current = false) {
    if (!from_current || D.size() != n || E.size() != mc) {
      from_current = false;
      D = VectorXd::Ones(n);
      E = VectorXd::Ones(mc);
    }
    std::vector<double> pv(Pu.valuePtr(), Pu.valuePtr() + Pu.nonZeros());
    std::vector<double> av(Ac.valuePtr(), Ac.valuePtr() + Ac.nonZeros());
    if (from_current) {
      for (int j = 0; j < n; ++j) {
        for (int p = Pu.outerIndexPtr()[j]; p < Pu.outerIndexPtr()[j + 1]; ++p) pv[p] *= D[Pu.innerIndexPtr()[p]] * D[j];
        for (int p = Ac.outerIndexPtr()[j]; p < Ac.outerIndexPtr()[j + 1]; ++p) av[p] *= E[Ac.innerIndexPtr()[p]] * D[j];
      }
    }
    const int passes = from_current ? std::min(set.scaling_iterations, kRefreshScalingPasses) : set.scaling_iterations;
    VectorXd cx(n), cz(mc);
    auto clip = [](double norm) {
      if (norm < 1e-4) return 1.0;  // empty / tiny column: leave alone
      return std::clamp(1.0 / std::sqrt(norm), 1e-4, 1e4);
    };
    for (int it = 0; it < passes; ++it) {
      cx.setZero();
      cz.setZero();
      for (int j = 0; j < n; ++j) {
        for (int p = Pu.outerIndexPtr()[j]; p < Pu.outerIndexPtr()[j + 1]; ++p) {
          const int i = Pu.innerIndexPtr()[p];
          const double a = std::abs(pv[p]);
          cx[j] = std::max(cx[j], a);
          cx[i] = std::max(cx[i], a);
        }
        for (int p = Ac.outerIndexPtr()[j]; p < Ac.outerIndexPtr()[j + 1]; ++p) {
          const int k = Ac.innerIndexPtr()[p];
          const double a = std::abs(av[p]);
          cx[j] = std::max(cx[j], a);
          cz[k] = std::max(cz[k], a);
        }
      }
      VectorXd dx(n), dz(mc);
      for (int j = 0; j < n; ++j) dx[j] = clip(cx[j]);
      for (int k = 0; k < mc; ++k) dz[k] = clip(cz[k]);
      for (int j = 0; j < n; ++j) {
        for (int p = Pu.outerIndexPtr()[j]; p < Pu.outerIndexPtr()[j + 1]; ++p)
          pv[p] *= dx[Pu.innerIndexPtr()[p]] * dx[j];
        for (int p = Ac.outerIndexPtr()[j]; p < Ac.outerIndexPtr()[j + 1]; ++p)
          av[p] *= dz[Ac.innerIndexPtr()[p]] * dx[j];
      }
      D.array() *= dx.array();
      E.array() *= dz.array();
    }
    // Keep the scaling of the two stacked copies of a two-sided row identical
    // (they are identical by construction, up to rounding).
    computeCostScaling();
  }

  void computeCostScaling() {
    // c = 1 / max(mean column norm of D P D, ‖D q‖∞), clipped.
    VectorXd cx = VectorXd::Zero(n);
    for (int j = 0; j < n; ++j) {
      for (int p = Pu.outerIndexPtr()[j]; p < Pu.outerIndexPtr()[j + 1]; ++p) {
        const int i = Pu.innerIndexPtr()[p];
        const double a = std::abs(Pu.valuePtr()[p] * D[i] * D[j]);
        cx[j] = std::max(cx[j], a);
        cx[i] = std::max(cx[i], a);
      }
    }
    const double mean_p = n ? cx.mean() : 0.0;
    const double q_norm = infNorm((D.array() * prob.q.array()).matrix());
    const double scale = std::max(mean_p, q_norm);
    c = scale < 1e-4 ? 1.0 : std::clamp(1.0 / scale, 1e-4, 1e4);
  }

  void applyScaling() {
    Ps = Pu;
    for (int j = 0; j < n; ++j)
      for (int p = Ps.outerIndexPtr()[j]; p < Ps.outerIndexPtr()[j + 1]; ++p)
        Ps.valuePtr()[p] *= c * D[Ps.innerIndexPtr()[p]] * D[j];
    Acs = Ac;
    for (int j = 0; j < n; ++j)
      for (int p = Acs.outerIndexPtr()[j]; p < Acs.outerIndexPtr()[j + 1]; ++p)
        Acs.valuePtr()[p] *= E[Acs.innerIndexPtr()[p]] * D[j];
    AcTs = AcT;
    for (int k = 0; k < mc; ++k)
      for (int p = AcTs.outerIndexPtr()[k]; p < AcTs.outerIndexPtr()[k + 1]; ++p)
        AcTs.valuePtr()[p] *= E[k] * D[AcTs.innerIndexPtr()[p]];
    qs = c * (D.array() * prob.q.array()).matrix();
    bs = (E.array() * b.array()).matrix();
  }

  void buildKktPattern() {
    const int N = n + mc;
    Kp.assign(N + 1, 0);
    Ki.clear();
    k_of_P.assign(Ps.nonZeros(), -1);
    k_of_AcT.assign(AcTs.nonZeros(), -1);
    k_of_zdiag.assign(mc, -1);
    for (int j = 0; j < n; ++j) {
      for (int p = Ps.outerIndexPtr()[j]; p < Ps.outerIndexPtr()[j + 1]; ++p) {
        k_of_P[p] = static_cast<int>(Ki.size());
        Ki.push_back(Ps.innerIndexPtr()[p]);
      }
      Kp[j + 1] = static_cast<int>(Ki.size());
    }
    for (int k = 0; k < mc; ++k) {
      for (int p = AcTs.outerIndexPtr()[k]; p < AcTs.outerIndexPtr()[k + 1]; ++p) {
        k_of_AcT[p] = static_cast<int>(Ki.size());
        Ki.push_back(AcTs.innerIndexPtr()[p]);
      }
      k_of_zdiag[k] = static_cast<int>(Ki.size());
      Ki.push_back(n + k);
      Kp[n + k + 1] = static_cast<int>(Ki.size());
    }
    Kx.assign(Ki.size(), 0.0);
    std::vector<int> sign(N, 1);
    for (int k = 0; k < mc; ++k) sign[n + k] = -1;
    kkt.analyse(N, Kp, Ki, sign);
    ++symbolic_count;
  }

  void fullSetup() {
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

  // ---- linear algebra --------------------------------------------------------
  // The Newton matrix is K = [P, A_cᵀ; A_c, −W]. It is factorised as
  // K_δ = K + diag(δI, −δI) (quasi-definite for any δ > 0, so the LDLᵀ exists
  // for any symmetric ordering) and iterative refinement against K itself
  // removes the effect of δ and the rounding error of the factorisation.
  // K is singular for LPs whose A_c lacks full column rank and for
  // redundant or inconsistent equalities: refinement then stops as soon as
  // it no longer reduces the residual, and the solve returns the K_δ-like
  // solution. The τ elimination below stays consistent in both cases.
  double nominalReg() const { return set.static_regularization; }

  VectorXd Psym(const VectorXd& x) const { return Ps.selfadjointView<Eigen::Upper>() * x; }

  void assembleK(const VectorXd& W, double delta) {
    for (int p = 0; p < Ps.nonZeros(); ++p) Kx[k_of_P[p]] = Ps.valuePtr()[p];
    for (int j = 0; j < n; ++j) Kx[k_of_P[pdiag_pos[j]]] += delta;
    for (int p = 0; p < AcTs.nonZeros(); ++p) Kx[k_of_AcT[p]] = AcTs.valuePtr()[p];
    for (int k = 0; k < mc; ++k) Kx[k_of_zdiag[k]] = -W[k] - delta;
    if (!row_mask.empty()) {  // rows switched off (polishing): decoupled, same pattern
      for (int k = 0; k < mc; ++k)
        if (!row_mask[k])
          for (int p = AcTs.outerIndexPtr()[k]; p < AcTs.outerIndexPtr()[k + 1]; ++p) Kx[k_of_AcT[p]] = 0.0;
    }
  }
  // Non-empty only while polishing: row_mask[k] = 0 removes stacked row k
  // from the KKT matrix (its entries are zeroed, the pattern is kept).
  std::vector<char> row_mask;

  // Factors K(W) with static regularisation, raising it if a pivot fails.
  bool factorKkt(const VectorXd& W) {
    double delta = set.static_regularization;
    for (int attempt = 0; attempt < 8; ++attempt) {
      assembleK(W, delta);
      ++factor_count;
      if (kkt.factor(Kx)) {
        reg = delta;
        return true;
      }
      delta = std::max(delta * 100.0, 1e-12);
    }
    return false;
  }


  // K(W) · v (no regularisation).
  void multiplyK(const VectorXd& W, const VectorXd& v, VectorXd& out) const {
    // One pass over the upper triangle of P and over A_cᵀ (whose column k is
    // row k of A_c), no temporaries: this runs after every KKT solve.
    out.setZero(n + mc);
    const double* vx = v.data();
    const double* vz = v.data() + n;
    double* ox = out.data();
    double* oz = out.data() + n;
    const int* pp = Ps.outerIndexPtr();
    const int* pi = Ps.innerIndexPtr();
    const double* pv = Ps.valuePtr();
    for (int j = 0; j < n; ++j) {
      for (int p = pp[j]; p < pp[j + 1]; ++p) {
        const int i = pi[p];
        ox[i] += pv[p] * vx[j];
        if (i != j) ox[j] += pv[p] * vx[i];
      }
    }
    const int* ap = AcTs.outerIndexPtr();
    const int* ai = AcTs.innerIndexPtr();
    const double* av = AcTs.valuePtr();
    for (int k = 0; k < mc; ++k) {
      double acc = -W[k] * vz[k];
      if (!row_mask.empty() && !row_mask[k]) {
        oz[k] = acc;
        continue;
      }
      for (int p = ap[k]; p < ap[k + 1]; ++p) {
        const int j = ai[p];
        ox[j] += av[p] * vz[k];
        acc += av[p] * vx[j];
      }
      oz[k] = acc;
    }
  }

  // ---- bordered solves (active-set corrections) -------------------------------
  // A correction round of polish() changes the status of a few stacked rows
  // against the factored matrix K0 = Πᵀ L D Lᵀ Π. Instead of a new
  // factorisation (~17 solves' worth on the MPC), K of the new guess is
  // solved as K0 bordered by those rows:
  //   [K0  G] [v]   [r]    released row k (active in K0):  G = e_{n+k}, H = 0
  //   [Gᵀ  H] [t] = [h]    (t_k absorbs row n+k, z_k = 0); added row k (inactive
  // in K0): G = [a_k; 0], H = −δ, t_k is its multiplier z_k. With the forward
  // halves F = L⁻¹ Π G (one sparse forward solve per border row, cached for
  // the whole polish() call) and the dense Schur complement
  // S = H − Fᵀ D⁻¹ F: u = L⁻¹ Π r, t = S⁻¹(h − Fᵀ D⁻¹ u),
  // v = Πᵀ L⁻ᵀ D⁻¹ (u − F t): one solve's work plus 2·(border rows) dense
  // vector products. Iterative refinement in solveKkt() runs against K of the
  // new guess as usual. docs/qp.md, "Bordered corrections".
  static constexpr int kMaxBorderRows = 32;  // beyond this a new factorisation is cheaper
  std::vector<int> border_rows;               // stacked rows whose status differs from K0's
  std::vector<char> border_added;             // per border row: 1 added, 0 released
  std::vector<int> border_slot;               // per stacked row: its column of border_f, −1 none
  Eigen::MatrixXd border_f;                   // cached columns of F (factor ordering)
  int border_f_cols = 0;
  Eigen::MatrixXd border_f_packed;            // F of the current border (its columns in border order)
  Eigen::MatrixXd border_fd;                  // D⁻¹ F of the current border
  Eigen::PartialPivLU<Eigen::MatrixXd> border_lu;
  VectorXd border_u;                          // workspace of applyInverse

  void clearBorder() {
    border_rows.clear();
    border_added.clear();
    border_slot.assign(mc, -1);
    border_f_cols = 0;
  }

  // Sets the border to the rows where `active` differs from `factored`
  // (the active set K0 was factored with). False if it is too large or S is
  // numerically singular: the caller factorises instead.
  bool setBorder(const std::vector<char>& active, const std::vector<char>& factored) {
    border_rows.clear();
    border_added.clear();
    for (int k = 0; k < mc; ++k) {
      if (active[k] == factored[k]) continue;
      border_rows.push_back(k);
      border_added.push_back(active[k]);
    }
    const int nb = static_cast<int>(border_rows.size());
    if (nb > kMaxBorderRows) {
      border_rows.clear();
      return false;
    }
    if (nb == 0) return true;  // the guess is back at the factored set: plain solves
    const int N = n + mc;
    if (border_f.rows() != N) border_f.resize(N, 0);
    VectorXd g(N);
    for (int i = 0; i < nb; ++i) {
      const int k = border_rows[i];
      if (border_slot[k] >= 0) continue;
      g.setZero();
      if (border_added[i]) {
        for (int p = AcTs.outerIndexPtr()[k]; p < AcTs.outerIndexPtr()[k + 1]; ++p)
          g[AcTs.innerIndexPtr()[p]] = AcTs.valuePtr()[p];
      } else {
        g[n + k] = 1.0;
      }
      if (border_f_cols == border_f.cols()) border_f.conservativeResize(N, std::max(8, 2 * border_f_cols));
      kkt.forward(g.data(), border_f.col(border_f_cols).data());
      border_slot[k] = border_f_cols++;
    }
    const Eigen::Map<const VectorXd> d_inv_src(kkt.pivots().data(), N);
    const VectorXd d_inv = d_inv_src.cwiseInverse();
    Eigen::MatrixXd F(N, nb);
    for (int i = 0; i < nb; ++i) F.col(i) = border_f.col(border_slot[border_rows[i]]);
    border_fd = d_inv.asDiagonal() * F;
    Eigen::MatrixXd S = -(F.transpose() * border_fd);
    for (int i = 0; i < nb; ++i)
      if (border_added[i]) S(i, i) -= reg;
    border_f_packed = std::move(F);
    border_lu.compute(S);
    if (!(border_lu.rcond() > 1e-13)) {
      border_rows.clear();
      return false;
    }
    return true;
  }
  // b ← K⁻¹ b with the factor (bordered if a border is set).
  void applyInverse(VectorXd& b) {
    ++solve_count;
    const int nb = static_cast<int>(border_rows.size());
    if (nb == 0) {
      kkt.solve(b.data());
      return;
    }
    VectorXd saved(nb);
    for (int i = 0; i < nb; ++i) {
      saved[i] = b[n + border_rows[i]];
      b[n + border_rows[i]] = 0.0;
    }
    border_u.resize(n + mc);
    kkt.forward(b.data(), border_u.data());
    VectorXd rt = -(border_fd.transpose() * border_u);
    for (int i = 0; i < nb; ++i)
      if (border_added[i]) rt[i] += saved[i];
    const VectorXd t = border_lu.solve(rt);
    border_u.noalias() -= border_f_packed * t;
    kkt.backward(border_u.data(), b.data());
    for (int i = 0; i < nb; ++i) {
      const int k = border_rows[i];
      b[n + k] = border_added[i] ? t[i] : -saved[i];  // released row: −W z_k = r_k with W = 1
    }
  }

  // Solves K(W) v = rhs: LDLᵀ of K_δ + iterative refinement against K.
  VectorXd solveKkt(const VectorXd& W, const VectorXd& rhs) {
    VectorXd v = rhs;
    applyInverse(v);
    const double tol = 1e-13 * (1.0 + infNorm(rhs));
    multiplyK(W, v, ws_kv);
    ws_r = rhs - ws_kv;
    double rnorm = infNorm(ws_r);
    for (int it = 0; it < set.max_refinement_steps && rnorm > tol; ++it) {
      applyInverse(ws_r);  // ws_r now holds the correction
      ws_vnew = v + ws_r;
      multiplyK(W, ws_vnew, ws_kv);
      ws_r = rhs - ws_kv;
      const double rn = infNorm(ws_r);
      if (!(rn < rnorm)) break;  // not improving (e.g. singular unregularised K)
      v.swap(ws_vnew);
      rnorm = rn;
    }
    return v;
  }
  VectorXd ws_r, ws_kv, ws_vnew;  // refinement workspaces
  int factor_count = 0, solve_count = 0;  // of the current run()

  // ---- residuals on the original problem ------------------------------------
  struct Evaluation {
    VectorXd x, y;
    double objective = 0, pres = 0, dres = 0, gap = 0;
    bool converged = false;
    double score = kInf;  // max over the three tests of residual / tolerance
  };

  // Support function of [l, u] in direction y (bounds that y does not load are skipped).
  double support(const VectorXd& y) const {
    double s = 0.0;
    for (int i = 0; i < m; ++i) {
      if (y[i] > 0) s += y[i] * prob.u[i];
      else if (y[i] < 0) s += y[i] * prob.l[i];
    }
    return s;
  }

  VectorXd originalY(const VectorXd& z_scaled, double divisor) const {
    VectorXd y = VectorXd::Zero(m);
    for (int k = 0; k < mc; ++k) y[stacked_row[k]] += stacked_sign[k] * E[k] * z_scaled[k] / (c * divisor);
    return y;
  }

  VectorXd Porig(const VectorXd& x) const { return Pu.selfadjointView<Eigen::Upper>() * x; }

  Evaluation evaluate(const VectorXd& xs, const VectorXd& zs, double tau) const {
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

  // Primal infeasibility: y with support(y) < 0 and ‖Aᵀy‖₁ ≤ ε·(−support(y)).
  // Then yᵀAx ≥ −‖Aᵀy‖₁‖x‖∞ > support(y) ≥ yᵀAx for every feasible x with
  // ‖x‖∞ ≤ 1/ε: no feasible point exists in that box.
  bool primalInfeasible(const VectorXd& zs, VectorXd& cert) const {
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
  bool dualInfeasible(const VectorXd& xs, VectorXd& cert) const {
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

  // ---- the interior-point iteration -----------------------------------------
  double maxStep(const VectorXd& s, const VectorXd& ds, const VectorXd& z, const VectorXd& dz, double tau,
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

  // Polishing: guess the active set from the converged iterate (slack below
  // multiplier), solve the equality-constrained KKT system of that guess on
  // the same sparsity pattern (active rows: W = 0; inactive rows: entries
  // zeroed and W = 1, so z = 0 exactly) and keep the result only if it
  // passes the termination tests with a better score than the IPM iterate.
  // Removes the √eps inaccuracy of interior points on degenerate problems.
  // activity_ratio: a row is guessed active if s < activity_ratio · z (z > 0).
  static constexpr int kIterateRounds = 3;
  static constexpr int kWarmActiveSetRounds = 10;
  static constexpr double kWarmActivityRatio = 1e3;
  bool polish(const VectorXd& s, const VectorXd& z, Evaluation& best, int max_rounds = kIterateRounds,
              double activity_ratio = 1.0) {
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

  QpResult run() {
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
};

QpSolver::QpSolver() : impl_(std::make_unique<Impl>()) {}
QpSolver::~QpSolver() = default;
QpSolver::QpSolver(QpSolver&&) noexcept = default;
QpSolver& QpSolver::operator=(QpSolver&&) noexcept = default;

void QpSolver::setup(const QpProblem& problem, const QpSettings& settings) {
  impl_->prob = problem;
  impl_->set = settings;
  impl_->fullSetup();
}

void QpSolver::updateVectors(const VectorXd& q, const VectorXd& l, const VectorXd& u) {
  Impl& s = *impl_;
  if (!s.valid) {  // nothing reusable: validate the whole problem again
    s.prob.q = q;
    s.prob.l = l;
    s.prob.u = u;
    s.fullSetup();
    return;
  }
  s.prob.q = q;
  s.prob.l = l;
  s.prob.u = u;
  s.invalid_message = validateProblem(s.prob);
  if (!s.invalid_message.empty()) {
    s.valid = false;
    return;
  }
  std::vector<int> old_kind = s.row_kind;
  s.classifyRows();
  if (s.row_kind != old_kind) {  // stacked pattern changed: full rebuild
    s.fullSetup();
    return;
  }
  s.fillB();
  s.computeCostScaling();
  s.applyScaling();
}

void QpSolver::updateMatrices(const SparseMatrix& P, const SparseMatrix& A) {
  Impl& s = *impl_;
  SparseMatrix Pc = P, Ac = A;
  Pc.makeCompressed();
  Ac.makeCompressed();
  const bool same = s.valid && samePattern(Pc, s.prob.P) &&
                    (samePattern(Ac, s.prob.A) || (Ac.rows() == 0 && s.prob.A.rows() == 0));
  s.prob.P = std::move(Pc);
  s.prob.A = std::move(Ac);
  if (!same) {
    s.fullSetup();
    return;
  }
  s.invalid_message = validateProblem(s.prob);
  if (!s.invalid_message.empty()) {
    s.valid = false;
    return;
  }
  s.fillPuValues();
  s.fillStackedValues();
  s.computeScaling(/*from_current=*/true);
  s.applyScaling();
}

void QpSolver::updateValues(const VectorXd& q, const VectorXd& l, const VectorXd& u) { updateVectors(q, l, u); }

void QpSolver::updateValues(const VectorXd& q, const VectorXd& l, const VectorXd& u, const SparseMatrix& P,
                            const SparseMatrix& A) {
  // Matrices first: a pattern change re-runs setup() with the stored vectors,
  // which the vector update then overwrites.
  updateMatrices(P, A);
  updateVectors(q, l, u);
}

void QpSolver::updateSettings(const QpSettings& settings) {
  const bool rescale = settings.scaling_iterations != impl_->set.scaling_iterations;
  impl_->set = settings;
  if (rescale && impl_->valid) {
    impl_->computeScaling();
    impl_->applyScaling();
  }
}

void QpSolver::warmStart(const VectorXd& x, const VectorXd& y) {
  Impl& s = *impl_;
  if (!s.valid || x.size() != s.n || y.size() != s.m || !x.allFinite() || !y.allFinite()) {
    s.has_warm = false;  // unusable guess: next solve starts cold
    return;
  }
  s.warm_x = x;
  s.warm_y = y;
  s.has_warm = true;
}

QpResult QpSolver::solve() { return impl_->run(); }

const QpProblem& QpSolver::problem() const { return impl_->prob; }
const QpSettings& QpSolver::settings() const { return impl_->set; }
int QpSolver::symbolicAnalysisCount() const { return impl_->symbolic_count; }

QpResult solveQp(const QpProblem& problem, const QpSettings& settings) {
  QpSolver solver;
  solver.setup(problem, settings);
  return solver.solve();
}

}  // namespace ironflight::qp
