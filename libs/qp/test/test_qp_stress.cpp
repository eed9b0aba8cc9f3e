// Stress run (label integration, a few seconds): many random problems of
// every kind; the solver may occasionally fail to conclude, but it must never
// give a wrong verdict (Solved for an infeasible problem, a certificate for a
// feasible one), and every verdict is re-checked.
#include "ironflight/qp/qp_solver.hpp"
#include "qp_test_util.hpp"

#include <gtest/gtest.h>

using namespace ironflight::qp;
using namespace ironflight::qp::test;
using Eigen::VectorXd;

namespace {

// Boxes every variable so that a singular-P problem stays bounded.
void addBox(QpProblem& p, double bound) {
  const int n = static_cast<int>(p.q.size()), m = static_cast<int>(p.l.size());
  std::vector<Eigen::Triplet<double>> t;
  for (int j = 0; j < n; ++j)
    for (SparseMatrix::InnerIterator it(p.A, j); it; ++it) t.emplace_back(it.row(), j, it.value());
  for (int j = 0; j < n; ++j) t.emplace_back(m + j, j, 1.0);
  p.A.resize(m + n, n);
  p.A.setFromTriplets(t.begin(), t.end());
  VectorXd l(m + n), u(m + n);
  l << p.l, VectorXd::Constant(n, -bound);
  u << p.u, VectorXd::Constant(n, bound);
  p.l = l;
  p.u = u;
}

// Rows scaled by 10^[-4,4], columns by 10^[-3,3], cost by 10^[-3,3].
void badlyScale(QpProblem& p, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> e(-1.0, 1.0);
  const int n = static_cast<int>(p.q.size()), m = static_cast<int>(p.l.size());
  VectorXd R(m), C(n);
  for (int i = 0; i < m; ++i) R[i] = std::pow(10.0, 4 * e(rng));
  for (int j = 0; j < n; ++j) C[j] = std::pow(10.0, 3 * e(rng));
  const double cs = std::pow(10.0, 3 * e(rng));
  SparseMatrix t = C.asDiagonal() * p.P;
  SparseMatrix P = t * C.asDiagonal();
  p.P = cs * P;
  t = R.asDiagonal() * p.A;
  p.A = t * C.asDiagonal();
  p.q = cs * C.cwiseProduct(p.q);
  for (int i = 0; i < m; ++i) {
    p.l[i] *= R[i];
    p.u[i] *= R[i];
  }
}

}  // namespace

TEST(QpStress, RandomFeasibleProblemsAreSolved) {
  int solved = 0, polished = 0, total = 0;
  for (unsigned seed = 100; seed < 400; ++seed, ++total) {
    const int n = 5 + (seed * 7) % 80, m = 3 + (seed * 13) % 120;
    const bool singular = seed % 3 == 0;
    QpProblem p = randomFeasibleProblem(n, m, seed, singular ? 0.0 : 1e-2);
    if (singular) addBox(p, 10.0);
    const QpResult r = solveQp(p);
    ASSERT_NE(r.status, QpStatus::PrimalInfeasible) << "seed " << seed;
    ASSERT_NE(r.status, QpStatus::DualInfeasible) << "seed " << seed;
    if (r.status == QpStatus::Solved) {
      ++solved;
      polished += r.message == "solved (polished)";
      expectKkt(p, r, 1e-5);
    }
  }
  EXPECT_EQ(solved, total);
  EXPECT_GT(polished, total / 2);
  std::printf("feasible solved %d/%d, polished %d\n", solved, total, polished);
}

TEST(QpStress, BadlyScaledProblemsAreSolved) {
  int solved = 0, total = 0;
  for (unsigned seed = 500; seed < 700; ++seed, ++total) {
    const int n = 5 + (seed * 7) % 60, m = 3 + (seed * 13) % 90;
    QpProblem p = randomFeasibleProblem(n, m, seed, 1e-2);
    badlyScale(p, seed);
    const QpResult r = solveQp(p);
    ASSERT_NE(r.status, QpStatus::PrimalInfeasible) << "seed " << seed;
    ASSERT_NE(r.status, QpStatus::DualInfeasible) << "seed " << seed;
    if (r.status == QpStatus::Solved) ++solved;
    EXPECT_LT(r.iterations, 50) << "seed " << seed;
  }
  EXPECT_EQ(solved, total);
}

TEST(QpStress, InfeasibleProblemsAreDetected) {
  int primal = 0, dual = 0, total = 0;
  for (unsigned seed = 100; seed < 1100; ++seed, ++total) {
    const int n = 5 + (seed * 7) % 80, m = 3 + (seed * 13) % 120;
    const QpProblem p = randomPrimalInfeasible(n, m, seed);
    QpResult r = solveQp(p);
    ASSERT_NE(r.status, QpStatus::Solved) << "primal infeasible seed " << seed;
    ASSERT_NE(r.status, QpStatus::DualInfeasible) << "primal infeasible seed " << seed;
    primal += r.status == QpStatus::PrimalInfeasible;
    const int nd = 4 + seed % 40;
    const QpProblem d = randomDualInfeasible(nd, nd * 2 / 3, seed, seed % 2 == 1);
    r = solveQp(d);
    ASSERT_NE(r.status, QpStatus::Solved) << "dual infeasible seed " << seed;
    ASSERT_NE(r.status, QpStatus::PrimalInfeasible) << "dual infeasible seed " << seed;
    dual += r.status == QpStatus::DualInfeasible;
  }
  EXPECT_EQ(primal, total);
  // Known: seed 441 (a 5-variable unbounded LP) ends in NumericalFailure
  // with τ and κ both vanishing; no wrong verdict is allowed, a rare
  // inconclusive one is.
  EXPECT_GE(dual, total - 2);
  std::printf("primal infeasible detected %d/%d, dual infeasible detected %d/%d\n", primal, total, dual, total);
}
