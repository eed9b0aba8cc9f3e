// The estimator components in closed loop with the plant component, in
// lockstep (closed_loop_rig.hpp): /estimation/base against /ground_truth/base
// and /estimation/thrust against /ground_truth/thrust, nominal and with
// sensor faults injected through the plant's `faults` parameter.
//
// Goals (issue 4): position <= 0.01 m, orientation <= 0.5 deg,
// velocity <= 0.02 m/s, thrust <= 1 % of 250 N = 2.5 N. The bounds asserted
// below are those goals (the measured figures are printed and sit well
// inside them, see docs/estimation.md).
#include <gtest/gtest.h>

#include <ironflight_msgs/msg/EstimatorHealthPubSubTypes.h>
#include <ironflight_msgs/msg/ThrustEstimatePubSubTypes.h>

#include <cmath>
#include <cstring>
#include <iostream>

#include "closed_loop_rig.hpp"

using namespace ironflight::estimation_closed_loop;
namespace msg = ironflight_msgs::msg;

namespace {

constexpr double kPositionGoal = 0.01;      // [m]
constexpr double kOrientationGoal = 0.5;    // [deg]
constexpr double kVelocityGoal = 0.02;      // [m/s]
constexpr double kThrustGoal = 0.01 * 250;  // [N]
constexpr double kSettle = 0.5;             // [s] initialisation transient left out of the figures

void print(const char* what, const ErrorStats& s) {
  std::cout << what << ": rms " << s.rms << " max " << s.max << " at t = " << s.max_time << " s (" << s.samples
            << " samples)" << std::endl;
}

void expectCoverage(const RunRecord& r, double duration) {
  // 200 Hz base estimate, 100 Hz thrust estimate, both matched with ground truth.
  const int base = baseError(r, 0.0, duration, positionError).samples;
  EXPECT_GE(base, static_cast<int>(0.9 * 200 * duration)) << "too few base estimates matched with ground truth";
  EXPECT_GE(thrustError(r, 0, 0.0, duration).samples, static_cast<int>(0.9 * 100 * duration));
  std::cout << "recorded: " << r.estimate.size() << " base estimates, " << r.truth.size() << " base truths, "
            << r.thrust_estimate.size() << " thrust estimates, " << r.thrust_truth.size() << " thrust truths, "
            << r.health.size() << " health" << std::endl;
  std::cout << "simulated " << r.simulated_seconds << " s in " << r.wall_seconds << " s wall" << std::endl;
}

bool allFinite(const RunRecord& r) {
  for (const auto& [stamp, e] : r.estimate) {
    if (!e.position.allFinite() || !e.orientation.coeffs().allFinite() || !e.linear_velocity_base.allFinite())
      return false;
    for (double c : e.pose_covariance)
      if (!std::isfinite(c)) return false;
  }
  for (const auto& [stamp, e] : r.thrust_estimate)
    for (int j = 0; j < kJetCount; ++j)
      if (!std::isfinite(e.thrust[static_cast<std::size_t>(j)])) return false;
  return true;
}

}  // namespace

TEST(EstimationClosedLoop, NominalStandingWithJetsMeetsTheAccuracyGoals) {
  RunOptions o;
  o.duration = 4.0;
  const RunRecord r = runClosedLoop(o);
  expectCoverage(r, o.duration);
  ASSERT_TRUE(allFinite(r));
  const auto pos = baseError(r, kSettle, o.duration, positionError);
  const auto ori = baseError(r, kSettle, o.duration, orientationErrorDeg);
  const auto vel = baseError(r, kSettle, o.duration, velocityError);
  print("position_error_m", pos);
  print("orientation_error_deg", ori);
  print("velocity_error_mps", vel);
  EXPECT_LT(pos.rms, kPositionGoal);
  EXPECT_LT(ori.rms, kOrientationGoal);
  EXPECT_LT(vel.rms, kVelocityGoal);
  EXPECT_LT(pos.max, 2 * kPositionGoal);
  EXPECT_LT(ori.max, 2 * kOrientationGoal);
  for (int j = 0; j < kJetCount; ++j) {
    const auto th = thrustError(r, j, kSettle, o.duration);
    print(("thrust_error_N jet " + std::to_string(j)).c_str(), th);
    EXPECT_LT(th.rms, kThrustGoal) << "jet " << j;
  }
  // The jets did lift part of the robot: the true thrust rose well above idle.
  const auto& last_truth = r.thrust_truth.rbegin()->second;
  for (int j = 0; j < kJetCount; ++j) EXPECT_GT(last_truth.thrust[static_cast<std::size_t>(j)], 80.0) << "jet " << j;
  // Health stays OK once initialised.
  int not_ok = 0;
  for (const auto& [stamp, h] : r.health)
    if (stamp * 1e-9 > kSettle && h.status != msg::EstimatorHealth_Constants::STATUS_OK) ++not_ok;
  EXPECT_EQ(not_ok, 0);
}

TEST(EstimationClosedLoop, OneSecondCameraDropoutStaysBoundedDegradesAndRecovers) {
  RunOptions o;
  o.duration = 4.0;
  const double t0 = 1.8, t1 = 2.8;
  o.faults = {"camera:off:1.8:1.0"};
  const RunRecord r = runClosedLoop(o);
  expectCoverage(r, o.duration);
  ASSERT_TRUE(allFinite(r));
  const auto before = baseError(r, kSettle, t0, positionError);
  const auto during = baseError(r, t0, t1, positionError);
  const auto after = baseError(r, t1 + 0.3, o.duration, positionError);
  const auto ori_during = baseError(r, t0, t1, orientationErrorDeg);
  print("position_error_m before", before);
  print("position_error_m during dropout", during);
  print("position_error_m after recovery", after);
  print("orientation_error_deg during dropout", ori_during);
  EXPECT_LT(before.max, 2 * kPositionGoal);
  // IMU alone for 1 s: bounded (a few centimetres at most)...
  EXPECT_LT(during.max, 0.05);
  EXPECT_LT(ori_during.max, 1.0);
  // ...and back within the goal once the camera is back.
  EXPECT_LT(after.max, kPositionGoal);
  bool ok_before = false, degraded_during = false, ok_after = false;
  for (const auto& [stamp, h] : r.health) {
    const double t = stamp * 1e-9;
    if (t > kSettle && t < t0 && h.status == msg::EstimatorHealth_Constants::STATUS_OK) ok_before = true;
    if (t > t0 + 0.15 && t < t1 && h.status == msg::EstimatorHealth_Constants::STATUS_DEGRADED) degraded_during = true;
    if (t > t1 + 0.3 && h.status == msg::EstimatorHealth_Constants::STATUS_OK) ok_after = true;
    if (t > t0 + 0.15 && t < t1) {
      EXPECT_NE(h.status, msg::EstimatorHealth_Constants::STATUS_OK) << "at t = " << t << ": " << h.message;
    }
  }
  EXPECT_TRUE(ok_before);
  EXPECT_TRUE(degraded_during);
  EXPECT_TRUE(ok_after);
}

TEST(EstimationClosedLoop, GarbageImuAndCameraSamplesAreRejected) {
  RunOptions o;
  o.duration = 3.5;
  // NaN, +inf, -inf and 1e9 in turn: 8 IMU samples, 10 camera samples.
  o.faults = {"imu:garbage:1.5:0.02", "camera:garbage:2.2:0.05"};
  const RunRecord r = runClosedLoop(o);
  expectCoverage(r, o.duration);
  ASSERT_TRUE(allFinite(r)) << "a garbage sample reached the estimate";
  const auto pos = baseError(r, kSettle, o.duration, positionError);
  const auto ori = baseError(r, kSettle, o.duration, orientationErrorDeg);
  const auto vel = baseError(r, kSettle, o.duration, velocityError);
  print("position_error_m", pos);
  print("orientation_error_deg", ori);
  print("velocity_error_mps", vel);
  EXPECT_LT(pos.max, kPositionGoal);
  EXPECT_LT(ori.max, kOrientationGoal);
  EXPECT_LT(vel.rms, kVelocityGoal);
  ASSERT_FALSE(r.health.empty());
  const std::string& last = r.health.rbegin()->second.message;
  std::cout << "last health: " << last << std::endl;
  // 8 garbage IMU samples: 6 non-finite, 2 finite but absurd (1e9), all rejected.
  EXPECT_GE(healthCounter(last, "imu rejected"), 8) << last;
  EXPECT_GE(healthCounter(last, "non-finite") + healthCounter(last, "gated"), 8) << last;
  EXPECT_EQ(r.health.rbegin()->second.status, msg::EstimatorHealth_Constants::STATUS_OK) << last;
}

TEST(EstimationClosedLoop, RpmDropoutOfOneJetKeepsItsThrustBounded) {
  RunOptions o;
  o.duration = 4.0;
  o.faults = {"rpm_0:off:1.0"};
  const RunRecord r = runClosedLoop(o);
  expectCoverage(r, o.duration);
  ASSERT_TRUE(allFinite(r));
  const auto lost = thrustError(r, 0, 1.0, o.duration);
  print("thrust_error_N jet 0 without rpm", lost);
  EXPECT_LT(lost.rms, kThrustGoal);
  EXPECT_LT(lost.max, 3 * kThrustGoal);
  for (int j = 1; j < kJetCount; ++j) EXPECT_LT(thrustError(r, j, kSettle, o.duration).rms, kThrustGoal) << "jet " << j;
  // Jet 0 reports DEGRADED once the RPM is missing, the others stay OK.
  int degraded = 0, samples = 0, others_not_ok = 0;
  for (const auto& [stamp, e] : r.thrust_estimate) {
    if (stamp * 1e-9 < 1.3) continue;
    ++samples;
    if (e.health[0] == msg::ThrustEstimate_Constants::HEALTH_DEGRADED) ++degraded;
    for (int j = 1; j < kJetCount; ++j)
      if (e.health[static_cast<std::size_t>(j)] != msg::ThrustEstimate_Constants::HEALTH_OK) ++others_not_ok;
  }
  EXPECT_EQ(degraded, samples);
  EXPECT_EQ(others_not_ok, 0);
}

// The crane rope snags and is shortened by 10 cm at 0.5 s: the robot is
// lifted off the ground and hangs on the rope (bouncing and swinging), partly
// carried by the jets. A dynamic case for the base estimator: accelerations of
// several m/s^2 and angular rates well above the standing case.
TEST(EstimationClosedLoop, HangingOnTheCraneRopeWithJets) {
  RunOptions o;
  o.duration = 4.0;
  o.faults = {"tether:snag:0.5:0:0.1"};
  const RunRecord r = runClosedLoop(o);
  expectCoverage(r, o.duration);
  ASSERT_TRUE(allFinite(r));
  // The robot left the ground and moved.
  double z0 = r.truth.begin()->second.position.z(), z_max = z0, speed_max = 0.0;
  for (const auto& [stamp, t] : r.truth) {
    z_max = std::max(z_max, t.position.z());
    speed_max = std::max(speed_max, t.linear_velocity_base.norm());
  }
  std::cout << "base lifted by " << z_max - z0 << " m, peak speed " << speed_max << " m/s" << std::endl;
  const auto pos = baseError(r, kSettle, o.duration, positionError);
  const auto ori = baseError(r, kSettle, o.duration, orientationErrorDeg);
  const auto vel = baseError(r, kSettle, o.duration, velocityError);
  print("position_error_m", pos);
  print("orientation_error_deg", ori);
  print("velocity_error_mps", vel);
  // The snag is a jerk (the rope goes from slack to ~1 kN in milliseconds):
  // the largest velocity errors are right after it.
  const auto vel_after_jerk = baseError(r, 0.7, o.duration, velocityError);
  print("velocity_error_mps from 0.7 s", vel_after_jerk);
  EXPECT_LT(vel_after_jerk.max, 1.5 * kVelocityGoal);
  EXPECT_GT(z_max - z0, 0.05) << "the robot was not lifted";
  EXPECT_GT(speed_max, 0.3) << "the robot hardly moved";
  EXPECT_LT(pos.rms, kPositionGoal);
  EXPECT_LT(ori.rms, kOrientationGoal);
  EXPECT_LT(vel.rms, kVelocityGoal);
  EXPECT_LT(pos.max, kPositionGoal);
  EXPECT_LT(ori.max, kOrientationGoal);
  // The turbine's inertial force on its FT sensor is not compensated (the
  // component has no turbine acceleration input): thrust errors grow with the
  // bouncing, and stay within the goal on average.
  for (int j = 0; j < kJetCount; ++j) {
    const auto th = thrustError(r, j, kSettle, o.duration);
    print(("thrust_error_N jet " + std::to_string(j)).c_str(), th);
    EXPECT_LT(th.rms, kThrustGoal) << "jet " << j;
  }
}

// Lockstep promise (docs/architecture.md): the same closed loop gives the same
// result whatever the scheduling. Both estimators' outputs must be
// bit-identical over two runs of the most dynamic case.
TEST(EstimationClosedLoop, EstimatesAreBitIdenticalOverTwoRuns) {
  RunOptions o;
  o.duration = 2.0;
  o.faults = {"tether:snag:0.5:0:0.1"};
  const RunRecord a = runClosedLoop(o);
  const RunRecord b = runClosedLoop(o);
  auto compareUpTo = [&](const auto& ma, const auto& mb, const char* what, auto equal) {
    int compared = 0;
    for (const auto& [stamp, x] : ma) {
      if (stamp * 1e-9 > o.duration) break;
      auto it = mb.find(stamp);
      ASSERT_NE(it, mb.end()) << what << ": no output at t = " << stamp * 1e-9 << " in the second run";
      ASSERT_TRUE(equal(x, it->second)) << what << " differs at t = " << stamp * 1e-9 << " s";
      ++compared;
    }
    EXPECT_GT(compared, 100) << what;
  };
  compareUpTo(a.estimate, b.estimate, "base estimate", [](const BaseSample& x, const BaseSample& y) {
    return std::memcmp(x.position.data(), y.position.data(), 3 * sizeof(double)) == 0 &&
           std::memcmp(x.orientation.coeffs().data(), y.orientation.coeffs().data(), 4 * sizeof(double)) == 0 &&
           std::memcmp(x.linear_velocity_base.data(), y.linear_velocity_base.data(), 3 * sizeof(double)) == 0;
  });
  compareUpTo(a.thrust_estimate, b.thrust_estimate, "thrust estimate",
              [](const ThrustSample& x, const ThrustSample& y) {
                return std::memcmp(x.thrust.data(), y.thrust.data(), sizeof(x.thrust)) == 0 &&
                       std::memcmp(x.variance.data(), y.variance.data(), sizeof(x.variance)) == 0;
              });
}
