// Infeasibility detection: the solver must stop with PrimalInfeasible /
// DualInfeasible (not loop or claim Solved) and return a certificate that is
// checked here independently.
#include "ironflight/qp/qp_solver.hpp"
#include "qp_test_util.hpp"

#include <gtest/gtest.h>

using namespace ironflight::qp;
using namespace ironflight::qp::test;
using Eigen::VectorXd;

namespace {

// y certifies primal infeasibility: Aᵀy ≈ 0 and support_[l,u](y) < 0.
void expectPrimalCertificate(const QpProblem& p, const QpResult& r) {
  ASSERT_EQ(r.status, QpStatus::PrimalInfeasible) << toString(r.status) << ": " << r.message;
  ASSERT_EQ(r.y.size(), p.l.size());
  double support = 0.0;
  for (int i = 0; i < p.l.size(); ++i) {
    if (r.y[i] > 0) {
      ASSERT_TRUE(std::isfinite(p.u[i])) << "certificate loads a missing upper bound, row " << i;
      support += r.y[i] * p.u[i];
    } else if (r.y[i] < 0) {
      ASSERT_TRUE(std::isfinite(p.l[i])) << "certificate loads a missing lower bound, row " << i;
      support += r.y[i] * p.l[i];
    }
  }
  EXPECT_LT(support, 0.0);
  const double aty = (p.A.transpose() * r.y).lpNorm<1>();
  EXPECT_LE(aty, 1e-6 * -support);
}

// d certifies dual infeasibility: P d ≈ 0, qᵀd < 0, A d in the recession cone of [l,u].
void expectDualCertificate(const QpProblem& p, const QpResult& r) {
  ASSERT_EQ(r.status, QpStatus::DualInfeasible) << toString(r.status) << ": " << r.message;
  ASSERT_EQ(r.x.size(), p.q.size());
  const double qd = p.q.dot(r.x);
  EXPECT_LT(qd, 0.0);
  const VectorXd Pd = p.P.selfadjointView<Eigen::Upper>() * r.x;
  EXPECT_LE(Pd.lpNorm<1>(), 1e-6 * -qd);
  const VectorXd Ad = p.A * r.x;
  for (int i = 0; i < p.l.size(); ++i) {
    if (std::isfinite(p.u[i])) {
      EXPECT_LE(Ad[i], 1e-6 * -qd) << "row " << i;
    }
    if (std::isfinite(p.l[i])) {
      EXPECT_GE(Ad[i], -1e-6 * -qd) << "row " << i;
    }
  }
}

}  // namespace

TEST(QpPrimalInfeasible, ContradictoryBounds) {
  // x1 + x2 ≥ 2 and x1 + x2 ≤ 1.
  QpProblem p;
  p.P = identity(2);
  p.q = VectorXd::Zero(2);
  Eigen::MatrixXd A(2, 2);
  A << 1, 1, 1, 1;
  p.A = dense(A);
  p.l = VectorXd(2);
  p.l << 2.0, -kInf;
  p.u = VectorXd(2);
  p.u << kInf, 1.0;
  expectPrimalCertificate(p, solveQp(p));
}

TEST(QpPrimalInfeasible, InconsistentEqualities) {
  // x1 = 1, x2 = 1, x1 + x2 = 3 (LP).
  QpProblem p;
  p.P = SparseMatrix(2, 2);
  p.q = VectorXd::Ones(2);
  Eigen::MatrixXd A(3, 2);
  A << 1, 0, 0, 1, 1, 1;
  p.A = dense(A);
  p.l = VectorXd(3);
  p.l << 1.0, 1.0, 3.0;
  p.u = p.l;
  expectPrimalCertificate(p, solveQp(p));
}

class QpRandomPrimalInfeasible : public ::testing::TestWithParam<std::tuple<int, int, unsigned>> {};
TEST_P(QpRandomPrimalInfeasible, Detected) {
  const auto [n, m, seed] = GetParam();
  const QpProblem p = randomPrimalInfeasible(n, m, seed);
  const QpResult r = solveQp(p);
  expectPrimalCertificate(p, r);
  EXPECT_LT(r.iterations, 80);
}
INSTANTIATE_TEST_SUITE_P(Sizes, QpRandomPrimalInfeasible,
                         ::testing::Values(std::make_tuple(5, 6, 1u), std::make_tuple(20, 25, 2u),
                                           std::make_tuple(50, 60, 3u), std::make_tuple(100, 80, 4u)));

TEST(QpDualInfeasible, UnboundedLinearProgram) {
  // min −x1 s.t. x1 ≥ 0, 0 ≤ x2 ≤ 1.
  QpProblem p;
  p.P = SparseMatrix(2, 2);
  p.q = VectorXd(2);
  p.q << -1.0, 0.0;
  p.A = identity(2);
  p.l = VectorXd::Zero(2);
  p.u = VectorXd(2);
  p.u << kInf, 1.0;
  expectDualCertificate(p, solveQp(p));
}

TEST(QpDualInfeasible, UnconstrainedLinearTerm) {
  // No constraints, P singular along x2, q has a component along x2.
  QpProblem p;
  p.P = SparseMatrix(2, 2);
  p.P.insert(0, 0) = 1.0;
  p.q = VectorXd(2);
  p.q << 1.0, 2.0;
  p.A = SparseMatrix(0, 2);
  p.l = p.u = VectorXd(0);
  expectDualCertificate(p, solveQp(p));
}

class QpRandomDualInfeasible : public ::testing::TestWithParam<std::tuple<int, int, unsigned, bool>> {};
TEST_P(QpRandomDualInfeasible, Detected) {
  const auto [n, m, seed, linear] = GetParam();
  const QpProblem p = randomDualInfeasible(n, m, seed, linear);
  const QpResult r = solveQp(p);
  expectDualCertificate(p, r);
  EXPECT_LT(r.iterations, 80);
}
INSTANTIATE_TEST_SUITE_P(Sizes, QpRandomDualInfeasible,
                         ::testing::Values(std::make_tuple(6, 4, 1u, false), std::make_tuple(20, 15, 2u, false),
                                           std::make_tuple(40, 30, 3u, false), std::make_tuple(10, 8, 4u, true),
                                           std::make_tuple(30, 20, 5u, true)));

TEST(QpInfeasible, FeasibleNeighboursAreStillSolved) {
  // Sanity of the certificates' tolerances: the same generators with the
  // offending row relaxed must be solved, not flagged.
  QpProblem p = randomPrimalInfeasible(20, 25, 2);
  p.u[p.u.size() - 1] = kInf;
  expectKkt(p, solveQp(p), 1e-6);
  QpProblem d = randomDualInfeasible(20, 15, 2, false);
  // Box every variable: bounded again.
  const int n = 20, m = static_cast<int>(d.l.size());
  Eigen::MatrixXd A(m + n, n);
  A << Eigen::MatrixXd(d.A), Eigen::MatrixXd::Identity(n, n);
  d.A = dense(A);
  VectorXd l(m + n), u(m + n);
  l << d.l, VectorXd::Constant(n, -1e3);
  u << d.u, VectorXd::Constant(n, 1e3);
  d.l = l;
  d.u = u;
  expectKkt(d, solveQp(d), 1e-6);
}
