// Shared helpers of the QP tests: random problem generators and an
// independent check of the KKT conditions on the original problem.
#pragma once

#include "ironflight/qp/qp_solver.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace ironflight::qp::test {

using Eigen::VectorXd;

constexpr double kInf = std::numeric_limits<double>::infinity();

inline SparseMatrix identity(int n) {
  SparseMatrix I(n, n);
  I.setIdentity();
  return I;
}

inline SparseMatrix dense(const Eigen::MatrixXd& M) {
  SparseMatrix S = M.sparseView(0.0, 0.0);
  S.makeCompressed();
  return S;
}

inline SparseMatrix randomSparse(int rows, int cols, double density, std::mt19937& rng) {
  std::uniform_real_distribution<double> val(-1.0, 1.0), coin(0.0, 1.0);
  std::vector<Eigen::Triplet<double>> t;
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i)
      if (coin(rng) < density) t.emplace_back(i, j, val(rng));
  // At least one entry per row so that no constraint is empty.
  std::uniform_int_distribution<int> col(0, std::max(cols - 1, 0));
  for (int i = 0; i < rows; ++i) t.emplace_back(i, col(rng), val(rng));
  SparseMatrix m(rows, cols);
  m.setFromTriplets(t.begin(), t.end());
  m.makeCompressed();
  return m;
}

// P = MᵀM (+ optional diagonal), PSD, possibly singular. Full symmetric.
inline SparseMatrix randomPsd(int n, double density, double diag, std::mt19937& rng) {
  const SparseMatrix M = randomSparse(std::max(1, n / 2), n, density, rng);
  SparseMatrix P = SparseMatrix(M.transpose()) * M;
  if (diag > 0) {
    SparseMatrix I(n, n);
    I.setIdentity();
    P += diag * I;
  }
  P.makeCompressed();
  return P;
}

// Feasible by construction: bounds around A x0 of every kind
// (equality, two-sided, upper, lower, free).
inline QpProblem randomFeasibleProblem(int n, int m, unsigned seed, double p_diag = 1e-2) {
  std::mt19937 rng(seed);
  QpProblem p;
  p.P = randomPsd(n, std::min(1.0, 4.0 / n), p_diag, rng);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> coin(0.0, 1.0), width(0.0, 1.0);
  p.q.resize(n);
  for (int i = 0; i < n; ++i) p.q[i] = 3.0 * g(rng);
  p.A = randomSparse(m, n, std::min(1.0, 3.0 / n), rng);
  Eigen::VectorXd x0(n);
  for (int i = 0; i < n; ++i) x0[i] = g(rng);
  const Eigen::VectorXd Ax0 = p.A * x0;
  p.l.resize(m);
  p.u.resize(m);
  for (int i = 0; i < m; ++i) {
    const double r = coin(rng);
    if (r < 0.15) {
      p.l[i] = p.u[i] = Ax0[i];
    } else if (r < 0.55) {
      p.l[i] = Ax0[i] - width(rng);
      p.u[i] = Ax0[i] + width(rng);
    } else if (r < 0.75) {
      p.l[i] = -kInf;
      p.u[i] = Ax0[i] + width(rng);
    } else if (r < 0.95) {
      p.l[i] = Ax0[i] - width(rng);
      p.u[i] = kInf;
    } else {
      p.l[i] = -kInf;
      p.u[i] = kInf;
    }
  }
  return p;
}

// Independent KKT check on the original problem:
//   primal feasibility, stationarity, dual sign consistent with the active
//   bound, complementarity. tol is relative to the data scale.
inline void expectKkt(const QpProblem& p, const QpResult& r, double tol) {
  ASSERT_EQ(r.status, QpStatus::Solved) << r.message;
  ASSERT_EQ(r.x.size(), p.q.size());
  ASSERT_EQ(r.y.size(), p.l.size());
  const Eigen::VectorXd Px = p.P.selfadjointView<Eigen::Upper>() * r.x;  // valid for upper-only input
  const Eigen::VectorXd Ax = p.A * r.x;
  const Eigen::VectorXd Aty = p.A.transpose() * r.y;
  const double scale = 1.0 + std::max({Px.lpNorm<Eigen::Infinity>(), p.q.lpNorm<Eigen::Infinity>(),
                                       Aty.size() ? Aty.lpNorm<Eigen::Infinity>() : 0.0});
  EXPECT_LE((Px + p.q + Aty).lpNorm<Eigen::Infinity>(), tol * scale) << "stationarity";
  const double yscale = 1.0 + (r.y.size() ? r.y.lpNorm<Eigen::Infinity>() : 0.0);
  for (int i = 0; i < p.l.size(); ++i) {
    const double bscale = 1.0 + std::abs(Ax[i]);
    EXPECT_GE(Ax[i], p.l[i] - tol * bscale) << "row " << i << " below l";
    EXPECT_LE(Ax[i], p.u[i] + tol * bscale) << "row " << i << " above u";
    // Dual sign: a positive multiplier needs a finite upper bound, a negative
    // one a finite lower bound; complementarity y·slack ≈ 0; a multiplier
    // that is clearly nonzero needs its bound active.
    if (r.y[i] > 0) {
      ASSERT_TRUE(std::isfinite(p.u[i]) || r.y[i] < tol * yscale) << "row " << i << ": y > 0 without upper bound";
      if (std::isfinite(p.u[i])) {
        EXPECT_LE(r.y[i] * std::abs(p.u[i] - Ax[i]), tol * yscale * bscale) << "complementarity row " << i;
        if (r.y[i] > std::sqrt(tol) * yscale) {
          EXPECT_NEAR(Ax[i], p.u[i], std::sqrt(tol) * bscale) << "row " << i << ": y > 0 but upper bound inactive";
        }
      }
    }
    if (r.y[i] < 0) {
      ASSERT_TRUE(std::isfinite(p.l[i]) || -r.y[i] < tol * yscale) << "row " << i << ": y < 0 without lower bound";
      if (std::isfinite(p.l[i])) {
        EXPECT_LE(-r.y[i] * std::abs(Ax[i] - p.l[i]), tol * yscale * bscale) << "complementarity row " << i;
        if (-r.y[i] > std::sqrt(tol) * yscale) {
          EXPECT_NEAR(Ax[i], p.l[i], std::sqrt(tol) * bscale) << "row " << i << ": y < 0 but lower bound inactive";
        }
      }
    }
  }
  // The reported objective is the objective of x.
  const double obj = 0.5 * r.x.dot(Px) + p.q.dot(r.x);
  EXPECT_NEAR(r.objective, obj, 1e-9 * (1.0 + std::abs(obj)));
}

// Feasible two-sided rows around A x0, then one extra row that is a positive
// combination of some rows with an upper bound below the combination of their
// lower bounds.
inline QpProblem randomPrimalInfeasible(int n, int m, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> w(0.1, 1.0);
  QpProblem p;
  p.P = randomPsd(n, std::min(1.0, 4.0 / n), 1e-2, rng);
  p.q = VectorXd::NullaryExpr(n, [&]() { return g(rng); });
  const SparseMatrix A0 = randomSparse(m, n, std::min(1.0, 3.0 / n), rng);
  const VectorXd x0 = VectorXd::NullaryExpr(n, [&]() { return g(rng); });
  const VectorXd Ax0 = A0 * x0;
  VectorXd l(m + 1), u(m + 1);
  for (int i = 0; i < m; ++i) {
    l[i] = Ax0[i] - w(rng);
    u[i] = (i % 3 == 0) ? kInf : Ax0[i] + w(rng);
  }
  Eigen::RowVectorXd combo = Eigen::RowVectorXd::Zero(n);
  double lower_of_combo = 0.0;
  const Eigen::MatrixXd A0d(A0);
  for (int i = 0; i < m; i += 2) {
    const double c = w(rng);
    combo += c * A0d.row(i);
    lower_of_combo += c * l[i];
  }
  l[m] = -kInf;
  u[m] = lower_of_combo - 0.5;
  Eigen::MatrixXd A(m + 1, n);
  A << A0d, combo;
  p.A = dense(A);
  p.l = l;
  p.u = u;
  return p;
}

// PSD P with null vector d, qᵀd = −1, every constraint row either orthogonal
// to d (equality) or bounded only on the side d moves away from.
inline QpProblem randomDualInfeasible(int n, int m, unsigned seed, bool linear) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> w(0.1, 1.0);
  const VectorXd d = VectorXd::NullaryExpr(n, [&]() { return g(rng); });
  const Eigen::MatrixXd proj = Eigen::MatrixXd::Identity(n, n) - d * d.transpose() / d.squaredNorm();
  QpProblem p;
  if (linear) {
    p.P = SparseMatrix(n, n);
  } else {
    const Eigen::MatrixXd M = Eigen::MatrixXd::NullaryExpr(n / 2, n, [&]() { return g(rng); }) * proj;
    p.P = dense(M.transpose() * M);
  }
  const VectorXd q0 = VectorXd::NullaryExpr(n, [&]() { return g(rng); });
  p.q = q0 - (q0.dot(d) + 1.0) / d.squaredNorm() * d;
  Eigen::MatrixXd A = Eigen::MatrixXd::NullaryExpr(m, n, [&]() { return g(rng); });
  const VectorXd x0 = VectorXd::NullaryExpr(n, [&]() { return g(rng); });
  p.l.resize(m);
  p.u.resize(m);
  for (int i = 0; i < m; ++i) {
    if (i % 4 == 0) A.row(i) = A.row(i) * proj;  // orthogonal to d
    const double ad = A.row(i).dot(d), ax = A.row(i).dot(x0);
    if (i % 4 == 0) {
      p.l[i] = p.u[i] = ax;
    } else if (ad > 0) {
      p.l[i] = ax - w(rng);
      p.u[i] = kInf;
    } else {
      p.l[i] = -kInf;
      p.u[i] = ax + w(rng);
    }
  }
  p.A = dense(A);
  return p;
}

}  // namespace ironflight::qp::test
