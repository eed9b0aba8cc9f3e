// validateProblem(): the checks of a QpProblem before anything is built from it.
#include "qp_solver_impl.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ironflight::qp {

using detail::kInfinityThreshold;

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

}  // namespace ironflight::qp
