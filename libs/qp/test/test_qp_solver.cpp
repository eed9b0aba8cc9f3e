#include "ironflight/qp/qp_solver.hpp"
#include "qp_test_util.hpp"

#include <gtest/gtest.h>

#include <limits>

using namespace ironflight::qp;
using namespace ironflight::qp::test;
using Eigen::VectorXd;

TEST(QpClosedForm, LeastNormOnHyperplane) {
  // min ½‖x‖² s.t. Σx = 1  ->  x = 1/n, y = -1/n.
  const int n = 7;
  QpProblem p;
  p.P = identity(n);
  p.q = VectorXd::Zero(n);
  p.A = dense(Eigen::MatrixXd::Ones(1, n));
  p.l = p.u = VectorXd::Ones(1);
  const QpResult r = solveQp(p);
  ASSERT_EQ(r.status, QpStatus::Solved) << r.message;
  for (int i = 0; i < n; ++i) EXPECT_NEAR(r.x[i], 1.0 / n, 1e-8);
  EXPECT_NEAR(r.y[0], -1.0 / n, 1e-8);
  EXPECT_NEAR(r.objective, 0.5 / n, 1e-9);
  expectKkt(p, r, 1e-7);
}

TEST(QpClosedForm, BoxProjection) {
  // min ½‖x − c‖² s.t. 0 ≤ x ≤ 1  ->  x = clip(c, 0, 1), y = c − x.
  const int n = 6;
  VectorXd c(n);
  c << -2.0, -0.1, 0.3, 0.9, 1.2, 5.0;
  QpProblem p;
  p.P = identity(n);
  p.q = -c;
  p.A = identity(n);
  p.l = VectorXd::Zero(n);
  p.u = VectorXd::Ones(n);
  const QpResult r = solveQp(p);
  ASSERT_EQ(r.status, QpStatus::Solved) << r.message;
  for (int i = 0; i < n; ++i) {
    const double xi = std::clamp(c[i], 0.0, 1.0);
    EXPECT_NEAR(r.x[i], xi, 1e-6) << i;
    EXPECT_NEAR(r.y[i], c[i] - xi, 1e-6) << i;
  }
  expectKkt(p, r, 1e-7);
}

TEST(QpClosedForm, HalfPlaneProjection) {
  // min x1² + x2² s.t. x1 + x2 ≥ 1  ->  x = (½, ½), y = −1 (lower bound active).
  QpProblem p;
  p.P = 2.0 * identity(2);
  p.q = VectorXd::Zero(2);
  p.A = dense(Eigen::MatrixXd::Ones(1, 2));
  p.l = VectorXd::Ones(1);
  p.u = VectorXd::Constant(1, kInf);
  const QpResult r = solveQp(p);
  ASSERT_EQ(r.status, QpStatus::Solved) << r.message;
  EXPECT_NEAR(r.x[0], 0.5, 1e-6);
  EXPECT_NEAR(r.x[1], 0.5, 1e-6);
  EXPECT_NEAR(r.y[0], -1.0, 1e-6);
  EXPECT_NEAR(r.objective, 0.5, 1e-7);
}

TEST(QpClosedForm, LinearProgramVertex) {
  // max x1 + 2 x2 s.t. x1 + x2 ≤ 4, x1 + 3 x2 ≤ 6, x ≥ 0  ->  (3, 1), value 5.
  QpProblem p;
  p.P = SparseMatrix(2, 2);
  p.q = VectorXd(2);
  p.q << -1.0, -2.0;
  Eigen::MatrixXd A(4, 2);
  A << 1, 1, 1, 3, 1, 0, 0, 1;
  p.A = dense(A);
  p.l = VectorXd(4);
  p.l << -kInf, -kInf, 0.0, 0.0;
  p.u = VectorXd(4);
  p.u << 4.0, 6.0, kInf, kInf;
  const QpResult r = solveQp(p);
  ASSERT_EQ(r.status, QpStatus::Solved) << r.message;
  EXPECT_NEAR(r.x[0], 3.0, 1e-7);
  EXPECT_NEAR(r.x[1], 1.0, 1e-7);
  EXPECT_NEAR(r.objective, -5.0, 1e-7);
  // Multipliers of the two active rows: (1/2, 1/2); bounds x ≥ 0 inactive.
  EXPECT_NEAR(r.y[0], 0.5, 1e-7);
  EXPECT_NEAR(r.y[1], 0.5, 1e-7);
  EXPECT_NEAR(r.y[2], 0.0, 1e-7);
  EXPECT_NEAR(r.y[3], 0.0, 1e-7);
  expectKkt(p, r, 1e-7);
}

TEST(QpClosedForm, UpperTriangleAndFullSymmetricPGiveTheSameSolution) {
  QpProblem full = randomFeasibleProblem(15, 20, 11);
  QpProblem upper = full;
  upper.P = full.P.triangularView<Eigen::Upper>();
  const QpResult rf = solveQp(full), ru = solveQp(upper);
  ASSERT_EQ(rf.status, QpStatus::Solved) << rf.message;
  ASSERT_EQ(ru.status, QpStatus::Solved) << ru.message;
  EXPECT_LE((rf.x - ru.x).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_NEAR(rf.objective, ru.objective, 1e-7 * (1 + std::abs(rf.objective)));
}

class QpRandomFeasible : public ::testing::TestWithParam<std::tuple<int, int, unsigned>> {};

TEST_P(QpRandomFeasible, SatisfiesKkt) {
  const auto [n, m, seed] = GetParam();
  const QpProblem p = randomFeasibleProblem(n, m, seed);
  const QpResult r = solveQp(p);
  expectKkt(p, r, 1e-6);
  EXPECT_LT(r.iterations, 60);
}

INSTANTIATE_TEST_SUITE_P(Sizes, QpRandomFeasible,
                         ::testing::Values(std::make_tuple(5, 8, 1u), std::make_tuple(5, 3, 2u),
                                           std::make_tuple(20, 30, 3u), std::make_tuple(20, 10, 4u),
                                           std::make_tuple(60, 90, 5u), std::make_tuple(60, 40, 6u),
                                           std::make_tuple(150, 200, 7u), std::make_tuple(300, 450, 8u)));

TEST(QpRandomFeasible, SingularPWithoutDiagonal) {
  for (unsigned seed = 20; seed < 25; ++seed) {
    // Box all variables so the problem stays bounded with a rank-deficient P.
    QpProblem p = randomFeasibleProblem(30, 20, seed, 0.0);
    const int n = 30, m = 20;
    SparseMatrix A(m + n, n);
    std::vector<Eigen::Triplet<double>> t;
    for (int j = 0; j < n; ++j)
      for (SparseMatrix::InnerIterator it(p.A, j); it; ++it) t.emplace_back(it.row(), j, it.value());
    for (int j = 0; j < n; ++j) t.emplace_back(m + j, j, 1.0);
    A.setFromTriplets(t.begin(), t.end());
    // Feasible point used by the generator is unknown here; solve the box
    // version only on the box rows plus the original rows made free where needed.
    VectorXd l(m + n), u(m + n);
    l << p.l, VectorXd::Constant(n, -10.0);
    u << p.u, VectorXd::Constant(n, 10.0);
    p.A = A;
    p.l = l;
    p.u = u;
    const QpResult r = solveQp(p);
    expectKkt(p, r, 1e-6);
  }
}

TEST(QpDegenerate, RedundantConstraints) {
  // x1 + x2 ≤ 1 written three times (twice scaled), plus redundant equality copies.
  QpProblem p;
  p.P = identity(3);
  p.q = VectorXd(3);
  p.q << -2.0, -2.0, 0.0;
  Eigen::MatrixXd A(5, 3);
  A << 1, 1, 0,  //
      2, 2, 0,   //
      1, 1, 0,   //
      0, 0, 1,   // x3 = 0.5
      0, 0, 2;   // 2 x3 = 1 (same equality)
  p.A = dense(A);
  p.l = VectorXd(5);
  p.l << -kInf, -kInf, -kInf, 0.5, 1.0;
  p.u = VectorXd(5);
  p.u << 1.0, 2.0, 1.0, 0.5, 1.0;
  const QpResult r = solveQp(p);
  ASSERT_EQ(r.status, QpStatus::Solved) << r.message;
  EXPECT_NEAR(r.x[0], 0.5, 1e-7);
  EXPECT_NEAR(r.x[1], 0.5, 1e-7);
  EXPECT_NEAR(r.x[2], 0.5, 1e-7);
  // Total multiplier on the x1 + x2 direction is 1.5 (split among the copies).
  EXPECT_NEAR(r.y[0] + 2 * r.y[1] + r.y[2], 1.5, 1e-6);
  expectKkt(p, r, 1e-7);
}

TEST(QpDegenerate, ActiveConstraintWithZeroMultiplier) {
  // Unconstrained minimiser c lies exactly on the bounds x1 ≤ c1, x2 ≥ c2:
  // active but with zero multipliers (weakly active, no strict complementarity).
  QpProblem p;
  p.P = identity(2);
  VectorXd c(2);
  c << 0.7, -0.3;
  p.q = -c;
  p.A = identity(2);
  p.l = VectorXd(2);
  p.l << -kInf, c[1];
  p.u = VectorXd(2);
  p.u << c[0], kInf;
  // Polished (default): exact up to rounding.
  const QpResult r = solveQp(p);
  ASSERT_EQ(r.status, QpStatus::Solved) << r.message;
  EXPECT_NE(r.message.find("polished"), std::string::npos) << r.message;
  EXPECT_NEAR(r.x[0], c[0], 1e-9);
  EXPECT_NEAR(r.x[1], c[1], 1e-9);
  EXPECT_NEAR(r.y[0], 0.0, 1e-9);
  EXPECT_NEAR(r.y[1], 0.0, 1e-9);
  expectKkt(p, r, 1e-7);
  // Without polishing an interior-point iterate converges like sqrt(gap):
  // x and y are only accurate to ~sqrt(eps) here.
  QpSettings no_polish;
  no_polish.polish = false;
  const QpResult rn = solveQp(p, no_polish);
  ASSERT_EQ(rn.status, QpStatus::Solved) << rn.message;
  EXPECT_EQ(rn.message, "solved");
  EXPECT_NEAR(rn.x[0], c[0], 2e-4);
  EXPECT_NEAR(rn.x[1], c[1], 2e-4);
  EXPECT_NEAR(rn.y[0], 0.0, 2e-4);
  EXPECT_NEAR(rn.y[1], 0.0, 2e-4);
  expectKkt(p, rn, 1e-7);
}

TEST(QpPolish, NeverWorseThanTheInteriorPointIterate) {
  for (unsigned seed = 60; seed < 70; ++seed) {
    const QpProblem p = randomFeasibleProblem(40, 60, seed);
    QpSettings off;
    off.polish = false;
    const QpResult a = solveQp(p), b = solveQp(p, off);
    expectKkt(p, a, 1e-6);
    expectKkt(p, b, 1e-6);
    EXPECT_NEAR(a.objective, b.objective, 1e-6 * (1 + std::abs(b.objective))) << "seed " << seed;
    if (a.message == "solved (polished)") {
      EXPECT_LE(a.duality_gap, std::max(b.duality_gap, 1e-9)) << "seed " << seed;
    }
  }
}

TEST(QpIllConditioned, ConditionNumber1e8) {
  const int n = 12, m = 18;
  std::mt19937 rng(42);
  Eigen::MatrixXd G = Eigen::MatrixXd::NullaryExpr(n, n, [&]() { return std::normal_distribution<double>()(rng); });
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(G).householderQ();
  VectorXd eig(n);
  for (int i = 0; i < n; ++i) eig[i] = std::pow(10.0, 8.0 * i / (n - 1));  // 1 .. 1e8
  const Eigen::MatrixXd Pd = Q * eig.asDiagonal() * Q.transpose();
  QpProblem p = randomFeasibleProblem(n, m, 43);
  p.P = dense(0.5 * (Pd + Pd.transpose()));
  const QpResult r = solveQp(p);
  expectKkt(p, r, 1e-6);
  // Compare against the same problem solved with a looser/independent route:
  // the objective must not be beaten by the feasible points of a second solve.
  QpSettings tight;
  tight.eps_abs = tight.eps_rel = 1e-10;
  const QpResult rt = solveQp(p, tight);
  ASSERT_EQ(rt.status, QpStatus::Solved) << rt.message;
  EXPECT_NEAR(r.objective, rt.objective, 1e-6 * (1 + std::abs(rt.objective)));
}

TEST(QpStructure, EqualityOnlyMatchesKktSolve) {
  const int n = 25, m = 10;
  std::mt19937 rng(5);
  QpProblem p;
  p.P = randomPsd(n, 0.3, 0.5, rng);
  p.q = VectorXd::NullaryExpr(n, [&]() { return std::normal_distribution<double>()(rng); });
  p.A = randomSparse(m, n, 0.3, rng);
  p.l = p.u = VectorXd::NullaryExpr(m, [&]() { return std::normal_distribution<double>()(rng); });
  const QpResult r = solveQp(p);
  ASSERT_EQ(r.status, QpStatus::Solved) << r.message;
  // Dense KKT: [P Aᵀ; A 0][x; y] = [−q; b].
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
  K.topLeftCorner(n, n) = Eigen::MatrixXd(p.P);
  K.topRightCorner(n, m) = Eigen::MatrixXd(p.A).transpose();
  K.bottomLeftCorner(m, n) = Eigen::MatrixXd(p.A);
  VectorXd rhs(n + m);
  rhs << -p.q, p.l;
  const VectorXd sol = K.fullPivLu().solve(rhs);
  EXPECT_LE((r.x - sol.head(n)).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_LE((r.y - sol.tail(m)).lpNorm<Eigen::Infinity>(), 1e-5);
}

TEST(QpStructure, BoxOnly) {
  const int n = 40;
  std::mt19937 rng(9);
  QpProblem p;
  p.P = randomPsd(n, 0.2, 0.1, rng);
  p.q = VectorXd::NullaryExpr(n, [&]() { return 5.0 * std::normal_distribution<double>()(rng); });
  p.A = identity(n);
  p.l = VectorXd::Constant(n, -1.0);
  p.u = VectorXd::Constant(n, 1.0);
  p.l[3] = -kInf;  // some one-sided boxes
  p.u[7] = kInf;
  const QpResult r = solveQp(p);
  expectKkt(p, r, 1e-7);
  int active = 0;
  for (int i = 0; i < n; ++i) active += std::abs(std::abs(r.x[i]) - 1.0) < 1e-6;
  EXPECT_GT(active, 0) << "test is meant to exercise active bounds";
}

TEST(QpStructure, RandomLinearPrograms) {
  for (unsigned seed = 30; seed < 36; ++seed) {
    std::mt19937 rng(seed);
    const int n = 20, m = 15;
    QpProblem p;
    p.P = SparseMatrix(n, n);
    p.q = VectorXd::NullaryExpr(n, [&]() { return std::normal_distribution<double>()(rng); });
    const SparseMatrix R = randomSparse(m, n, 0.3, rng);
    std::vector<Eigen::Triplet<double>> t;
    for (int j = 0; j < n; ++j)
      for (SparseMatrix::InnerIterator it(R, j); it; ++it) t.emplace_back(it.row(), j, it.value());
    for (int j = 0; j < n; ++j) t.emplace_back(m + j, j, 1.0);
    p.A.resize(m + n, n);
    p.A.setFromTriplets(t.begin(), t.end());
    // Feasible at x = 0, bounded by the box.
    p.l = VectorXd(m + n);
    p.u = VectorXd(m + n);
    p.l << VectorXd::Constant(m, -kInf), VectorXd::Constant(n, -2.0);
    p.u << VectorXd::Constant(m, 1.0), VectorXd::Constant(n, 2.0);
    const QpResult r = solveQp(p);
    expectKkt(p, r, 1e-7);
  }
}

TEST(QpWarmStart, UpdatedVectorsSamePatternGiveTheRightAnswer) {
  QpProblem p = randomFeasibleProblem(80, 120, 77);
  QpSolver solver;
  solver.setup(p);
  QpResult r = solver.solve();
  expectKkt(p, r, 1e-6);
  std::mt19937 rng(78);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < 5; ++k) {
    QpProblem p2 = solver.problem();
    for (int i = 0; i < p2.q.size(); ++i) p2.q[i] += 0.3 * g(rng);
    for (int i = 0; i < p2.l.size(); ++i) {
      const double shift = 0.05 * g(rng);
      if (std::isfinite(p2.l[i])) p2.l[i] += shift;
      if (std::isfinite(p2.u[i])) p2.u[i] += shift;  // same shift keeps l ≤ u, equalities stay equalities
    }
    solver.updateVectors(p2.q, p2.l, p2.u);
    solver.warmStart(r.x, r.y);
    const QpResult warm = solver.solve();
    expectKkt(p2, warm, 1e-6);
    const QpResult cold = solveQp(p2);
    ASSERT_EQ(cold.status, QpStatus::Solved);
    EXPECT_NEAR(warm.objective, cold.objective, 1e-6 * (1 + std::abs(cold.objective)));
    r = warm;
  }
  EXPECT_EQ(solver.symbolicAnalysisCount(), 1) << "same pattern must reuse the symbolic analysis";
}

TEST(QpWarmStart, UpdatedMatrixValuesReuseSymbolicAnalysis) {
  QpProblem p = randomFeasibleProblem(40, 60, 91);
  QpSolver solver;
  solver.setup(p);
  ASSERT_EQ(solver.solve().status, QpStatus::Solved);
  QpProblem p2 = solver.problem();
  for (int k = 0; k < p2.A.nonZeros(); ++k) p2.A.valuePtr()[k] *= 1.1;
  for (int k = 0; k < p2.P.nonZeros(); ++k) p2.P.valuePtr()[k] *= 0.9;
  solver.updateMatrices(p2.P, p2.A);
  const QpResult r = solver.solve();
  expectKkt(p2, r, 1e-6);
  EXPECT_EQ(solver.symbolicAnalysisCount(), 1);
  const QpResult cold = solveQp(p2);
  ASSERT_EQ(cold.status, QpStatus::Solved);
  EXPECT_NEAR(r.objective, cold.objective, 1e-6 * (1 + std::abs(cold.objective)));
}

TEST(QpWarmStart, BoundBecomingInfiniteRedoesTheAnalysisAndStaysCorrect) {
  QpProblem p = randomFeasibleProblem(30, 40, 93);
  QpSolver solver;
  solver.setup(p);
  ASSERT_EQ(solver.solve().status, QpStatus::Solved);
  VectorXd u = p.u;
  for (int i = 0; i < u.size(); ++i)
    if (std::isfinite(u[i]) && p.l[i] != p.u[i]) {
      u[i] = kInf;
      break;
    }
  solver.updateVectors(p.q, p.l, u);
  QpProblem p2 = p;
  p2.u = u;
  expectKkt(p2, solver.solve(), 1e-6);
  EXPECT_EQ(solver.symbolicAnalysisCount(), 2);
}

TEST(QpLimits, IterationLimitIsReported) {
  const QpProblem p = randomFeasibleProblem(50, 70, 3);
  QpSettings s;
  s.max_iterations = 2;
  const QpResult r = solveQp(p, s);
  EXPECT_EQ(r.status, QpStatus::IterationLimit);
  EXPECT_EQ(r.iterations, 2);
  EXPECT_EQ(r.x.size(), 50);
}

TEST(QpLimits, TimeLimitIsReportedAsIterationLimit) {
  const QpProblem p = randomFeasibleProblem(150, 200, 12);
  QpSettings s;
  s.time_limit_s = 1e-9;  // expires before the first Newton step
  const QpResult r = solveQp(p, s);
  EXPECT_EQ(r.status, QpStatus::IterationLimit);
  EXPECT_NE(r.message.find("time limit"), std::string::npos) << r.message;
  EXPECT_LT(r.iterations, 3);
  s.time_limit_s = 10.0;  // generous: solves normally
  EXPECT_EQ(solveQp(p, s).status, QpStatus::Solved);
}

TEST(QpInvalid, RejectsMalformedProblems) {
  const QpProblem good = randomFeasibleProblem(6, 5, 1);
  ASSERT_TRUE(validateProblem(good).empty());
  auto expectInvalid = [](const QpProblem& p, const std::string& word) {
    const QpResult r = solveQp(p);
    EXPECT_EQ(r.status, QpStatus::InvalidProblem);
    EXPECT_NE(r.message.find(word), std::string::npos) << r.message;
  };
  QpProblem p = good;
  p.q = VectorXd::Zero(5);
  expectInvalid(p, "q");
  p = good;
  p.l = VectorXd::Zero(4);
  expectInvalid(p, "l/u");
  p = good;
  p.A = SparseMatrix(5, 7);
  expectInvalid(p, "A");
  p = good;
  p.P = SparseMatrix(6, 5);
  expectInvalid(p, "square");
  p = good;
  p.l[2] = p.u[2] + 1.0;
  expectInvalid(p, "l[2]");
  p = good;
  p.q[1] = std::nan("");
  expectInvalid(p, "q[1]");
  p = good;
  p.u[0] = std::nan("");
  expectInvalid(p, "NaN");
  p = good;
  p.A.valuePtr()[0] = std::numeric_limits<double>::infinity();
  expectInvalid(p, "A(");
  p = good;
  p.P.coeffRef(1, 0) += 0.5;  // breaks symmetry
  expectInvalid(p, "symmetric");
  p = good;
  p.P.coeffRef(2, 2) = -1.0;
  expectInvalid(p, "semidefinite");
  p = good;
  p.l[0] = kInf;
  p.u[0] = kInf;
  expectInvalid(p, "row 0");
}

TEST(QpStatusNames, ToString) {
  EXPECT_STREQ(toString(QpStatus::Solved), "Solved");
  EXPECT_STREQ(toString(QpStatus::PrimalInfeasible), "PrimalInfeasible");
  EXPECT_STREQ(toString(QpStatus::DualInfeasible), "DualInfeasible");
  EXPECT_STREQ(toString(QpStatus::IterationLimit), "IterationLimit");
  EXPECT_STREQ(toString(QpStatus::NumericalFailure), "NumericalFailure");
  EXPECT_STREQ(toString(QpStatus::InvalidProblem), "InvalidProblem");
}

TEST(QpWarmStart, UpdateValuesWithANewPatternRedoesTheSetup) {
  QpProblem p = randomFeasibleProblem(25, 30, 95);
  QpSolver solver;
  solver.setup(p);
  ASSERT_EQ(solver.solve().status, QpStatus::Solved);
  // A different problem with another sparsity pattern and another row count.
  const QpProblem p2 = randomFeasibleProblem(25, 35, 96);
  solver.updateValues(p2.q, p2.l, p2.u, p2.P, p2.A);
  const QpResult r = solver.solve();
  expectKkt(p2, r, 1e-6);
  EXPECT_EQ(solver.symbolicAnalysisCount(), 2);
}

TEST(QpWarmStart, UpdateValuesWithBadMatrixValuesIsInvalidUntilGoodValuesCome) {
  const QpProblem p = randomFeasibleProblem(25, 30, 97);
  QpSolver solver;
  solver.setup(p);
  ASSERT_EQ(solver.solve().status, QpStatus::Solved);
  // Same pattern, a NaN in P: validated once, by the vector half of updateValues().
  QpProblem bad = p;
  bad.P.valuePtr()[0] = std::numeric_limits<double>::quiet_NaN();
  solver.updateValues(bad.q, bad.l, bad.u, bad.P, bad.A);
  const QpResult r_bad = solver.solve();
  EXPECT_EQ(r_bad.status, QpStatus::InvalidProblem);
  EXPECT_NE(r_bad.message.find("not finite"), std::string::npos) << r_bad.message;
  // Good values with the same pattern again: a correct solve (nothing of the bad update is reused).
  QpProblem good = p;
  good.q *= 0.5;
  solver.updateValues(good.q, good.l, good.u, good.P, good.A);
  expectKkt(good, solver.solve(), 1e-6);
  // And with an uncompressed copy of the same matrices: the same pattern, no new analysis.
  const int analyses = solver.symbolicAnalysisCount();
  SparseMatrix P_uncompressed = good.P, A_uncompressed = good.A;
  P_uncompressed.uncompress();
  A_uncompressed.uncompress();
  solver.updateValues(good.q, good.l, good.u, P_uncompressed, A_uncompressed);
  expectKkt(good, solver.solve(), 1e-6);
  EXPECT_EQ(solver.symbolicAnalysisCount(), analyses);
}

namespace {

// Sets solver up on p with the warm start's active set on and solves once.
QpResult setUpAndSolveWithWarmActiveSet(QpSolver& solver, const QpProblem& p) {
  QpSettings on;
  on.warm_start_active_set = true;
  solver.setup(p, on);
  return solver.solve();
}

// Solves p2 (the solver's pattern, new vectors) warm-started at previous.
QpResult solveWarmStarted(QpSolver& solver, const QpProblem& p2, const QpResult& previous) {
  solver.updateVectors(p2.q, p2.l, p2.u);
  solver.warmStart(previous.x, previous.y);
  return solver.solve();
}

}  // namespace

TEST(QpWarmStart, ActiveSetOfTheWarmStartSolvesWithOneFactorisation) {
  // Warm start at the solution of a slightly different problem with the same
  // active set: the active-set solve of the warm start is the answer.
  QpSolver solver;
  const QpResult r0 = setUpAndSolveWithWarmActiveSet(solver, randomFeasibleProblem(60, 90, 41));
  ASSERT_EQ(r0.status, QpStatus::Solved);
  QpProblem p2 = solver.problem();
  p2.q *= 1.0 + 1e-6;  // tiny change: same active set, new solution
  const QpResult warm = solveWarmStarted(solver, p2, r0);
  expectKkt(p2, warm, 1e-6);
  EXPECT_EQ(warm.iterations, 0) << warm.message;
  EXPECT_EQ(warm.factorizations, 1);
  EXPECT_NE(warm.message.find("active set of the warm start"), std::string::npos) << warm.message;
  // Switched off: the interior-point method runs (and agrees).
  QpSettings off;
  off.warm_start_active_set = false;
  solver.updateSettings(off);
  solver.warmStart(r0.x, r0.y);
  const QpResult ipm = solver.solve();
  expectKkt(p2, ipm, 1e-6);
  EXPECT_GT(ipm.iterations, 0);
  EXPECT_GT(ipm.factorizations, 1);
  EXPECT_NEAR(ipm.objective, warm.objective, 1e-6 * (1 + std::abs(warm.objective)));
}

TEST(QpWarmStart, WrongActiveSetInTheWarmStartStillGivesTheSolution) {
  // Warm start from the solution of a problem with other bounds: the active
  // set guess is wrong, the solver must fall back to the interior point.
  const QpProblem p = randomFeasibleProblem(60, 90, 43);
  const QpResult r = solveQp(p);
  ASSERT_EQ(r.status, QpStatus::Solved);
  QpProblem p2 = p;
  p2.q = -p.q;  // pushes the solution to other constraints
  QpSettings on;
  on.warm_start_active_set = true;
  QpSolver solver;
  solver.setup(p2, on);
  solver.warmStart(r.x, r.y);
  const QpResult warm = solver.solve();
  expectKkt(p2, warm, 1e-6);
  const QpResult cold = solveQp(p2);
  ASSERT_EQ(cold.status, QpStatus::Solved);
  EXPECT_NEAR(warm.objective, cold.objective, 1e-6 * (1 + std::abs(cold.objective)));
}

TEST(QpWarmStart, ActiveSetCorrectionsAreBorderedSolvesOnTheFirstFactor) {
  // Warm start at the solution of a problem whose linear cost differs by a few
  // percent: a few rows enter or leave the active set. The corrections of the
  // guess reuse the first factorisation (bordered solves, docs/qp.md) and the
  // result must still be the exact solution.
  QpSolver solver;
  const QpResult r0 = setUpAndSolveWithWarmActiveSet(solver, randomFeasibleProblem(60, 90, 47));
  ASSERT_EQ(r0.status, QpStatus::Solved);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  QpProblem p2 = solver.problem();
  for (int i = 0; i < p2.q.size(); ++i) p2.q[i] += noise(rng) * (1.0 + std::abs(p2.q[i]));
  const QpResult warm = solveWarmStarted(solver, p2, r0);
  expectKkt(p2, warm, 1e-6);
  EXPECT_EQ(warm.iterations, 0) << warm.message;
  EXPECT_EQ(warm.factorizations, 1);
  // More solves than one round's (a solve and its refinement steps): the
  // guess was corrected at least once.
  EXPECT_GT(warm.kkt_solves, 4);
  const QpResult cold = solveQp(p2);
  ASSERT_EQ(cold.status, QpStatus::Solved);
  EXPECT_NEAR(warm.objective, cold.objective, 1e-7 * (1 + std::abs(cold.objective)));
  EXPECT_LT((warm.x - cold.x).lpNorm<Eigen::Infinity>(), 1e-5 * (1 + cold.x.lpNorm<Eigen::Infinity>()));
}
