// Generic UKF: exactness on a linear-Gaussian model, Monte-Carlo consistency
// (NEES / NIS) on a nonlinear model, SO(3) state handling, gating and
// covariance guards.
#include "ironflight/estimation/so3.hpp"
#include "ironflight/estimation/ukf.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace ironflight::estimation;

namespace {

// Chi-square quantile (Wilson-Hilferty), accurate to <1% for k >= 10.
double chiSquareQuantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3);
}
constexpr double kZ975 = 1.959964;

using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat4 = Eigen::Matrix<double, 4, 4>;

}  // namespace

// Constant-velocity 2D, position measured: the UKF must reproduce the Kalman
// filter (the unscented transform is exact for linear maps).
TEST(Ukf, MatchesKalmanFilterOnLinearGaussianModel) {
  const double dt = 0.1;
  Mat4 F = Mat4::Identity();
  F(0, 2) = F(1, 3) = dt;
  const double q = 0.3;
  Mat4 Q = Mat4::Zero();
  for (int a = 0; a < 2; ++a) {
    Q(a, a) = q * dt * dt * dt / 3.0;
    Q(a, a + 2) = Q(a + 2, a) = q * dt * dt / 2.0;
    Q(a + 2, a + 2) = q * dt;
  }
  Eigen::Matrix<double, 2, 4> H = Eigen::Matrix<double, 2, 4>::Zero();
  H(0, 0) = H(1, 1) = 1.0;
  Eigen::Matrix2d R;
  R << 0.04, 0.01, 0.01, 0.09;

  Vec4 x0(1.0, -2.0, 0.5, 0.3);
  Mat4 P0 = Mat4::Identity();
  P0(0, 2) = P0(2, 0) = 0.2;

  for (double alpha : {1.0, 0.5, 0.1}) {
    UkfParameters up;
    up.alpha = alpha;
    UnscentedKalmanFilter<EuclideanSpace<4>> ukf;
    ukf.initialize(up, x0, P0);
    Vec4 x = x0;
    Mat4 P = P0;
    std::mt19937 rng(7);
    std::normal_distribution<double> n01;
    Vec4 truth = x0;
    for (int k = 0; k < 200; ++k) {
      truth = F * truth;
      const Eigen::Vector2d z = H * truth + Eigen::Vector2d(0.2 * n01(rng), 0.3 * n01(rng));
      ukf.predict([&](const Vec4& s) { return Vec4(F * s); }, Q);
      x = F * x;
      P = F * P * F.transpose() + Q;
      const auto r = ukf.update<EuclideanSpace<2>>([&](const Vec4& s) { return Eigen::Vector2d(H * s); }, z, R);
      const Eigen::Matrix2d S = H * P * H.transpose() + R;
      const Eigen::Matrix<double, 4, 2> K = P * H.transpose() * S.inverse();
      const Eigen::Vector2d innovation = z - H * x;
      x = x + K * innovation;
      P = (Mat4::Identity() - K * H) * P;
      ASSERT_TRUE(r.accepted());
      const double nis = innovation.dot(S.inverse() * innovation);
      ASSERT_NEAR(r.nis, nis, 1e-9 * std::max(1.0, nis)) << "alpha=" << alpha << " k=" << k;
      ASSERT_LE((r.innovation - innovation).norm(), 1e-9 * std::max(1.0, innovation.norm()));
      ASSERT_LE((ukf.state() - x).norm(), 1e-9 * x.norm()) << "alpha=" << alpha << " k=" << k;
      ASSERT_LE((ukf.covariance() - P).norm(), 1e-9 * P.norm()) << "alpha=" << alpha << " k=" << k;
    }
  }
}

namespace {
// Range and bearing from the origin; the bearing residual is wrapped.
struct RangeBearingSpace {
  static constexpr int kDim = 2;
  static constexpr bool kIsLinear = false;
  using Point = Eigen::Vector2d;
  static Point plus(const Point& x, const Eigen::Vector2d& d) {
    return Point(x(0) + d(0), std::remainder(x(1) + d(1), 2.0 * M_PI));
  }
  static Eigen::Vector2d minus(const Point& a, const Point& b) {
    return Eigen::Vector2d(a(0) - b(0), std::remainder(a(1) - b(1), 2.0 * M_PI));
  }
  static bool isFinite(const Point& x) { return x.allFinite(); }
};
using Vec5 = Eigen::Matrix<double, 5, 1>;
using Mat5 = Eigen::Matrix<double, 5, 5>;
// Coordinated turn: [px, py, speed, heading, turn rate].
Vec5 coordinatedTurn(const Vec5& s, double dt) {
  Vec5 o = s;
  const double v = s(2), h = s(3), w = s(4);
  const double hm = h + 0.5 * w * dt;  // midpoint heading
  o(0) += v * std::cos(hm) * dt;
  o(1) += v * std::sin(hm) * dt;
  o(3) += w * dt;
  return o;
}
}  // namespace

// Monte-Carlo consistency: the average NEES and NIS over 50 runs stay within
// the two-sided 95% chi-square bounds at (nearly) every step.
TEST(Ukf, MonteCarloNeesAndNisWithinChiSquareBounds) {
  const int runs = 50, steps = 150;
  const double dt = 0.1;
  Mat5 Q = Mat5::Zero();
  const double qa = 0.05, qw = 1e-4;
  Q(0, 0) = Q(1, 1) = 1e-4;
  Q(2, 2) = qa * dt;
  Q(3, 3) = qw * dt * dt * dt / 3.0;
  Q(3, 4) = Q(4, 3) = qw * dt * dt / 2.0;
  Q(4, 4) = qw * dt;
  Eigen::Matrix2d R = Eigen::Vector2d(0.5 * 0.5, 0.01 * 0.01).asDiagonal();
  Mat5 P0 = Vec5(4.0, 4.0, 1.0, 0.01, 1e-3).asDiagonal();
  const Eigen::LLT<Mat5> lq(Q), lp(P0);
  const Eigen::Matrix2d lr = R.llt().matrixL();

  std::vector<double> nees(steps, 0.0), nis(steps, 0.0);
  for (int run = 0; run < runs; ++run) {
    std::mt19937 rng(1000 + run);
    std::normal_distribution<double> n01;
    auto randn = [&](int n) {
      Eigen::VectorXd v(n);
      for (int i = 0; i < n; ++i) v(i) = n01(rng);
      return v;
    };
    Vec5 truth(60.0, 20.0, 8.0, 0.5, 0.05);
    const Vec5 x0 = truth + Vec5(lp.matrixL() * randn(5));
    UnscentedKalmanFilter<EuclideanSpace<5>> ukf;
    ukf.initialize({}, x0, P0);
    for (int k = 0; k < steps; ++k) {
      truth = coordinatedTurn(truth, dt) + Vec5(lq.matrixL() * randn(5));
      Eigen::Vector2d z(truth.head<2>().norm(), std::atan2(truth(1), truth(0)));
      z += lr * randn(2);
      z(1) = std::remainder(z(1), 2.0 * M_PI);
      ukf.predict([&](const Vec5& s) { return coordinatedTurn(s, dt); }, Q);
      const auto r = ukf.update<RangeBearingSpace>(
          [](const Vec5& s) { return Eigen::Vector2d(s.head<2>().norm(), std::atan2(s(1), s(0))); }, z, R);
      ASSERT_TRUE(r.accepted());
      const Vec5 e = truth - ukf.state();
      nees[k] += e.dot(ukf.covariance().ldlt().solve(e)) / runs;
      nis[k] += r.nis / runs;
    }
  }
  auto check = [&](const std::vector<double>& avg, int dim, const char* name) {
    const double lo = chiSquareQuantile(runs * dim, -kZ975) / runs;
    const double hi = chiSquareQuantile(runs * dim, kZ975) / runs;
    int inside = 0;
    double total = 0.0;
    for (double v : avg) {
      inside += (v >= lo && v <= hi);
      total += v;
    }
    const double fraction = static_cast<double>(inside) / avg.size();
    EXPECT_GE(fraction, 0.85) << name << ": bounds [" << lo << ", " << hi << "]";
    EXPECT_NEAR(total / avg.size(), dim, 0.15 * dim) << name;
  };
  check(nees, 5, "NEES");
  check(nis, 2, "NIS");
}

// Orientation-only state driven by a constant yaw rate crossing +-pi many
// times, with noisy orientation measurements: the estimate stays a unit
// quaternion, continuous, and close to the truth.
TEST(Ukf, So3StateStaysUnitAndContinuousThroughPlusMinusPi) {
  const double dt = 0.005, yaw_rate = 4.0;  // ~13 crossings of +-pi in 20 s
  const Eigen::Vector3d w(0.05, -0.02, yaw_rate);
  UnscentedKalmanFilter<RotationSpace> ukf;
  Eigen::Quaterniond truth = Eigen::Quaterniond(Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitZ()));
  ukf.initialize({}, truth * so3::exp(Eigen::Vector3d(0.02, -0.01, 0.03)), Eigen::Matrix3d::Identity() * 1e-3);
  const Eigen::Matrix3d Q = Eigen::Matrix3d::Identity() * 1e-6;
  const double sigma = 0.01;
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * sigma * sigma;
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  Eigen::Quaterniond previous = ukf.state();
  double previous_yaw = 3.0;
  int crossings = 0, gated = 0;
  double max_error = 0.0;
  for (int k = 0; k < 4000; ++k) {
    truth = (truth * so3::exp(w * dt)).normalized();
    ukf.predict([&](const Eigen::Quaterniond& q) { return Eigen::Quaterniond((q * so3::exp(w * dt)).normalized()); },
                Q);
    const Eigen::Quaterniond z = truth * so3::exp(sigma * Eigen::Vector3d(n01(rng), n01(rng), n01(rng)));
    const auto r = ukf.update<RotationSpace>([](const Eigen::Quaterniond& q) { return q; }, z, R, 16.3);
    // 16.27 is the 99.9% chi-square(3) quantile: a few gated samples are expected.
    gated += !r.accepted();
    const Eigen::Quaterniond& q = ukf.state();
    ASSERT_NEAR(q.norm(), 1.0, 1e-9);
    // Continuity: no jump larger than the motion plus a few noise sigmas.
    ASSERT_LT(so3::angleBetween(previous, q), w.norm() * dt + 5.0 * sigma) << "k=" << k;
    previous = q;
    max_error = std::max(max_error, so3::angleBetween(q, truth));
    const Eigen::Matrix3d Rm = q.toRotationMatrix();
    const double yaw = std::atan2(Rm(1, 0), Rm(0, 0));
    if (std::abs(yaw - previous_yaw) > M_PI) ++crossings;
    previous_yaw = yaw;
  }
  EXPECT_GE(crossings, 10);
  EXPECT_LT(gated, 20);
  EXPECT_LT(max_error, 0.03);
}

// Sigma points spread around yaw = pi: the intrinsic mean of a symmetric set
// is its centre, even though half the points have yaw near -pi.
TEST(Ukf, IntrinsicMeanOfSigmaPointsAcrossPi) {
  UnscentedKalmanFilter<RotationSpace> ukf;
  const Eigen::Quaterniond centre(Eigen::AngleAxisd(M_PI - 0.01, Eigen::Vector3d::UnitZ()));
  const Eigen::Matrix3d P = Eigen::Vector3d(0.05, 0.05, 0.3).asDiagonal();
  ukf.initialize({}, centre, P);
  ukf.predict([](const Eigen::Quaterniond& q) { return q; }, Eigen::Matrix3d::Zero());
  EXPECT_LT(so3::angleBetween(ukf.state(), centre), 1e-9);
  EXPECT_LT((ukf.covariance() - P).norm(), 1e-9);
}

TEST(Ukf, RejectsNonFiniteMeasurementsAndGatesOutliers) {
  UnscentedKalmanFilter<EuclideanSpace<2>> ukf;
  const Eigen::Vector2d x0(1.0, 2.0);
  ukf.initialize({}, x0, Eigen::Matrix2d::Identity());
  auto h = [](const Eigen::Vector2d& s) { return Eigen::Matrix<double, 1, 1>(s(0) + s(1)); };
  const Eigen::Matrix<double, 1, 1> R(0.1);
  auto r = ukf.update<EuclideanSpace<1>>(h, Eigen::Matrix<double, 1, 1>(std::nan("")), R);
  EXPECT_EQ(r.outcome, UpdateOutcome::NonFiniteMeasurement);
  r = ukf.update<EuclideanSpace<1>>(h, Eigen::Matrix<double, 1, 1>(INFINITY), R);
  EXPECT_EQ(r.outcome, UpdateOutcome::NonFiniteMeasurement);
  EXPECT_EQ(ukf.state(), x0);
  // S = 2 + 0.1; an innovation of 10 gives NIS = 100/2.1.
  r = ukf.update<EuclideanSpace<1>>(h, Eigen::Matrix<double, 1, 1>(13.0), R, 9.0);
  EXPECT_EQ(r.outcome, UpdateOutcome::Gated);
  EXPECT_NEAR(r.nis, 100.0 / 2.1, 1e-9);
  EXPECT_NEAR(r.innovation_covariance(0, 0), 2.1, 1e-12);
  EXPECT_EQ(ukf.state(), x0);
  r = ukf.update<EuclideanSpace<1>>(h, Eigen::Matrix<double, 1, 1>(3.5), R, 9.0);
  EXPECT_TRUE(r.accepted());
  EXPECT_NEAR(ukf.state().sum(), 3.0 + 0.5 * 2.0 / 2.1, 1e-9);
}

TEST(Ukf, RecoversFromIndefiniteCovarianceWithJitter) {
  UnscentedKalmanFilter<EuclideanSpace<3>> ukf;
  ukf.initialize({}, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  Eigen::Matrix3d bad;
  bad << 1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0;  // singular (PSD, not PD)
  ukf.setState(Eigen::Vector3d::Zero(), bad);
  ukf.predict([](const Eigen::Vector3d& s) { return s; }, Eigen::Matrix3d::Zero());
  EXPECT_GE(ukf.diagnostics().cholesky_failures, 1);
  EXPECT_TRUE(ukf.covariance().allFinite());
  EXPECT_EQ(Eigen::LLT<Eigen::Matrix3d>(ukf.covariance() + 1e-9 * Eigen::Matrix3d::Identity()).info(), Eigen::Success);
  Eigen::Matrix3d negative = -Eigen::Matrix3d::Identity();
  ukf.setState(Eigen::Vector3d::Zero(), negative);
  ukf.predict([](const Eigen::Vector3d& s) { return s; }, Eigen::Matrix3d::Zero());
  EXPECT_GE(ukf.diagnostics().unrecoverable_covariance, 1);
  EXPECT_GT(ukf.covariance().diagonal().minCoeff(), 0.0);
}

TEST(Ukf, ValidatesParameters) {
  UnscentedKalmanFilter<EuclideanSpace<2>> ukf;
  UkfParameters p;
  p.alpha = 0.0;
  EXPECT_THROW(ukf.initialize(p, Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity()), std::invalid_argument);
  p = {};
  p.kappa = -5.0;
  EXPECT_THROW(ukf.initialize(p, Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity()), std::invalid_argument);
  EXPECT_THROW(ukf.initialize({}, Eigen::Vector2d(NAN, 0.0), Eigen::Matrix2d::Identity()), std::invalid_argument);
}
