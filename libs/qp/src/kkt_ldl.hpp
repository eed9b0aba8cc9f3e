// Internal: sparse LDLᵀ of a symmetric (quasi-definite) matrix given by its
// upper triangle in CSC form, on SuiteSparse AMD + LDL.
//
// analyse() runs once per sparsity pattern: a fill-reducing ordering (the
// cheaper of two AMD orderings; tryNestedDissection() may later replace it by
// CHOLMOD's nested dissection when that needs fewer operations), the
// permuted upper triangle C = upper(Π K Πᵀ) with a map from every entry of K to
// its slot in C, the elimination tree / column counts of L (ldl_symbolic), and
// the row patterns of L in the order ldl_numeric would find them. factor()
// stores the new values into C and runs ldl_numeric's up-looking arithmetic
// on those patterns (same operations in the same order: the factors are
// bit-identical to ldl_numeric's, without its elimination-tree walk).
// solve() substitutes forward by rows of a row-major copy of L and backward by
// its columns (ldl_dsolve and ldl_ltsolve in one pass).
#pragma once

#include <string>
#include <vector>

namespace ironflight::qp::detail {

class KktLdl {
 public:
  // Kp (size n+1), Ki: upper-triangular CSC pattern of K, diagonal present in
  // every column. expected_sign[i] = +1 or -1: sign the pivot of K(i,i) must
  // have for the matrix to be quasi-definite with the intended inertia.
  void analyse(int n, const std::vector<int>& Kp, const std::vector<int>& Ki, const std::vector<int>& expected_sign);
  // Once per analyse(): computes CHOLMOD's nested dissection of the same pattern (Kp, Ki as given to
  // analyse()) and, if its LDLᵀ needs fewer operations, redoes the symbolic analysis with it. Returns true
  // if the ordering changed (the factor must then be recomputed).
  bool tryNestedDissection(const std::vector<int>& Kp, const std::vector<int>& Ki);
  // Kx in the order of Ki. Returns false on a zero pivot or a pivot of the
  // wrong sign (the caller then increases the regularisation).
  bool factor(const std::vector<double>& Kx);
  // Solves K x = b in place (b in the original, unpermuted ordering).
  void solve(double* b);
  // The two halves of solve(), for callers that work between them (bordered
  // solves): w = L⁻¹ Π b, in the factor's ordering (zero entries of Π b are
  // skipped, so a sparse b only costs its reach), and b = Πᵀ L⁻ᵀ D⁻¹ w.
  void forward(const double* b, double* w) const;
  // forward() for a dense b: by rows of L, cheaper unless b is sparse (the result differs at most in the
  // sign of exact zeros).
  void forwardDense(const double* b, double* w) const;
  void backward(double* w, double* b) const;
  // D of the factor, in the factor's ordering.
  const std::vector<double>& pivots() const { return D_; }

  int size() const { return n_; }
  long factorNonzeros() const { return Lp_.empty() ? 0 : Lp_[n_]; }
  double minAbsPivot() const { return min_abs_pivot_; }
  // "amd", "amd, dense rows last" or "nested dissection": the ordering in use.
  const std::string& ordering() const { return ordering_; }
  // Below this size only AMD is tried (nested dissection is not worth its setup time).
  static constexpr int kNestedDissectionMinSize = 200;
  // AMD_DENSE of the second AMD ordering: rows with more than max(16, kHubDenseFactor·√n) entries go last.
  static constexpr double kHubDenseFactor = 1.0;
  // Shortest run of consecutive rows that factor() updates without row indices.
  static constexpr int kMinRun = 4;
  // Multiply-adds of the LDLᵀ with the ordering in use (Σ column count²).
  double factorOperations() const { return flops_; }

 private:
  // Everything after the ordering: C = upper(Π K Πᵀ) and its map, ldl_symbolic, row patterns of L.
  void buildSymbolic(const std::vector<int>& Kp, const std::vector<int>& Ki);

  int n_ = 0;
  std::vector<int> perm_, pinv_;       // C = Π K Πᵀ: C(i,j) = K(perm[i], perm[j])
  std::vector<int> Cp_, Ci_, k_to_c_;  // pattern of C and slot of each K entry
  std::vector<double> Cx_;
  std::vector<int> Lp_, Li_;                     // L (strict lower part, CSC), Li fixed by analyse()
  std::vector<int> row_p_, rows_, row_slot_;     // row patterns of L in ldl_numeric's order, slots in Li/Lx
  std::vector<int> row_col_, row_pos_;           // row-major L (columns ascending); row_pos_: slot of each rows_ entry
  std::vector<double> Lx_, Lxr_, D_, Y_, work_;  // Lxr_: values of the row-major L
  std::vector<int> expected_sign_, expected_sign_c_;  // in K and in C ordering
  std::vector<int> row_run_;                          // per rows_ entry: start of its run of consecutive rows
  double flops_ = 0.0;
  bool nested_dissection_tried_ = false;
  double min_abs_pivot_ = 0.0;
  std::string ordering_ = "amd";
};

}  // namespace ironflight::qp::detail
