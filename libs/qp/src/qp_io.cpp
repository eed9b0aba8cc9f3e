#include "ironflight/qp/qp_io.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

namespace ironflight::qp {

QpFileError::QpFileError(const std::string& path, int line, const std::string& what)
    : std::runtime_error(path + ":" + std::to_string(line) + ": " + what), line_(line) {}

namespace {

class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path), in_(path) {
    if (!in_) throw QpFileError(path, 0, "cannot open file");
  }

  // Next non-blank, non-comment line split into tokens; false at end of file.
  bool next(std::vector<std::string>& tokens) {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_no_;
      const auto first = line.find_first_not_of(" \t\r");
      if (first == std::string::npos || line[first] == '#') continue;
      std::istringstream ss(line);
      tokens.clear();
      for (std::string t; ss >> t;) tokens.push_back(t);
      return true;
    }
    return false;
  }

  std::vector<std::string> expect(const std::string& what) {
    std::vector<std::string> t;
    if (!next(t)) fail("unexpected end of file, expected " + what);
    return t;
  }

  [[noreturn]] void fail(const std::string& what) const { throw QpFileError(path_, line_no_, what); }
  int line() const { return line_no_; }

  long parseIndex(const std::string& s, const std::string& what) const {
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || errno != 0) fail(what + ": '" + s + "' is not an integer");
    if (v < 0) fail(what + ": " + s + " is negative");
    return v;
  }

  double parseValue(const std::string& s, const std::string& what, bool allow_infinity) const {
    if (s == "inf" || s == "+inf" || s == "-inf") {
      if (!allow_infinity) fail(what + ": infinite value not allowed here");
      return s[0] == '-' ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
    }
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != '\0') fail(what + ": '" + s + "' is not a number");
    if (std::isnan(v)) fail(what + ": NaN not allowed");
    if (std::isinf(v)) fail(what + ": '" + s + "' overflows (write inf/-inf for bounds)");
    return v;
  }

 private:
  std::string path_;
  std::ifstream in_;
  int line_no_ = 0;
};

SparseMatrix readTriplets(LineReader& r, const std::string& name, long rows, long cols, bool upper) {
  const auto head = r.expect("'" + name + " <nnz>'");
  if (head.size() != 2 || head[0] != name) r.fail("expected '" + name + " <nnz>'");
  const long nnz = r.parseIndex(head[1], name + " nnz");
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(nnz);
  std::set<std::pair<long, long>> seen;
  for (long k = 0; k < nnz; ++k) {
    const auto e = r.expect(name + " entry " + std::to_string(k) + " of " + std::to_string(nnz));
    if (e.size() != 3) r.fail(name + " entry: expected '<row> <col> <value>'");
    const long i = r.parseIndex(e[0], name + " row"), j = r.parseIndex(e[1], name + " column");
    if (i >= rows || j >= cols) {
      r.fail(name + " entry (" + e[0] + "," + e[1] + ") out of range for " + std::to_string(rows) + "x" +
             std::to_string(cols));
    }
    if (upper && i > j)
      r.fail(name + " entry (" + e[0] + "," + e[1] + ") below the diagonal; store the upper triangle");
    if (!seen.insert({i, j}).second) r.fail(name + " entry (" + e[0] + "," + e[1] + ") given twice");
    t.emplace_back(static_cast<int>(i), static_cast<int>(j), r.parseValue(e[2], name + " value", false));
  }
  SparseMatrix m(rows, cols);
  m.setFromTriplets(t.begin(), t.end());
  m.makeCompressed();
  return m;
}

Eigen::VectorXd readVector(LineReader& r, const std::string& name, long size, bool allow_infinity) {
  const auto head = r.expect("'" + name + "'");
  if (head.size() != 1 || head[0] != name) r.fail("expected '" + name + "'");
  Eigen::VectorXd v(size);
  for (long k = 0; k < size; ++k) {
    const auto e = r.expect(name + " value " + std::to_string(k) + " of " + std::to_string(size));
    if (e.size() != 1) r.fail(name + " value: expected one number per line");
    v[k] = r.parseValue(e[0], name + "[" + std::to_string(k) + "]", allow_infinity);
  }
  return v;
}

void writeValue(std::FILE* f, double v) {
  if (std::isinf(v)) {
    std::fputs(v > 0 ? "inf\n" : "-inf\n", f);
  } else {
    std::fprintf(f, "%.17g\n", v);
  }
}

}  // namespace

QpProblem readQp(const std::string& path) {
  LineReader r(path);
  auto t = r.expect("header 'ironflight-qp 1'");
  if (t.size() != 2 || t[0] != "ironflight-qp") r.fail("not an ironflight-qp file (expected header 'ironflight-qp 1')");
  if (t[1] != "1") r.fail("unsupported format version '" + t[1] + "' (this reader knows version 1)");
  t = r.expect("'dimensions <n> <m>'");
  if (t.size() != 3 || t[0] != "dimensions") r.fail("expected 'dimensions <n> <m>'");
  const long n = r.parseIndex(t[1], "n"), m = r.parseIndex(t[2], "m");
  if (n < 1) r.fail("n must be at least 1");
  QpProblem p;
  p.P = readTriplets(r, "P", n, n, true);
  p.A = readTriplets(r, "A", m, n, false);
  p.q = readVector(r, "q", n, false);
  p.l = readVector(r, "l", m, true);
  p.u = readVector(r, "u", m, true);
  t = r.expect("'end'");
  if (t.size() != 1 || t[0] != "end") r.fail("expected 'end'");
  if (r.next(t)) r.fail("content after 'end'");
  return p;
}

void writeQp(const std::string& path, const QpProblem& problem) {
  const std::string invalid = validateProblem(problem);
  if (!invalid.empty()) throw std::invalid_argument("writeQp: " + invalid);
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("writeQp: cannot open '" + path + "' for writing");
  const SparseMatrix Pu = problem.P.triangularView<Eigen::Upper>();
  std::fprintf(f, "ironflight-qp 1\ndimensions %ld %ld\n", static_cast<long>(problem.P.rows()),
               static_cast<long>(problem.A.rows()));
  std::fprintf(f, "P %ld\n", static_cast<long>(Pu.nonZeros()));
  for (int j = 0; j < Pu.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(Pu, j); it; ++it)
      std::fprintf(f, "%ld %ld %.17g\n", static_cast<long>(it.row()), static_cast<long>(it.col()), it.value());
  SparseMatrix A = problem.A;
  A.makeCompressed();
  std::fprintf(f, "A %ld\n", static_cast<long>(A.nonZeros()));
  for (int j = 0; j < A.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(A, j); it; ++it)
      std::fprintf(f, "%ld %ld %.17g\n", static_cast<long>(it.row()), static_cast<long>(it.col()), it.value());
  std::fputs("q\n", f);
  for (int i = 0; i < problem.q.size(); ++i) writeValue(f, problem.q[i]);
  std::fputs("l\n", f);
  for (int i = 0; i < problem.l.size(); ++i) writeValue(f, problem.l[i]);
  std::fputs("u\n", f);
  for (int i = 0; i < problem.u.size(); ++i) writeValue(f, problem.u[i]);
  std::fputs("end\n", f);
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error("writeQp: error writing '" + path + "'");
}

}  // namespace ironflight::qp
