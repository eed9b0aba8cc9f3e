// Plain-text file format of a QpProblem ("ironflight-qp 1"), so that a QP
// captured from the MPC can be replayed by `qp_solve` or a test.
//
//   ironflight-qp 1          header, exactly
//   dimensions <n> <m>       variables, constraint rows
//   P <nnz>                  then nnz lines "<row> <col> <value>", 0-based,
//                            upper triangle only (row ≤ col), no duplicates
//   A <nnz>                  then nnz lines "<row> <col> <value>", 0-based
//   q                        then n lines, one value each
//   l                        then m lines: a value, inf or -inf
//   u                        then m lines: a value, inf or -inf
//   end
//
// Blank lines and lines starting with '#' are ignored anywhere. Values of P,
// A and q must be finite; bounds may be ±inf but never NaN. Structural checks
// of the problem itself (l ≤ u, symmetry, ...) are left to validateProblem().
#pragma once

#include "ironflight/qp/qp_solver.hpp"

#include <stdexcept>
#include <string>

namespace ironflight::qp {

// Malformed file: what() is "<path>:<line>: <what is wrong>".
class QpFileError : public std::runtime_error {
 public:
  // line: 1-based line of the file (blank and comment lines counted), 0 if it could not be opened; line() returns it.
  QpFileError(const std::string& path, int line, const std::string& what);
  int line() const { return line_; }

 private:
  int line_;
};

// Throws QpFileError (malformed or unreadable file, line 0 when unreadable).
QpProblem readQp(const std::string& path);
// Writes with 17 significant digits (exact round trip). P is written as its
// upper triangle. Throws std::invalid_argument if validateProblem() fails,
// std::runtime_error if the file cannot be written.
void writeQp(const std::string& path, const QpProblem& problem);

}  // namespace ironflight::qp
