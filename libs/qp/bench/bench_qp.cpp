// bench_qp: MPC-like QP, solved repeatedly with a perturbed reference.
//
// Condensed-free (sparse) MPC of three decoupled double integrators driven by
// four actuators through a fixed allocation matrix (a crude stand-in for the
// jet-thrust to CoM-acceleration map): 6 states, 4 inputs, horizon 30:
//   variables   300 = 30·(6 states + 4 inputs)
//   constraints 600 = 180 dynamics equalities + 120 input boxes
//                     + 120 input-rate boxes + 180 state boxes
// Every solve changes the reference (q) and the measured initial state (the
// bounds of the first dynamics rows) and keeps the sparsity pattern. "warm"
// passes the previous solution to warmStart(); "cold" does not. Both reuse
// the symbolic analysis of setup().
#include "ironflight/qp/qp_solver.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace ironflight::qp;
using Eigen::VectorXd;

namespace {

constexpr int kNx = 6, kNu = 4, kHorizon = 30, kSolves = 200;
constexpr double kDt = 0.05;

struct Mpc {
  QpProblem qp;
  Eigen::MatrixXd Ad, Bd;
  VectorXd Qdiag, Rdiag;
  int n = 0;
  int xIndex(int k) const { return k * (kNx + kNu); }        // x_{k+1}
  int uIndex(int k) const { return k * (kNx + kNu) + kNx; }  // u_k
};

Mpc buildMpc() {
  Mpc m;
  m.n = kHorizon * (kNx + kNu);
  m.Ad = Eigen::MatrixXd::Identity(kNx, kNx);
  m.Ad.topRightCorner(3, 3) = kDt * Eigen::MatrixXd::Identity(3, 3);
  Eigen::MatrixXd alloc(3, kNu);
  alloc << 1.0, 1.0, 0.2, 0.2,  //
      0.3, -0.3, 1.0, -1.0,     //
      0.8, 0.8, 0.8, 0.8;
  m.Bd = Eigen::MatrixXd::Zero(kNx, kNu);
  m.Bd.topRows(3) = 0.5 * kDt * kDt * alloc;
  m.Bd.bottomRows(3) = kDt * alloc;
  m.Qdiag = VectorXd(kNx);
  m.Qdiag << 10, 10, 20, 1, 1, 2;
  m.Rdiag = VectorXd::Constant(kNu, 0.1);

  std::vector<Eigen::Triplet<double>> P, A;
  for (int k = 0; k < kHorizon; ++k) {
    const double terminal = (k == kHorizon - 1) ? 10.0 : 1.0;
    for (int i = 0; i < kNx; ++i) P.emplace_back(m.xIndex(k) + i, m.xIndex(k) + i, terminal * m.Qdiag[i]);
    for (int i = 0; i < kNu; ++i) P.emplace_back(m.uIndex(k) + i, m.uIndex(k) + i, m.Rdiag[i]);
  }
  int row = 0;
  // Dynamics: x_{k+1} − A x_k − B u_k = 0 (x_0 moves to the bounds for k = 0).
  for (int k = 0; k < kHorizon; ++k, row += kNx) {
    for (int i = 0; i < kNx; ++i) {
      A.emplace_back(row + i, m.xIndex(k) + i, 1.0);
      for (int j = 0; j < kNu; ++j)
        if (m.Bd(i, j) != 0.0) A.emplace_back(row + i, m.uIndex(k) + j, -m.Bd(i, j));
      if (k > 0)
        for (int j = 0; j < kNx; ++j)
          if (m.Ad(i, j) != 0.0) A.emplace_back(row + i, m.xIndex(k - 1) + j, -m.Ad(i, j));
    }
  }
  const int input_rows = row;
  for (int k = 0; k < kHorizon; ++k, row += kNu)
    for (int j = 0; j < kNu; ++j) A.emplace_back(row + j, m.uIndex(k) + j, 1.0);
  const int rate_rows = row;
  for (int k = 0; k < kHorizon; ++k, row += kNu)
    for (int j = 0; j < kNu; ++j) {
      A.emplace_back(row + j, m.uIndex(k) + j, 1.0);
      if (k > 0) A.emplace_back(row + j, m.uIndex(k - 1) + j, -1.0);
    }
  const int state_rows = row;
  for (int k = 0; k < kHorizon; ++k, row += kNx)
    for (int i = 0; i < kNx; ++i) A.emplace_back(row + i, m.xIndex(k) + i, 1.0);
  const int mrows = row;

  m.qp.P.resize(m.n, m.n);
  m.qp.P.setFromTriplets(P.begin(), P.end());
  m.qp.A.resize(mrows, m.n);
  m.qp.A.setFromTriplets(A.begin(), A.end());
  m.qp.q = VectorXd::Zero(m.n);
  m.qp.l = VectorXd::Zero(mrows);
  m.qp.u = VectorXd::Zero(mrows);
  m.qp.l.segment(input_rows, rate_rows - input_rows).setConstant(-1.0);
  m.qp.u.segment(input_rows, rate_rows - input_rows).setConstant(1.0);
  m.qp.l.segment(rate_rows, state_rows - rate_rows).setConstant(-0.3);
  m.qp.u.segment(rate_rows, state_rows - rate_rows).setConstant(0.3);
  for (int k = 0; k < kHorizon; ++k) {
    m.qp.l.segment(state_rows + k * kNx, 3).setConstant(-2.0);  // positions
    m.qp.u.segment(state_rows + k * kNx, 3).setConstant(2.0);
    m.qp.l.segment(state_rows + k * kNx + 3, 3).setConstant(-0.8);  // velocities
    m.qp.u.segment(state_rows + k * kNx + 3, 3).setConstant(0.8);
  }
  return m;
}

// Reference r (6) and initial state x0 (6) into q and the first dynamics rows.
void setReference(Mpc& m, const VectorXd& r, const VectorXd& x0) {
  for (int k = 0; k < kHorizon; ++k) {
    const double terminal = (k == kHorizon - 1) ? 10.0 : 1.0;
    for (int i = 0; i < kNx; ++i) m.qp.q[m.xIndex(k) + i] = -terminal * m.Qdiag[i] * r[i];
  }
  const VectorXd ax0 = m.Ad * x0;
  m.qp.l.head(kNx) = ax0;
  m.qp.u.head(kNx) = ax0;
  // Rate limit of the first input relative to the previous command (taken as 0).
}

double threadCpuUs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  QpSettings settings;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--warm-start-margin") == 0 && i + 1 < argc) {
      settings.warm_start_margin = std::atof(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: bench_qp [--warm-start-margin X]\n");
      return 2;
    }
  }
  Mpc m = buildMpc();
  std::mt19937 rng(2026);
  std::normal_distribution<double> g(0.0, 1.0);
  VectorXd r(kNx), x0 = VectorXd::Zero(kNx);
  r << 1.5, -1.0, 0.8, 0, 0, 0;
  setReference(m, r, x0);

  QpSolver solver;
  const auto t0 = std::chrono::steady_clock::now();
  solver.setup(m.qp, settings);
  const double setup_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  QpResult prev = solver.solve();
  if (prev.status != QpStatus::Solved) {
    std::fprintf(stderr, "bench_qp: first solve failed: %s (%s)\n", toString(prev.status), prev.message.c_str());
    return 1;
  }

  // Same sequence of perturbed problems for both modes.
  std::vector<VectorXd> refs, inits;
  for (int s = 0; s < kSolves; ++s) {
    VectorXd rs = r, xs = x0;
    for (int i = 0; i < 3; ++i) {
      rs[i] += 0.3 * g(rng);
      xs[i] += 0.2 * g(rng);
      xs[3 + i] += 0.1 * g(rng);
    }
    refs.push_back(rs);
    inits.push_back(xs);
  }

  int failures = 0, active_total = 0, polished = 0;
  auto run = [&](bool warm, std::vector<double>& us, std::vector<double>& cpu, std::vector<double>& its) {
    QpResult last = prev;
    for (int s = 0; s < kSolves; ++s) {
      setReference(m, refs[s], inits[s]);
      const auto a = std::chrono::steady_clock::now();
      const double c0 = threadCpuUs();
      solver.updateVectors(m.qp.q, m.qp.l, m.qp.u);
      if (warm) solver.warmStart(last.x, last.y);
      const QpResult res = solver.solve();
      us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - a).count());
      cpu.push_back(threadCpuUs() - c0);
      its.push_back(res.iterations);
      if (res.status != QpStatus::Solved) {
        ++failures;
        continue;
      }
      polished += res.message == "solved (polished)";
      if (warm) {
        for (int i = 0; i < res.y.size(); ++i)  // inequality rows with a nonzero multiplier
          active_total += m.qp.l[i] != m.qp.u[i] && std::abs(res.y[i]) > 1e-6;
      }
      last = res;
    }
  };
  std::vector<double> warm_us, warm_cpu, warm_its, cold_us, cold_cpu, cold_its;
  run(true, warm_us, warm_cpu, warm_its);
  run(false, cold_us, cold_cpu, cold_its);

  std::printf("qp_mpc_like_variables: %d\n", m.n);
  std::printf("qp_mpc_like_constraints: %ld\n", static_cast<long>(m.qp.A.rows()));
  std::printf("qp_mpc_like_solves: %d\n", kSolves);
  std::printf("qp_mpc_like_failures: %d\n", failures);
  std::printf("qp_mpc_like_active_inequalities_mean: %.1f\n", static_cast<double>(active_total) / kSolves);
  std::printf("qp_mpc_like_polished_solves: %d\n", polished);
  std::printf("qp_mpc_like_setup_us: %.1f\n", setup_us);
  std::printf("qp_mpc_like_solve_us_median: %.1f\n", median(warm_us));
  std::printf("qp_mpc_like_solve_cpu_us_median: %.1f\n", median(warm_cpu));
  std::printf("qp_mpc_like_iterations_median: %.0f\n", median(warm_its));
  std::printf("qp_mpc_like_cold_solve_us_median: %.1f\n", median(cold_us));
  std::printf("qp_mpc_like_cold_solve_cpu_us_median: %.1f\n", median(cold_cpu));
  std::printf("qp_mpc_like_cold_iterations_median: %.0f\n", median(cold_its));
  std::printf("qp_mpc_like_symbolic_analyses: %d\n", solver.symbolicAnalysisCount());
  return failures == 0 ? 0 : 1;
}
