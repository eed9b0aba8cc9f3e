// The KKT system of the Newton step: pattern and symbolic analysis, assembly,
// factorisation, iteratively refined solves and bordered solves.
#include "qp_solver_impl.hpp"

#include <algorithm>
#include <vector>

namespace ironflight::qp {

using detail::infNorm;

// The Newton matrix is K = [P, A_cᵀ; A_c, −W]. It is factorised as
// K_δ = K + diag(δ_p I, −δI) (quasi-definite for any δ_p, δ > 0, so the LDLᵀ exists
// for any symmetric ordering) and iterative refinement against K itself
// removes the effect of δ and the rounding error of the factorisation.
// K is singular for LPs whose A_c lacks full column rank and for
// redundant or inconsistent equalities: refinement then stops as soon as
// it no longer reduces the residual, and the solve returns the K_δ-like
// solution. The τ elimination of run() stays consistent in both cases.

void QpSolver::Impl::buildKktPattern() {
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
  solves_on_pattern = 0;
  small_reg_holdoff = 0;
}

void QpSolver::Impl::assembleK(const VectorXd& W, double delta_primal, double delta) {
  for (int p = 0; p < Ps.nonZeros(); ++p) Kx[k_of_P[p]] = Ps.valuePtr()[p];
  for (int j = 0; j < n; ++j) Kx[k_of_P[pdiag_pos[j]]] += delta_primal;
  for (int p = 0; p < AcTs.nonZeros(); ++p) Kx[k_of_AcT[p]] = AcTs.valuePtr()[p];
  for (int k = 0; k < mc; ++k) Kx[k_of_zdiag[k]] = -W[k] - delta;
  if (!row_mask.empty()) {  // rows switched off (polishing): decoupled, same pattern
    for (int k = 0; k < mc; ++k)
      if (!row_mask[k])
        for (int p = AcTs.outerIndexPtr()[k]; p < AcTs.outerIndexPtr()[k + 1]; ++p) Kx[k_of_AcT[p]] = 0.0;
  }
}

// Factors K(W) with static regularisation, raising it if a pivot fails.
// The first attempt regularises the primal block with only
// kPrimalRegularizationRatio·δ: the MPC's variables without a diagonal term
// in P get their curvature only from the constraints (a few 1e-8 on the
// scaled problem late in a solve), and δ = 1e-8 there made iterative
// refinement contract by only 0.1-0.3 per step (up to ten steps per solve).
// The dual block keeps δ. If that attempt fails (a pivot lost to rounding, as
// in the MPC's polishing on dependent active rows, which recurs over
// consecutive cycles), the next kSmallRegHoldoff factorisations use δ on
// both blocks. If a refined solve on a small-δ_p factor ends above its
// tolerance (K singular: inconsistent or redundant equalities of an LP need
// δ_p = δ), the rest of the run() does. Failed pivots then raise δ × 100.
bool QpSolver::Impl::factorKkt(const VectorXd& W) {
  if (refinement_stalled) small_primal_reg = false;
  double delta = set.static_regularization;
  const bool try_small = small_primal_reg && small_reg_holdoff == 0;
  if (small_reg_holdoff > 0) --small_reg_holdoff;
  for (int attempt = try_small ? 0 : 1; attempt < 9; ++attempt) {
    const double delta_primal = attempt == 0 ? kPrimalRegularizationRatio * delta : delta;
    assembleK(W, delta_primal, delta);
    ++factor_count;
    if (kkt.factor(Kx)) {
      reg = delta;
      reg_primal = delta_primal;
      return true;
    }
    if (attempt == 0) small_reg_holdoff = kSmallRegHoldoff;
    if (attempt > 0) delta = std::max(delta * 100.0, 1e-12);
  }
  return false;
}

// K(W) · v (no regularisation).
void QpSolver::Impl::multiplyK(const VectorXd& W, const VectorXd& v, VectorXd& out) const {
  // One pass over the upper triangle of P and over A_cᵀ (whose column k is
  // row k of A_c), no temporaries: this runs after every KKT solve.
  out.resize(n + mc);
  out.head(n).setZero();  // the z part is assigned row by row below
  const double* vx = v.data();
  const double* vz = v.data() + n;
  double* ox = out.data();
  double* oz = out.data() + n;
  const int* pp = Ps.outerIndexPtr();
  const int* pi = Ps.innerIndexPtr();
  const double* pv = Ps.valuePtr();
  for (int j = 0; j < n; ++j) {
    const double vxj = vx[j];
    for (int p = pp[j], end = pp[j + 1]; p < end; ++p) {
      const int i = pi[p];
      ox[i] += pv[p] * vxj;
      if (i != j) ox[j] += pv[p] * vx[i];
    }
  }
  const int* ap = AcTs.outerIndexPtr();
  const int* ai = AcTs.innerIndexPtr();
  const double* av = AcTs.valuePtr();
  for (int k = 0; k < mc; ++k) {
    const double vzk = vz[k];  // a local: the stores to ox would make the compiler reload vz[k]
    double acc = -W[k] * vzk;
    if (!row_mask.empty() && !row_mask[k]) {
      oz[k] = acc;
      continue;
    }
    for (int p = ap[k], end = ap[k + 1]; p < end; ++p) {
      const int j = ai[p];
      ox[j] += av[p] * vzk;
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

void QpSolver::Impl::clearBorder() {
  border_rows.clear();
  border_added.clear();
  border_slot.assign(mc, -1);
  border_f_cols = 0;
}

// Sets the border to the rows where `active` differs from `factored`
// (the active set K0 was factored with). False if it is too large or S is
// numerically singular: the caller factorises instead.
bool QpSolver::Impl::setBorder(const std::vector<char>& active, const std::vector<char>& factored) {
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
void QpSolver::Impl::applyInverse(VectorXd& b) {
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
  kkt.forwardDense(b.data(), border_u.data());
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
VectorXd QpSolver::Impl::solveKkt(const VectorXd& W, const VectorXd& rhs) {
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
  if (rnorm > tol && reg_primal < reg) refinement_stalled = true;
  return v;
}

}  // namespace ironflight::qp
