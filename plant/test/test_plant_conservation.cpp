// Physics checks against closed-form or independently computed references:
// free fall at g, energy conservation of an undamped rope pendulum, the jet
// step response (and the slow-spool fault) against an RK4 integration of the
// jet formula written here, and the 1 kHz lockstep time grid.
#include "test_common.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace ironflight::plant;

namespace {

// The project's robot in the air: no contact spheres, no cables, no wind,
// jets off, 10 m above a ground it never reaches.
PlantParameters freeBody() {
  PlantParameters p = test::ownParameters();
  p.contact.feet.clear();
  p.cables.clear();
  p.initial.place_on_ground = false;
  p.initial.base_position = Eigen::Vector3d(0.0, 0.0, 10.0);
  p.wind.steady_force.setZero();
  p.wind.gust_std = 0.0;
  return p;
}

// The jet formula of libs/jet_model/include/ironflight/jet_model/jet_model.hpp,
// written out again so the test does not rely on jet_model::thrustAcceleration.
double jetFormula(const ironflight::jet_model::JetModelParameters& m, double T, double Td, double u) {
  return m.K_T * T + m.K_TT * T * T + m.K_D * Td + m.K_DD * Td * Td + m.K_TD * T * Td + m.c +
         (m.B_U + m.B_T * T + m.B_D * Td) * (u + m.B_UU * u * u);
}

// Thrust over time from (T0, 0) with the throttle held at u: classic RK4 on a
// 10 us step (50x finer than the plant's), thrust clamped into
// [thrust_min, thrust_max] with the rate zeroed when pinned (the model's
// physical limits). Returns the thrust every `every` seconds for `duration`.
std::vector<double> referenceStep(const ironflight::jet_model::JetModelParameters& m, double T0, double u,
                                  double duration, double every) {
  const double h = 1e-5;
  const long long per_sample = std::llround(every / h);
  const long long n = std::llround(duration / h);
  double T = T0, Td = 0.0;
  std::vector<double> out;
  for (long long k = 1; k <= n; ++k) {
    const double k1T = Td, k1D = jetFormula(m, T, Td, u);
    const double k2T = Td + 0.5 * h * k1D, k2D = jetFormula(m, T + 0.5 * h * k1T, Td + 0.5 * h * k1D, u);
    const double k3T = Td + 0.5 * h * k2D, k3D = jetFormula(m, T + 0.5 * h * k2T, Td + 0.5 * h * k2D, u);
    const double k4T = Td + h * k3D, k4D = jetFormula(m, T + h * k3T, Td + h * k3D, u);
    T += h / 6.0 * (k1T + 2 * k2T + 2 * k3T + k4T);
    Td += h / 6.0 * (k1D + 2 * k2D + 2 * k3D + k4D);
    if (T <= m.thrust_min) {
      T = m.thrust_min;
      Td = std::max(Td, 0.0);
    }
    if (T >= m.thrust_max) {
      T = m.thrust_max;
      Td = std::min(Td, 0.0);
    }
    if (k % per_sample == 0) out.push_back(T);
  }
  return out;
}

}  // namespace

// With contact and tether disabled, gravity is the only external force: the
// COM accelerates at exactly -g whatever the joints do (their torques are
// internal), and the IMU (specific force) reads ~0.
TEST(PlantConservation, FreeFallMatchesGravity) {
  PlantParameters p = freeBody();
  Plant plant;
  plant.initialize(p);
  const GroundTruth g0 = plant.groundTruth();
  plant.takeImuSamples();
  const double duration = 0.5;
  plant.advance(duration);
  const GroundTruth g1 = plant.groundTruth();
  const Eigen::Vector3d a = (g1.com_velocity - g0.com_velocity) / duration;
  EXPECT_NEAR(a.z(), -p.gravity, 1e-6);
  EXPECT_LT(a.head<2>().norm(), 1e-6);
  // Position: z0 - g t^2 / 2, up to the first-order integrator's offset
  // g h t / 2 (semi-explicit Euler); the bound is twice that.
  const double drop = g0.com_position.z() - g1.com_position.z();
  EXPECT_NEAR(drop, 0.5 * p.gravity * duration * duration, p.gravity * p.integration_step * duration);
  const auto imu = plant.takeImuSamples();
  ASSERT_GE(imu.size(), 150u);
  for (const auto& s : imu) EXPECT_LT(s.linear_acceleration.norm(), 1e-6) << "at " << s.stamp;
}

// Undamped elastic pendulum: every joint locked (one rigid body), rope
// damping 0, no contact, wind or thrust; the robot starts at rest with the
// rope stretched 5 cm and 30 cm to the side of the anchor, so it bounces and
// swings. Kinetic + gravity + rope elastic energy must stay constant.
// Tolerance: the semi-explicit Euler step is symplectic, so the energy does
// not drift but oscillates by O(h w) of the energy exchanged (rope mode w =
// sqrt(k/m) ~ 17 rad/s, h w ~ 0.9 %); the bound is 2 % of the largest kinetic
// energy of the run, plus a drift bound of 0.5 % between the first and last second.
TEST(PlantConservation, UndampedRopePendulumConservesEnergy) {
  PlantParameters p = freeBody();
  p.joint_control.locked_joints = {"*"};
  Plant probe;
  probe.initialize(p);
  const Eigen::Vector3d eyelet = probe.framePose("tether_eyelet").translation();
  CableParameters rope;
  rope.name = "crane";
  rope.anchor = eyelet + Eigen::Vector3d(0.3, 0.0, 0.8);
  rope.rest_length = (rope.anchor - eyelet).norm() - 0.05;
  rope.damping = 0.0;
  p.cables = {rope};
  Plant plant;
  plant.initialize(p);
  EXPECT_TRUE(plant.jointNames().empty());
  auto energy = [](const GroundTruth& g) {
    return g.kinetic_energy + g.gravity_potential_energy + g.cable_elastic_energy;
  };
  const double e0 = energy(plant.groundTruth());
  double max_kinetic = 0.0, max_error = 0.0, first_second = 0.0, last_second = 0.0;
  const int n = 5000;  // 5 s at 1 kHz
  for (int k = 0; k < n; ++k) {
    plant.advance(0.001);
    const GroundTruth g = plant.groundTruth();
    max_kinetic = std::max(max_kinetic, g.kinetic_energy);
    max_error = std::max(max_error, std::abs(energy(g) - e0));
    if (k < 1000) first_second += energy(g) / 1000.0;
    if (k >= n - 1000) last_second += energy(g) / 1000.0;
  }
  std::printf("energy: max kinetic %.3f J, max |E - E0| %.4f J (%.3f %%), drift first->last second %.5f J\n",
              max_kinetic, max_error, 100.0 * max_error / max_kinetic, last_second - first_second);
  EXPECT_GT(max_kinetic, 20.0);  // it really swings [J]
  EXPECT_LT(max_error, 0.02 * max_kinetic) << "max kinetic " << max_kinetic;
  EXPECT_LT(std::abs(last_second - first_second), 0.005 * max_kinetic);
  // Same set-up with the rope's damping back: energy is lost.
  p.cables[0].damping = 300.0;
  Plant damped;
  damped.initialize(p);
  damped.advance(2.0);
  EXPECT_LT(energy(damped.groundTruth()), e0 - 0.1 * max_kinetic);
}

// Throttle step 0 -> 60 % on running jets: the plant's thrust equals a fine
// RK4 integration of the jet formula from idle, and a slow_spool fault
// (factor 2) gives the same curve at half speed.
TEST(PlantConservation, JetStepMatchesIndependentIntegration) {
  PlantParameters p = freeBody();
  p.jets.start_running = true;
  const auto& m = p.jets.model;
  Plant plant;
  plant.initialize(p);
  plant.injectFault({"jet_1", FaultKind::SlowSpool, 1.0, 0.0, 2.0});
  plant.advance(1.0);  // the ECUs sample at 10 Hz: t = 1.0 s is a sampling instant
  ASSERT_DOUBLE_EQ(plant.groundTruth().thrust[0], m.thrust_min);
  const double u = 60.0, duration = 3.0;
  plant.setThrottleCommands({u, u, u, u});
  const auto reference = referenceStep(m, m.thrust_min, u, duration, 0.001);
  double max_error = 0.0, max_slow_error = 0.0, max_change = 0.0;
  for (size_t k = 0; k < reference.size(); ++k) {
    plant.advance(0.001);
    const GroundTruth g = plant.groundTruth();
    max_error = std::max(max_error, std::abs(g.thrust[0] - reference[k]));
    max_change = std::max(max_change, std::abs(reference[k] - m.thrust_min));
    if (k % 2 == 1) {  // slowed twice: at t it is where the normal jet was at t / 2
      max_slow_error = std::max(max_slow_error, std::abs(g.thrust[1] - reference[k / 2]));
    }
    EXPECT_DOUBLE_EQ(g.thrust[2], g.thrust[0]);
  }
  std::printf("jet step: max |plant - RK4| %.3g N, slow spool %.3g N, step size %.1f N\n", max_error, max_slow_error,
              max_change);
  EXPECT_GT(max_change, 50.0);  // a real step [N]
  EXPECT_LT(max_error, 1e-6);   // [N]: RK4 at 0.5 ms vs 10 us
  EXPECT_LT(max_slow_error, 1e-6);
  const GroundTruth g = plant.groundTruth();
  EXPECT_LT(g.thrust[1], g.thrust[0] - 5.0);  // still behind at the end
  EXPECT_THROW(plant.injectFault({"jet_0", FaultKind::SlowSpool, 0.0, 0.0, 0.5}), std::invalid_argument);
  EXPECT_THROW(plant.injectFault({"imu", FaultKind::SlowSpool, 0.0, 0.0, 2.0}), std::invalid_argument);
  EXPECT_EQ(faultKindFromString("slow_spool"), FaultKind::SlowSpool);
}

// The node steps the plant with advance(0.001) at 1 kHz: the default step
// divides 1 ms, the joint loop and the joint-state sensor run at 1 kHz, so
// every call yields exactly one controller tick and one joint sample,
// stamped on the millisecond grid.
TEST(PlantConservation, LockstepAt1kHz) {
  PlantParameters p = test::ownParameters();
  const double steps_per_ms = 1e-3 / p.integration_step;
  EXPECT_NEAR(steps_per_ms, std::round(steps_per_ms), 1e-9);
  EXPECT_DOUBLE_EQ(p.joint_control.rate, 1000.0);
  EXPECT_DOUBLE_EQ(p.sensors.joints.rate, 1000.0);
  Plant plant;
  plant.initialize(p);
  plant.takeJointStateSamples();
  plant.takeImuSamples();
  size_t imu = 0;
  for (int k = 1; k <= 1000; ++k) {
    plant.advance(0.001);
    ASSERT_NEAR(plant.time(), k * 1e-3, 1e-12);
    const auto joints = plant.takeJointStateSamples();
    ASSERT_EQ(joints.size(), 1u) << "call " << k;
    ASSERT_NEAR(joints[0].stamp, k * 1e-3, 1e-12);
    imu += plant.takeImuSamples().size();
  }
  EXPECT_EQ(imu, 400u);
  // A split of the same millisecond lands on the same grid.
  Plant split;
  split.initialize(p);
  for (int k = 0; k < 1000; ++k) {
    split.advance(0.0003);
    split.advance(0.0007);
  }
  EXPECT_NEAR(split.time(), 1.0, 1e-12);
  EXPECT_EQ(split.groundTruth().base_position, plant.groundTruth().base_position);
}
