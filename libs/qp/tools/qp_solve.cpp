// qp_solve FILE [--max-iter N] [--eps E] [--verbose] [--print-solution] [--help]
//
// Reads an ironflight-qp file (see ironflight/qp/qp_io.hpp, docs/qp.md),
// solves it and prints "name: value" lines. Exit code: 0 solved,
// 1 not solved (infeasible, iteration limit, numerical failure),
// 2 bad usage, unreadable/malformed file or invalid problem.
#include "ironflight/qp/qp_io.hpp"
#include "ironflight/qp/qp_solver.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

using namespace ironflight::qp;

namespace {

void usage(std::FILE* out) {
  std::fputs(
      "usage: qp_solve FILE [--max-iter N] [--eps E] [--verbose] [--print-solution] [--help]\n"
      "  Solves  min ½x'Px + q'x  s.t.  l <= Ax <= u  read from an 'ironflight-qp 1' file.\n"
      "  --max-iter N      interior-point iteration limit (default 100)\n"
      "  --eps E           absolute and relative tolerance (default 1e-8)\n"
      "  --verbose         one line per iteration\n"
      "  --print-solution  also print x[i] and y[i] lines\n"
      "  exit code: 0 solved, 1 not solved, 2 bad input\n",
      out);
}

bool parseNumber(const char* s, double& v) {
  char* end = nullptr;
  v = std::strtod(s, &end);
  return *s != '\0' && *end == '\0';
}

}  // namespace

int main(int argc, char** argv) {
  std::string file;
  QpSettings settings;
  bool print_solution = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--max-iter" || a == "--eps") {
      double v = 0;
      if (i + 1 >= argc || !parseNumber(argv[i + 1], v)) {
        std::fprintf(stderr, "qp_solve: %s needs a number\n", a.c_str());
        return 2;
      }
      ++i;
      if (a == "--max-iter") {
        if (v < 0 || v != static_cast<int>(v)) {
          std::fprintf(stderr, "qp_solve: --max-iter must be a non-negative integer\n");
          return 2;
        }
        settings.max_iterations = static_cast<int>(v);
      } else {
        if (!(v > 0)) {
          std::fprintf(stderr, "qp_solve: --eps must be positive\n");
          return 2;
        }
        settings.eps_abs = settings.eps_rel = v;
      }
    } else if (a == "--verbose") {
      settings.verbose = true;
    } else if (a == "--print-solution") {
      print_solution = true;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "qp_solve: unknown option '%s'\n", a.c_str());
      usage(stderr);
      return 2;
    } else if (file.empty()) {
      file = a;
    } else {
      std::fprintf(stderr, "qp_solve: more than one FILE given\n");
      return 2;
    }
  }
  if (file.empty()) {
    usage(stderr);
    return 2;
  }
  QpProblem problem;
  try {
    problem = readQp(file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qp_solve: %s\n", e.what());
    std::printf("status: InvalidProblem\n");
    return 2;
  }
  const QpResult r = solveQp(problem, settings);
  std::printf("status: %s\n", toString(r.status));
  std::printf("message: %s\n", r.message.c_str());
  std::printf("variables: %ld\n", static_cast<long>(problem.P.rows()));
  std::printf("constraints: %ld\n", static_cast<long>(problem.A.rows()));
  if (r.status == QpStatus::InvalidProblem) {
    std::fprintf(stderr, "qp_solve: invalid problem: %s\n", r.message.c_str());
    return 2;
  }
  std::printf("objective: %.12g\n", r.objective);
  std::printf("primal_residual: %.3e\n", r.primal_residual);
  std::printf("dual_residual: %.3e\n", r.dual_residual);
  std::printf("duality_gap: %.3e\n", r.duality_gap);
  std::printf("iterations: %d\n", r.iterations);
  std::printf("solve_time_s: %.6f\n", r.solve_time_s);
  if (print_solution) {
    for (int i = 0; i < r.x.size(); ++i) std::printf("x[%d]: %.17g\n", i, r.x[i]);
    for (int i = 0; i < r.y.size(); ++i) std::printf("y[%d]: %.17g\n", i, r.y[i]);
  }
  return r.status == QpStatus::Solved ? 0 : 1;
}
