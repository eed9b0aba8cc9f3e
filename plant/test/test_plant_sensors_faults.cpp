// Sensors (rates, latency, noise, bias, vibration, FT, RPM), fault injection
// (each kind changes the right channel at the scheduled time) and
// bit-identical determinism.
#include "test_common.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>

using namespace ironflight::plant;

namespace {

template <class T>
double stdOf(const std::vector<T>& v) {
  double mean = 0.0, sq = 0.0;
  for (const auto& x : v) mean += x;
  mean /= static_cast<double>(v.size());
  for (const auto& x : v) sq += (x - mean) * (x - mean);
  return std::sqrt(sq / static_cast<double>(v.size() - 1));
}

template <class T>
bool sameBits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

}  // namespace

TEST(PlantSensors, RatesAndNoiseFreeValuesAtRest) {
  Plant plant;
  plant.initialize(test::ownParameters());
  plant.advance(1.0);
  plant.takeImuSamples();
  plant.takeCameraSamples();
  plant.takeFtSamples();
  plant.takeJointStateSamples();
  plant.takeRpmSamples();
  plant.advance(1.0);
  const auto imu = plant.takeImuSamples();
  const auto cam = plant.takeCameraSamples();
  const auto ft = plant.takeFtSamples();
  const auto joints = plant.takeJointStateSamples();
  const auto rpm = plant.takeRpmSamples();
  EXPECT_EQ(imu.size(), 400u);
  EXPECT_EQ(cam.size(), 200u);
  EXPECT_EQ(ft.size(), 4u * 200u);
  EXPECT_EQ(joints.size(), 1000u);
  EXPECT_EQ(rpm.size(), 4u * 10u);
  // Standing still: the IMU measures the specific force -g, i.e. +9.81 up.
  const Eigen::Vector3d up_in_imu = imu.back().orientation.inverse() * Eigen::Vector3d(0, 0, 9.81);
  EXPECT_LT((imu.back().linear_acceleration - up_in_imu).norm(), 0.02);
  EXPECT_LT(imu.back().angular_velocity.norm(), 1e-3);
  // Camera sample = the camera frame's true pose at capture time.
  const Eigen::Isometry3d cam_now = plant.framePose("head_tracking_camera");
  EXPECT_LT((cam.back().position - cam_now.translation()).norm(), 1e-4);
  EXPECT_NEAR(cam.back().stamp, plant.time() - plant.parameters().sensors.camera.latency, 1e-9);
  for (const auto& s : rpm) EXPECT_DOUBLE_EQ(s.krpm, 0.0);  // jets off
  ASSERT_EQ(joints.back().position.size(), plant.jointNames().size());
}

TEST(PlantSensors, NoiseBiasAndVibration) {
  auto imuAccelX = [](bool jets_running) {
    PlantParameters p = test::ownParameters(false);
    p.jets.start_running = jets_running;
    Plant plant;
    plant.initialize(p);
    plant.advance(1.0);
    plant.takeImuSamples();
    plant.advance(2.0);
    std::vector<double> x;
    for (const auto& s : plant.takeImuSamples()) x.push_back(s.linear_acceleration.x());
    return x;
  };
  const PlantParameters p = test::ownParameters(false);
  const auto& a = p.sensors.imu.accelerometer;
  const double quiet = stdOf(imuAccelX(false));
  const double loud = stdOf(imuAccelX(true));
  EXPECT_NEAR(quiet, a.white_std, 0.15 * a.white_std);
  const double idle_total = 4.0 * p.jets.model.thrust_min;
  EXPECT_NEAR(loud, a.white_std + a.vibration_std_per_newton * idle_total, 0.15 * a.white_std);
  EXPECT_GT(loud, quiet * 1.2);

  // FT: mean over 2 s = true wrench + a constant bias of the configured size.
  PlantParameters q = test::ownParameters(false);
  Plant plant;
  plant.initialize(q);
  plant.advance(1.0);
  plant.takeFtSamples();
  const Vector6d truth = plant.trueFtWrenches()[0];
  plant.advance(2.0);
  Vector6d mean = Vector6d::Zero();
  int n = 0;
  for (const auto& s : plant.takeFtSamples()) {
    if (s.jet != 0) continue;
    mean += s.wrench;
    ++n;
  }
  mean /= n;
  const Eigen::Vector3d bias = (mean - truth).head<3>();
  EXPECT_GT(bias.norm(), 0.0);
  EXPECT_LT(bias.norm(), 5.0 * q.sensors.ft.force.bias_std);
}

TEST(PlantSensors, RpmFollowsThrustNotGain) {
  PlantParameters p = test::ownParameters();
  p.jets.start_running = true;
  p.jets.jets[1].thrust_gain = 1.2;
  Plant plant;
  plant.initialize(p);
  plant.advance(0.5);
  const auto g = plant.groundTruth();
  EXPECT_NEAR(g.thrust[1], 1.2 * g.thrust[0], 1e-9);
  plant.takeRpmSamples();
  plant.advance(0.2);
  const auto rpm = plant.takeRpmSamples();
  ASSERT_GE(rpm.size(), 4u);
  const double expected = ironflight::jet_model::krpmFromThrust(p.jets.model, p.jets.model.thrust_min);
  for (const auto& s : rpm) EXPECT_NEAR(s.krpm, expected, 1e-6);  // same RPM despite the gain
}

TEST(PlantFaults, SensorFaultsHitTheRightChannelAtTheScheduledTime) {
  PlantParameters p = test::ownParameters();
  p.jets.start_running = true;
  p.sensors.camera.position_std = 0.002;  // so that a stuck camera is visible
  Plant plant;
  plant.initialize(p);
  plant.injectFault({"imu", FaultKind::Off, 0.5, 0.2, 0.0});
  plant.injectFault({"camera", FaultKind::Stuck, 0.5, 0.2, 0.0});
  plant.injectFault({"ft_1", FaultKind::Garbage, 0.5, 0.2, 0.0});
  FaultRequest wrong{"rpm_chest_l_jet_turbine", FaultKind::Wrong, 0.5, 0.5, 1.0};
  wrong.scale = 2.0;
  plant.injectFault(wrong);
  plant.injectFault({"joints", FaultKind::Intermittent, 0.5, 0.2, 0.5});
  plant.injectFault({"ft_3", FaultKind::Delayed, 0.5, 0.2, 0.05});
  std::vector<ImuSample> imu;
  std::vector<CameraSample> cam;
  std::vector<FtSample> ft;
  std::vector<RpmSample> rpm;
  std::vector<JointStateSample> joints;
  double max_ft3_delay = 0.0;
  for (int k = 0; k < 1000; ++k) {
    plant.advance(0.001);
    for (auto& s : plant.takeImuSamples()) imu.push_back(s);
    for (auto& s : plant.takeCameraSamples()) cam.push_back(s);
    for (auto& s : plant.takeFtSamples()) {
      if (s.jet == 3) max_ft3_delay = std::max(max_ft3_delay, plant.time() - s.stamp);
      ft.push_back(s);
    }
    for (auto& s : plant.takeRpmSamples()) rpm.push_back(s);
    for (auto& s : plant.takeJointStateSamples()) joints.push_back(s);
  }
  auto in = [](double t, double a, double b) { return t >= a - 1e-9 && t < b - 1e-9; };
  int imu_in = 0, imu_before = 0, imu_after = 0;
  for (const auto& s : imu) (in(s.stamp, 0.5, 0.7) ? imu_in : s.stamp < 0.5 ? imu_before : imu_after)++;
  EXPECT_EQ(imu_in, 0);
  EXPECT_GT(imu_before, 150);
  EXPECT_GT(imu_after, 100);
  // Camera: identical values during the fault, fresh stamps.
  const CameraSample* first_stuck = nullptr;
  int stuck = 0;
  for (const auto& s : cam) {
    if (!in(s.stamp, 0.5, 0.7)) continue;
    if (!first_stuck) first_stuck = &s;
    EXPECT_EQ(s.position, first_stuck->position);
    ++stuck;
  }
  EXPECT_GT(stuck, 30);
  int changed = 0;  // outside the fault the noisy camera never repeats itself
  for (size_t i = 1; i < cam.size(); ++i) {
    if (!in(cam[i].stamp, 0.5, 0.7) && cam[i].position != cam[i - 1].position) ++changed;
  }
  EXPECT_GT(changed, 100);
  // FT 1 garbage, FT 0 untouched.
  int garbage = 0;
  for (const auto& s : ft) {
    const bool bad = !s.wrench.allFinite() || s.wrench.cwiseAbs().maxCoeff() > 1e8;
    if (s.jet == 1 && in(s.stamp, 0.5, 0.7)) garbage += bad;
    if (s.jet == 0 || !in(s.stamp, 0.5, 0.7)) {
      EXPECT_FALSE(bad) << s.jet << " at " << s.stamp;
    }
  }
  EXPECT_EQ(garbage, 40);
  EXPECT_NEAR(max_ft3_delay, 0.05, 1e-6);
  // RPM of jet 2: 2 x + 1 while the fault lasts.
  const double idle = ironflight::jet_model::krpmFromThrust(p.jets.model, p.jets.model.thrust_min);
  int wrong_count = 0;
  for (const auto& s : rpm) {
    if (s.jet == 2 && in(s.stamp, 0.5, 1.0)) {
      EXPECT_NEAR(s.krpm, 2.0 * idle + 1.0, 1e-6);
      ++wrong_count;
    } else {
      EXPECT_NEAR(s.krpm, idle, 1e-6);
    }
  }
  EXPECT_EQ(wrong_count, 5);
  int joints_in = 0;
  for (const auto& s : joints) joints_in += in(s.stamp, 0.5, 0.7);
  EXPECT_GT(joints_in, 60);
  EXPECT_LT(joints_in, 140);  // about half of 200
}

TEST(PlantFaults, JetTetherAndWindFaults) {
  PlantParameters p = test::ownParameters();
  p.jets.start_running = true;
  Plant plant;
  plant.initialize(p);
  plant.setThrottleCommands({40, 40, 40, 40});
  plant.advance(3.0);
  plant.injectFault({"jet_0", FaultKind::Flameout, 3.0, 0.0, 0.0});
  plant.injectFault({"jet_1", FaultKind::ThrustLoss, 3.0, 0.0, 0.5});
  plant.injectFault({"jet_2", FaultKind::StuckThrottle, 3.0, 0.0, 0.0});
  FaultRequest gust{"wind", FaultKind::Gust, 3.0, 0.5, 40.0};
  gust.direction = Eigen::Vector3d(0, 1, 0);
  plant.injectFault(gust);
  plant.injectFault({"tether", FaultKind::Snag, 3.0, 0.0, 0.2});
  const GroundTruth before = plant.groundTruth();
  plant.setThrottleCommands({40, 40, 80, 40});
  double max_jump0 = 0.0, previous0 = before.thrust[0];
  bool gust_seen = false;
  for (int k = 0; k < 1000; ++k) {
    plant.advance(0.001);
    const GroundTruth g = plant.groundTruth();
    max_jump0 = std::max(max_jump0, std::abs(g.thrust[0] - previous0));
    previous0 = g.thrust[0];
    if (k < 400) gust_seen = gust_seen || (g.wind_force - Eigen::Vector3d(0, 40, 0)).norm() < 1e-9;
  }
  const GroundTruth g = plant.groundTruth();
  EXPECT_EQ(g.turbine_status[0], TurbineStatus::Failed);
  EXPECT_LT(g.thrust[0], 0.2 * before.thrust[0]);
  EXPECT_LT(max_jump0, 1.0);                                        // decays, no jump
  EXPECT_NEAR(g.thrust[1], 0.5 * g.thrust[3], 0.02 * g.thrust[3]);  // half of its twin
  EXPECT_NEAR(g.throttle[2], 40.0, 1e-9);                           // ignores the 80 % command
  EXPECT_TRUE(gust_seen);
  EXPECT_TRUE(g.wind_force.isZero());   // gust over after 0.5 s
  EXPECT_GT(g.cable_tension[0], 50.0);  // snagged rope pulls
  // Start failure: the turbine never reaches running.
  PlantParameters q = test::ownParameters();
  Plant cold;
  cold.initialize(q);
  cold.injectFault({"jet_3", FaultKind::StartFailure, 0.0, 0.0, 0.0});
  cold.setJetPower({true, true, true, true});
  cold.advance(q.jets.startup_time + 1.0);
  const GroundTruth c = cold.groundTruth();
  EXPECT_EQ(c.turbine_status[0], TurbineStatus::Running);
  EXPECT_EQ(c.turbine_status[3], TurbineStatus::Failed);
  // Bad requests name the problem.
  EXPECT_THROW(plant.injectFault({"imu", FaultKind::Flameout, 0.0, 0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(plant.injectFault({"jet_9", FaultKind::Flameout, 0.0, 0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(plant.injectFault({"sonar", FaultKind::Off, 0.0, 0.0, 0.0}), std::invalid_argument);
  EXPECT_EQ(faultKindFromString("stuck_throttle"), FaultKind::StuckThrottle);
}

TEST(PlantDeterminism, SameSeedBitIdenticalTwice) {
  auto run = [](unsigned long long seed) {
    PlantParameters p = test::ownParameters(false);
    p.seed = seed;
    p.jets.start_running = true;
    p.wind.gust_std = 10.0;
    Plant plant;
    plant.initialize(p);
    plant.injectFault({"imu", FaultKind::Intermittent, 0.2, 0.3, 0.3});
    std::vector<double> out;
    for (int k = 0; k < 200; ++k) {
      plant.setThrottleCommands({10.0 + k * 0.1, 20, 30, 40});
      plant.advance(0.005);
      const GroundTruth g = plant.groundTruth();
      for (int i = 0; i < 3; ++i) out.push_back(g.base_position(i));
      for (int i = 0; i < 4; ++i) out.push_back(g.base_orientation.coeffs()(i));
      out.insert(out.end(), g.thrust.begin(), g.thrust.end());
      out.insert(out.end(), g.joint_position.begin(), g.joint_position.end());
      for (const auto& f : g.feet) out.push_back(f.force.z());
      // Every field of every sample of every sensor stream.
      auto put3 = [&out](const Eigen::Vector3d& v) { out.insert(out.end(), v.data(), v.data() + 3); };
      auto put4 = [&out](const Eigen::Quaterniond& q) {
        out.insert(out.end(), q.coeffs().data(), q.coeffs().data() + 4);
      };
      for (const auto& s : plant.takeImuSamples()) {
        out.push_back(s.stamp);
        put4(s.orientation);
        put3(s.angular_velocity);
        put3(s.linear_acceleration);
      }
      for (const auto& s : plant.takeCameraSamples()) {
        out.push_back(s.stamp);
        put3(s.position);
        put4(s.orientation);
        put3(s.linear_velocity);
        put3(s.angular_velocity);
      }
      for (const auto& s : plant.takeFtSamples()) {
        out.push_back(s.stamp);
        out.push_back(s.jet);
        out.insert(out.end(), s.wrench.data(), s.wrench.data() + 6);
      }
      for (const auto& s : plant.takeJointStateSamples()) {
        out.push_back(s.stamp);
        out.insert(out.end(), s.position.begin(), s.position.end());
        out.insert(out.end(), s.velocity.begin(), s.velocity.end());
        out.insert(out.end(), s.effort.begin(), s.effort.end());
      }
      for (const auto& s : plant.takeRpmSamples()) {
        out.push_back(s.stamp);
        out.push_back(s.jet);
        out.push_back(s.krpm);
      }
    }
    return out;
  };
  const auto a = run(7), b = run(7), c = run(8);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  EXPECT_TRUE(a.size() != c.size() || std::memcmp(a.data(), c.data(), a.size() * sizeof(double)) != 0);
}

namespace {

// Rotation vector of a^-1 b (the small rotation perturb() applied).
Eigen::Vector3d rotationBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::AngleAxisd d(a.inverse() * b);
  double angle = d.angle();
  if (angle > M_PI) angle -= 2.0 * M_PI;
  return angle * d.axis();
}

void append(std::vector<double>& out, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) out.push_back(v(i));
}

}  // namespace

// Every white-noise channel: the measured standard deviation is within 5 % of
// the configured one. Two plants with the same seed, one noisy and one
// noise-free: the physics does not depend on the sensors, so sample by sample
// noisy - clean is the noise itself (no truth to model). Bias and vibration
// are off; all rates are raised to 2 kHz so that every channel gets > 20000
// scalar samples in 4 s (std estimate rel. error ~1/sqrt(2N) < 0.5 %: the 5 %
// bound is > 10 sigma).
TEST(PlantSensors, WhiteNoiseStdWithinFivePercent) {
  auto make = [](bool noisy) {
    PlantParameters p = test::ownParameters(!noisy);
    p.jets.start_running = true;  // RPM noise only when the turbine turns
    auto& s = p.sensors;
    s.imu.gyro.bias_std = s.imu.gyro.vibration_std_per_newton = 0.0;
    s.imu.accelerometer.bias_std = s.imu.accelerometer.vibration_std_per_newton = 0.0;
    s.ft.force.bias_std = s.ft.force.vibration_std_per_newton = 0.0;
    s.ft.torque.bias_std = s.ft.torque.vibration_std_per_newton = 0.0;
    s.imu.rate = s.camera.rate = s.ft.rate = s.joints.rate = s.rpm.rate = 2000.0;
    return p;
  };
  const PlantParameters pn = make(true);
  Plant noisy, clean;
  noisy.initialize(pn);
  clean.initialize(make(false));
  noisy.advance(4.0);
  clean.advance(4.0);
  const auto imu_n = noisy.takeImuSamples(), imu_c = clean.takeImuSamples();
  const auto cam_n = noisy.takeCameraSamples(), cam_c = clean.takeCameraSamples();
  const auto ft_n = noisy.takeFtSamples(), ft_c = clean.takeFtSamples();
  const auto js_n = noisy.takeJointStateSamples(), js_c = clean.takeJointStateSamples();
  const auto rpm_n = noisy.takeRpmSamples(), rpm_c = clean.takeRpmSamples();
  ASSERT_EQ(imu_n.size(), imu_c.size());
  ASSERT_EQ(cam_n.size(), cam_c.size());
  ASSERT_EQ(ft_n.size(), ft_c.size());
  ASSERT_EQ(js_n.size(), js_c.size());
  ASSERT_EQ(rpm_n.size(), rpm_c.size());
  std::vector<double> gyro, accel, imu_orientation, cam_position, cam_orientation, cam_velocity, cam_rate, ft_force,
      ft_torque, joint_position, joint_velocity, joint_effort, krpm;
  for (size_t k = 0; k < imu_n.size(); ++k) {
    append(gyro, imu_n[k].angular_velocity - imu_c[k].angular_velocity);
    append(accel, imu_n[k].linear_acceleration - imu_c[k].linear_acceleration);
    append(imu_orientation, rotationBetween(imu_c[k].orientation, imu_n[k].orientation));
  }
  for (size_t k = 0; k < cam_n.size(); ++k) {
    append(cam_position, cam_n[k].position - cam_c[k].position);
    append(cam_orientation, rotationBetween(cam_c[k].orientation, cam_n[k].orientation));
    append(cam_velocity, cam_n[k].linear_velocity - cam_c[k].linear_velocity);
    append(cam_rate, cam_n[k].angular_velocity - cam_c[k].angular_velocity);
  }
  for (size_t k = 0; k < ft_n.size(); ++k) {
    ASSERT_EQ(ft_n[k].jet, ft_c[k].jet);
    const Vector6d d = ft_n[k].wrench - ft_c[k].wrench;
    append(ft_force, d.head<3>());
    append(ft_torque, d.tail<3>());
  }
  for (size_t k = 0; k < js_n.size(); ++k) {
    for (size_t j = 0; j < js_n[k].position.size(); ++j) {
      joint_position.push_back(js_n[k].position[j] - js_c[k].position[j]);
      joint_velocity.push_back(js_n[k].velocity[j] - js_c[k].velocity[j]);
      joint_effort.push_back(js_n[k].effort[j] - js_c[k].effort[j]);
    }
  }
  for (size_t k = 0; k < rpm_n.size(); ++k) krpm.push_back(rpm_n[k].krpm - rpm_c[k].krpm);
  const auto& s = pn.sensors;
  const struct {
    const char* name;
    const std::vector<double>& errors;
    double configured;
  } channels[] = {
      {"imu gyro", gyro, s.imu.gyro.white_std},
      {"imu accelerometer", accel, s.imu.accelerometer.white_std},
      {"imu orientation", imu_orientation, s.imu.orientation_std},
      {"camera position", cam_position, s.camera.position_std},
      {"camera orientation", cam_orientation, s.camera.orientation_std},
      {"camera linear velocity", cam_velocity, s.camera.linear_velocity_std},
      {"camera angular velocity", cam_rate, s.camera.angular_velocity_std},
      {"ft force", ft_force, s.ft.force.white_std},
      {"ft torque", ft_torque, s.ft.torque.white_std},
      {"joint position", joint_position, s.joints.position_std},
      {"joint velocity", joint_velocity, s.joints.velocity_std},
      {"joint effort", joint_effort, s.joints.effort_std},
      {"rpm", krpm, s.rpm.std_krpm},
  };
  for (const auto& c : channels) {
    ASSERT_GT(c.configured, 0.0) << c.name;
    EXPECT_GE(c.errors.size(), 20000u) << c.name;
    std::printf("%-24s n %6zu  measured/configured std %.4f\n", c.name, c.errors.size(),
                stdOf(c.errors) / c.configured);
    EXPECT_NEAR(stdOf(c.errors), c.configured, 0.05 * c.configured) << c.name << " over " << c.errors.size();
  }
}

// Slow (rate drop): while the fault lasts the channel produces at most
// `magnitude` samples per second, evenly spaced; other channels and the time
// outside the window keep their rate.
TEST(PlantFaults, SlowDropsTheRate) {
  Plant plant;
  plant.initialize(test::ownParameters());
  plant.injectFault({"imu", FaultKind::Slow, 0.5, 0.5, 50.0});
  plant.injectFault({"ft_2", FaultKind::Slow, 0.5, 0.5, 20.0});
  plant.injectFault({"joints", FaultKind::Slow, 0.5, 0.0, 100.0});  // permanent
  plant.advance(1.5);
  auto in = [](double t) { return t >= 0.5 - 1e-9 && t < 1.0 - 1e-9; };
  std::vector<double> imu_in;
  int imu_before = 0, imu_after = 0;
  for (const auto& s : plant.takeImuSamples()) {
    if (in(s.stamp)) imu_in.push_back(s.stamp);
    else (s.stamp < 0.5 ? imu_before : imu_after)++;
  }
  // The first slow sample comes one slow period after the last normal one.
  EXPECT_EQ(imu_in.size(), 25u);  // 50 Hz over 0.5 s
  for (size_t k = 1; k < imu_in.size(); ++k) EXPECT_NEAR(imu_in[k] - imu_in[k - 1], 0.02, 1e-9);
  EXPECT_EQ(imu_before, 200);  // 400 Hz from t = 0
  EXPECT_EQ(imu_after, 201);   // 400 Hz again from t = 1.0 to 1.5 inclusive
  int ft2_in = 0, ft0_in = 0;
  for (const auto& s : plant.takeFtSamples()) {
    if (!in(s.stamp)) continue;
    ft2_in += s.jet == 2;
    ft0_in += s.jet == 0;
  }
  EXPECT_EQ(ft2_in, 10);   // 20 Hz
  EXPECT_EQ(ft0_in, 100);  // 200 Hz untouched
  int joints_late = 0;
  for (const auto& s : plant.takeJointStateSamples()) joints_late += s.stamp >= 1.0 - 1e-9;
  EXPECT_EQ(joints_late, 50);  // still 100 Hz after 1 s (permanent)
  EXPECT_THROW(plant.injectFault({"imu", FaultKind::Slow, 0.0, 0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(plant.injectFault({"jet_0", FaultKind::Slow, 0.0, 0.0, 10.0}), std::invalid_argument);
  EXPECT_EQ(faultKindFromString("slow"), FaultKind::Slow);
}
