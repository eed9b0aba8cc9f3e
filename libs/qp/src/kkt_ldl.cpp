#include "kkt_ldl.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

extern "C" {
#include <amd.h>
#include <cholmod.h>
#include <ldl.h>
}

namespace ironflight::qp::detail {

namespace {

// y[li[p]] −= lx[p]·a for p in [begin, end). The rows li[begin..end) of a
// column of L are distinct, so with SSE2 two entries go through one multiply
// and one subtraction (each lane the scalar operations, bit-identical): the
// loop overhead and the scalar arithmetic were ~40 % of the instructions of
// the factorisation.
[[gnu::always_inline]] inline void scatterSub(double* y, const int* li, const double* lx, int begin, int end,
                                              double a) {
  int p = begin;
#if defined(__SSE2__)
  // One pair per trip and a scalar tail: the setup of a longer unrolled loop
  // cost more than it saved on the MPC's short columns.
  const __m128d va = _mm_set1_pd(a);
  for (; p + 1 < end; p += 2) {
    double *y0 = y + li[p], *y1 = y + li[p + 1];
    const __m128d v01 = _mm_sub_pd(_mm_loadh_pd(_mm_load_sd(y0), y1), _mm_mul_pd(_mm_loadu_pd(lx + p), va));
    _mm_storel_pd(y0, v01);
    _mm_storeh_pd(y1, v01);
  }
  if (p < end) y[li[p]] -= lx[p] * a;
#else
  for (; p + 4 <= end; p += 4) {
    y[li[p]] -= lx[p] * a;
    y[li[p + 1]] -= lx[p + 1] * a;
    y[li[p + 2]] -= lx[p + 2] * a;
    y[li[p + 3]] -= lx[p + 3] * a;
  }
  for (; p < end; ++p) y[li[p]] -= lx[p] * a;
#endif
}

// y[r] −= x[r]·a for r in [0, len): a column's run of consecutive rows, without the row indices.
[[gnu::always_inline]] inline void axpySub(double* y, const double* x, int len, double a) {
  int r = 0;
#if defined(__SSE2__)
  const __m128d va = _mm_set1_pd(a);
  for (; r + 1 < len; r += 2)
    _mm_storeu_pd(y + r, _mm_sub_pd(_mm_loadu_pd(y + r), _mm_mul_pd(_mm_loadu_pd(x + r), va)));
#endif
  for (; r < len; ++r) y[r] -= x[r] * a;
}

// acc − Σ lx[p]·w[li[p]] for p in [begin, end), subtracted in that order; unrolled by four.
inline double gatherSub(double acc, const double* w, const int* li, const double* lx, int begin, int end) {
  int p = begin;
  for (; p + 4 <= end; p += 4) {
    acc -= lx[p] * w[li[p]];
    acc -= lx[p + 1] * w[li[p + 1]];
    acc -= lx[p + 2] * w[li[p + 2]];
    acc -= lx[p + 3] * w[li[p + 3]];
  }
  for (; p < end; ++p) acc -= lx[p] * w[li[p]];
  return acc;
}

// Multiply-adds of the LDLᵀ with ordering perm (Σ_k lnz_k², from the
// elimination tree and column counts of ldl_symbolic, no numeric work).
double factorFlops(int n, const std::vector<int>& Kp, const std::vector<int>& Ki, const std::vector<int>& perm) {
  std::vector<int> pinv(n), Cp(n + 1, 0), Ci(Kp[n]), next(n);
  for (int k = 0; k < n; ++k) pinv[perm[k]] = k;
  for (int j = 0; j < n; ++j)
    for (int p = Kp[j]; p < Kp[j + 1]; ++p) ++Cp[std::max(pinv[Ki[p]], pinv[j]) + 1];
  for (int j = 0; j < n; ++j) Cp[j + 1] += Cp[j];
  std::copy(Cp.begin(), Cp.end() - 1, next.begin());
  for (int j = 0; j < n; ++j)
    for (int p = Kp[j]; p < Kp[j + 1]; ++p) {
      const int a = pinv[Ki[p]], b = pinv[j];
      Ci[next[std::max(a, b)]++] = std::min(a, b);
    }
  std::vector<int> Lp(n + 1), parent(n), lnz(n), flag(n);
  ldl_symbolic(n, Cp.data(), Ci.data(), Lp.data(), parent.data(), lnz.data(), flag.data(), nullptr, nullptr);
  double flops = 0.0;
  for (int k = 0; k < n; ++k) flops += static_cast<double>(lnz[k]) * lnz[k];
  return flops;
}

// CHOLMOD's nested dissection (METIS separators, CAMD on the leaves) of the
// pattern of K. Returns false if CHOLMOD fails (the caller keeps AMD).
bool nestedDissection(int n, const std::vector<int>& Kp, const std::vector<int>& Ki, std::vector<int>& perm) {
  cholmod_common cm;
  cholmod_start(&cm);
  cm.print = 0;
  bool ok = false;
  cholmod_sparse* A = cholmod_allocate_sparse(n, n, Kp[n], 1, 1, 1, CHOLMOD_PATTERN, &cm);
  if (A) {
    std::copy(Kp.begin(), Kp.end(), static_cast<int*>(A->p));
    std::copy(Ki.begin(), Ki.begin() + Kp[n], static_cast<int*>(A->i));
    std::vector<int> cparent(n), cmember(n);
    perm.assign(n, 0);
    ok = cholmod_nested_dissection(A, nullptr, 0, perm.data(), cparent.data(), cmember.data(), &cm) >= 0 &&
         cm.status == CHOLMOD_OK;
    cholmod_free_sparse(&A, &cm);
  }
  cholmod_finish(&cm);
  return ok;
}

}  // namespace

void KktLdl::analyse(int n, const std::vector<int>& Kp, const std::vector<int>& Ki,
                     const std::vector<int>& expected_sign) {
  n_ = n;
  expected_sign_ = expected_sign;
  nested_dissection_tried_ = false;
  perm_.assign(n, 0);
  ordering_ = "amd";
  flops_ = 0.0;
  if (n > 0) {
    double control[AMD_CONTROL];
    double info[AMD_INFO];
    amd_defaults(control);
    const int status = amd_order(n, Kp.data(), Ki.data(), perm_.data(), control, info);
    if (status != AMD_OK && status != AMD_OK_BUT_JUMBLED) {
      throw std::runtime_error("KKT ordering: amd_order failed with status " + std::to_string(status));
    }
    flops_ = factorFlops(n, Kp, Ki, perm_);
    // AMD again with rows of more than max(16, √n) entries taken out and ordered last
    // (AMD_DENSE = 1 instead of 10): the MPC's few variables that appear at every stage of
    // the horizon then join the last pivots instead of drawing the greedy ordering into
    // a dense trailing block (~10 % fewer operations on the MPC's KKT). As cheap as AMD.
    // Skipped if no row is that dense (AMD's test: degree in K + Kᵀ above the threshold).
    std::vector<int> degree(n, 0);
    for (int j = 0; j < n; ++j)
      for (int p = Kp[j]; p < Kp[j + 1]; ++p)
        if (Ki[p] != j) {
          ++degree[j];
          ++degree[Ki[p]];
        }
    const double dense_threshold = std::max(16.0, kHubDenseFactor * std::sqrt(static_cast<double>(n)));
    const bool has_dense_rows = *std::max_element(degree.begin(), degree.end()) > dense_threshold;
    control[AMD_DENSE] = kHubDenseFactor;
    std::vector<int> hub_last(n, 0);
    const int hub_status = has_dense_rows ? amd_order(n, Kp.data(), Ki.data(), hub_last.data(), control, info) : -1;
    if ((hub_status == AMD_OK || hub_status == AMD_OK_BUT_JUMBLED) && info[AMD_NDENSE] > 0) {
      const double f = factorFlops(n, Kp, Ki, hub_last);
      if (f < flops_) {
        perm_ = std::move(hub_last);
        flops_ = f;
        ordering_ = "amd, dense rows last";
      }
    }
  }
  buildSymbolic(Kp, Ki);
}

bool KktLdl::tryNestedDissection(const std::vector<int>& Kp, const std::vector<int>& Ki) {
  if (nested_dissection_tried_) return false;
  nested_dissection_tried_ = true;
  if (n_ < kNestedDissectionMinSize) return false;
  // AMD is greedy; on the long chains of an MPC horizon nested dissection can
  // need fewer operations (ironflight MPC: ~14 % fewer than the AMD orderings
  // of analyse()). METIS costs several times AMD, so it is only tried once the
  // pattern is being reused (the caller's choice) and kept if it is cheaper.
  std::vector<int> nd;
  if (!nestedDissection(n_, Kp, Ki, nd)) return false;
  const double f = factorFlops(n_, Kp, Ki, nd);
  if (!(f < flops_)) return false;
  perm_ = std::move(nd);
  flops_ = f;
  ordering_ = "nested dissection";
  buildSymbolic(Kp, Ki);
  return true;
}

void KktLdl::buildSymbolic(const std::vector<int>& Kp, const std::vector<int>& Ki) {
  const int n = n_;
  const int nnz = Kp[n];
  pinv_.assign(n, 0);
  for (int k = 0; k < n; ++k) pinv_[perm_[k]] = k;

  // Permuted upper triangle: K entry (i, j) goes to C(min(pi, pj), max(pi, pj)).
  std::vector<int> count(n + 1, 0);
  for (int j = 0; j < n; ++j) {
    for (int p = Kp[j]; p < Kp[j + 1]; ++p) {
      const int pi = pinv_[Ki[p]], pj = pinv_[j];
      ++count[std::max(pi, pj)];
    }
  }
  Cp_.assign(n + 1, 0);
  for (int j = 0; j < n; ++j) Cp_[j + 1] = Cp_[j] + count[j];
  std::vector<int> next(Cp_.begin(), Cp_.end() - 1);
  Ci_.assign(nnz, 0);
  k_to_c_.assign(nnz, 0);
  for (int j = 0; j < n; ++j) {
    for (int p = Kp[j]; p < Kp[j + 1]; ++p) {
      const int pi = pinv_[Ki[p]], pj = pinv_[j];
      const int col = std::max(pi, pj), row = std::min(pi, pj);
      const int slot = next[col]++;
      Ci_[slot] = row;
      k_to_c_[p] = slot;
    }
  }
  Cx_.assign(nnz, 0.0);

  Lp_.assign(n + 1, 0);
  std::vector<int> parent(n, 0), lnz(n, 0), flag(n, -1), pattern(n, 0);
  D_.assign(n, 0.0);
  Y_.assign(n, 0.0);
  work_.assign(n, 0.0);
  if (n > 0) {
    ldl_symbolic(n, Cp_.data(), Ci_.data(), Lp_.data(), parent.data(), lnz.data(), flag.data(), nullptr, nullptr);
  }
  // Row patterns of L in the order ldl_numeric visits them (its elimination
  // tree walk, replayed once here): row k of L is rows_[row_p_[k] .. row_p_[k+1])
  // with slots row_slot_ in Li/Lx; Li is fixed by the pattern, so factor()
  // only does ldl_numeric's arithmetic, in the same order.
  const int lnz_total = Lp_[n];
  Li_.assign(std::max(lnz_total, 1), 0);
  Lx_.assign(std::max(lnz_total, 1), 0.0);
  row_p_.assign(n + 1, 0);
  rows_.assign(std::max(lnz_total, 1), 0);
  row_slot_.assign(std::max(lnz_total, 1), 0);
  std::fill(flag.begin(), flag.end(), -1);
  std::vector<int> filled(n, 0);
  int t = 0;
  for (int k = 0; k < n; ++k) {
    int top = n;
    flag[k] = k;
    for (int p = Cp_[k]; p < Cp_[k + 1]; ++p) {
      int i = Ci_[p];
      if (i > k) continue;
      int len = 0;
      for (; flag[i] != k; i = parent[i]) {
        pattern[len++] = i;
        flag[i] = k;
      }
      while (len > 0) pattern[--top] = pattern[--len];
    }
    for (; top < n; ++top) {
      const int i = pattern[top];
      const int slot = Lp_[i] + filled[i]++;
      Li_[slot] = k;
      rows_[t] = i;
      row_slot_[t++] = slot;
    }
    row_p_[k + 1] = t;
  }
  // Row-major copy of L for solve()'s forward substitution: row k's columns
  // ascending (the order in which the column-oriented forward pass updates w[k]).
  row_col_.assign(std::max(lnz_total, 1), 0);
  row_pos_.assign(std::max(lnz_total, 1), 0);
  Lxr_.assign(std::max(lnz_total, 1), 0.0);
  {
    std::vector<int> next(row_p_.begin(), row_p_.end() - 1), pos_of_slot(std::max(lnz_total, 1), 0);
    for (int j = 0; j < n; ++j) {
      for (int p = Lp_[j]; p < Lp_[j + 1]; ++p) {
        const int q = next[Li_[p]]++;
        row_col_[q] = j;
        pos_of_slot[p] = q;
      }
    }
    for (int q = 0; q < lnz_total; ++q) row_pos_[q] = pos_of_slot[row_slot_[q]];
  }
  // Start of the trailing run of consecutive rows of each (row k, column i) update of factor(): slots
  // [row_run_[t], row_slot_[t]) of column i hold consecutive rows (empty runs of fewer than kMinRun rows).
  row_run_.assign(std::max(lnz_total, 1), 0);
  {
    std::vector<int> run_start(std::max(lnz_total, 1), 0);  // first slot of the run of consecutive rows
    const int *lp = Lp_.data(), *li = Li_.data(), *rows = rows_.data(), *rslot = row_slot_.data();
    int* rs = run_start.data();
    for (int j = 0; j < n; ++j)
      for (int p = lp[j]; p < lp[j + 1]; ++p) rs[p] = p > lp[j] && li[p - 1] == li[p] - 1 ? rs[p - 1] : p;
    int* rr = row_run_.data();
    for (int q = 0; q < lnz_total; ++q) {
      const int end = rslot[q], run = end > lp[rows[q]] ? rs[end - 1] : end;
      rr[q] = end - run >= kMinRun ? run : end;
    }
  }
  expected_sign_c_.assign(n, 1);
  for (int k = 0; k < n; ++k) expected_sign_c_[k] = expected_sign_[perm_[k]];
}

bool KktLdl::factor(const std::vector<double>& Kx) {
  // k_to_c_ is a bijection onto the slots of C: plain stores, no clearing first.
  for (size_t p = 0; p < k_to_c_.size(); ++p) Cx_[k_to_c_[p]] = Kx[p];
  if (n_ == 0) return true;
  // ldl_numeric's up-looking factorisation on the row patterns of analyse():
  // the same operations in the same order (bit-identical factors), without
  // the elimination tree walk and the writes of Li.
  const int *cp = Cp_.data(), *ci = Ci_.data(), *lp = Lp_.data(), *li = Li_.data();
  const int *rp = row_p_.data(), *rows = rows_.data(), *rslot = row_slot_.data(), *rpos = row_pos_.data();
  const int* rrun = row_run_.data();
  const double* cx = Cx_.data();
  double *lx = Lx_.data(), *lxr = Lxr_.data(), *d = D_.data(), *y = Y_.data();
  for (int k = 0; k < n_; ++k) {
    y[k] = 0.0;
    for (int p = cp[k]; p < cp[k + 1]; ++p) y[ci[p]] += cx[p];  // C is upper triangular: every ci[p] <= k
    double dk = y[k];
    y[k] = 0.0;
    for (int t = rp[k]; t < rp[k + 1]; ++t) {
      const int i = rows[t], end = rslot[t];
      const double yi = y[i];
      y[i] = 0.0;
      // The part of column i above row k ends in a run of consecutive rows (a dense block of L): indexed
      // scatter up to the run, then a contiguous update. Each entry gets the same operation as in the
      // scatter, so the factor does not change.
      const int run = rrun[t];
      scatterSub(y, li, lx, lp[i], run, yi);
      if (run < end) axpySub(y + li[run], lx + run, end - run, yi);
      const double l_ki = yi / d[i];
      dk -= l_ki * yi;
      lx[end] = l_ki;
      lxr[rpos[t]] = l_ki;
    }
    d[k] = dk;
    if (dk == 0.0) return false;
  }
  min_abs_pivot_ = INFINITY;
  for (int k = 0; k < n_; ++k) {
    if (!std::isfinite(D_[k]) || D_[k] * expected_sign_c_[k] <= 0.0) return false;
    min_abs_pivot_ = std::min(min_abs_pivot_, std::abs(D_[k]));
  }
  return true;
}

void KktLdl::solve(double* b) {
  if (n_ == 0) return;
  forwardDense(b, work_.data());
  backward(work_.data(), b);
}

void KktLdl::forwardDense(const double* b, double* w) const {
  // Forward substitution by rows (a gather: fewer instructions than forward()'s
  // scatter). w[k] gets the same subtractions in the same order as in forward(),
  // plus those of zero w[j] that forward() skips: they change at most the sign
  // of an entry that is exactly zero.
  const int *perm = perm_.data(), *rp = row_p_.data(), *rc = row_col_.data();
  const double* lxr = Lxr_.data();
  for (int k = 0; k < n_; ++k) w[k] = gatherSub(b[perm[k]], w, rc, lxr, rp[k], rp[k + 1]);
}

void KktLdl::forward(const double* b, double* w) const {
  const int *perm = perm_.data(), *lp = Lp_.data(), *li = Li_.data();
  const double* lx = Lx_.data();
  for (int k = 0; k < n_; ++k) w[k] = b[perm[k]];
  // ldl_lsolve with a skip of zero entries.
  for (int j = 0; j < n_; ++j) {
    const double wj = w[j];
    if (wj == 0.0) continue;
    scatterSub(w, li, lx, lp[j], lp[j + 1], wj);
  }
}

void KktLdl::backward(double* w, double* b) const {
  if (n_ == 0) return;
  // ldl_dsolve and ldl_ltsolve in one pass: w[j] is divided by D[j] before its
  // own updates, as when the division runs first over all of w (same result).
  const int *perm = perm_.data(), *lp = Lp_.data(), *li = Li_.data();
  const double *lx = Lx_.data(), *d = D_.data();
  for (int j = n_ - 1; j >= 0; --j) {
    const double wj = gatherSub(w[j] / d[j], w, li, lx, lp[j], lp[j + 1]);
    w[j] = wj;
    b[perm[j]] = wj;
  }
}

}  // namespace ironflight::qp::detail
