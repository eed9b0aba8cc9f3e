#include "kkt_ldl.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

extern "C" {
#include <amd.h>
#include <ldl.h>
}

namespace ironflight::qp::detail {

void KktLdl::analyse(int n, const std::vector<int>& Kp, const std::vector<int>& Ki,
                     const std::vector<int>& expected_sign) {
  n_ = n;
  const int nnz = Kp[n];
  perm_.assign(n, 0);
  pinv_.assign(n, 0);
  if (n > 0) {
    double control[AMD_CONTROL];
    double info[AMD_INFO];
    amd_defaults(control);
    const int status = amd_order(n, Kp.data(), Ki.data(), perm_.data(), control, info);
    if (status != AMD_OK && status != AMD_OK_BUT_JUMBLED) {
      throw std::runtime_error("KKT ordering: amd_order failed with status " + std::to_string(status));
    }
  }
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
  parent_.assign(n, 0);
  lnz_.assign(n, 0);
  flag_.assign(n, 0);
  pattern_.assign(n, 0);
  D_.assign(n, 0.0);
  Y_.assign(n, 0.0);
  work_.assign(n, 0.0);
  if (n > 0) {
    ldl_symbolic(n, Cp_.data(), Ci_.data(), Lp_.data(), parent_.data(), lnz_.data(), flag_.data(),
                 nullptr, nullptr);
  }
  Li_.assign(std::max(Lp_[n], 1), 0);
  Lx_.assign(std::max(Lp_[n], 1), 0.0);
  expected_sign_c_.assign(n, 1);
  for (int k = 0; k < n; ++k) expected_sign_c_[k] = expected_sign[perm_[k]];
}

bool KktLdl::factor(const std::vector<double>& Kx) {
  std::fill(Cx_.begin(), Cx_.end(), 0.0);
  for (size_t p = 0; p < k_to_c_.size(); ++p) Cx_[k_to_c_[p]] += Kx[p];
  if (n_ == 0) return true;
  const int done = ldl_numeric(n_, Cp_.data(), Ci_.data(), Cx_.data(), Lp_.data(), parent_.data(),
                               lnz_.data(), Li_.data(), Lx_.data(), D_.data(), Y_.data(),
                               pattern_.data(), flag_.data(), nullptr, nullptr);
  if (done != n_) return false;
  min_abs_pivot_ = INFINITY;
  for (int k = 0; k < n_; ++k) {
    if (!std::isfinite(D_[k]) || D_[k] * expected_sign_c_[k] <= 0.0) return false;
    min_abs_pivot_ = std::min(min_abs_pivot_, std::abs(D_[k]));
  }
  return true;
}

void KktLdl::solve(double* b) {
  if (n_ == 0) return;
  for (int k = 0; k < n_; ++k) work_[k] = b[perm_[k]];
  ldl_lsolve(n_, work_.data(), Lp_.data(), Li_.data(), Lx_.data());
  ldl_dsolve(n_, work_.data(), D_.data());
  ldl_ltsolve(n_, work_.data(), Lp_.data(), Li_.data(), Lx_.data());
  for (int k = 0; k < n_; ++k) b[perm_[k]] = work_[k];
}

}  // namespace ironflight::qp::detail
