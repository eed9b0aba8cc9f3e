// MpcParameters validation, warped horizon and YAML loader.
#include "ironflight/flight_control/mpc_parameters.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <numeric>

using namespace ironflight::flight_control;

namespace {
MpcParameters valid() {
  MpcParameters p;
  p.jets = ironflight::jet_model::loadJetModelParameters("models/ironflight-mk3/jets.yaml");
  return p;
}
void expectError(const MpcParameters& p, const std::string& field) {
  try {
    validate(p);
    FAIL() << "no error for " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}
std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = std::string(::testing::TempDir()) + name;
  std::ofstream(path) << text;
  return path;
}
// What loadMpcParameters(path) throws ("no error" if it does not).
std::string message(const std::string& path) {
  try {
    loadMpcParameters(path);
  } catch (const std::runtime_error& e) {
    return std::string(e.what());
  }
  return std::string("no error");
}
}  // namespace

TEST(MpcParameters, DefaultsAreValid) { EXPECT_NO_THROW(validate(valid())); }

TEST(MpcParameters, ErrorsNameTheField) {
  MpcParameters p = valid();
  p.weights.com_position[2] = -1.0;
  expectError(p, "weights.com_position[2]");
  p = valid();
  p.joints.position_max[3] = p.joints.position_min[3] - 0.1;
  expectError(p, "joints.position_max[3]");
  p = valid();
  p.joints.velocity_max[5] = 0.0;
  expectError(p, "joints.velocity_max[5]");
  p = valid();
  p.horizon.first_step = 0.05;  // 7 × 0.05 > 0.1
  expectError(p, "horizon.first_step");
  p = valid();
  p.throttle_max = -1.0;
  expectError(p, "throttle_max");
  p = valid();
  p.max_abs_pitch = 1.6;
  expectError(p, "max_abs_pitch");
  p = valid();
  p.horizon.mpc_period = 0.01;
  expectError(p, "horizon.mpc_period");
  p = valid();
  p.jets.thrust_max = 0.0;
  expectError(p, "jets");
  p = valid();
  p.horizon.joint_control_nodes = 18;  // more than the 17 nodes
  expectError(p, "horizon.joint_control_nodes");
}

TEST(MpcParameters, WarpedStepsGrowAndSum) {
  HorizonParameters h;
  h.fine_steps = 5;
  h.first_step = 0.01;
  h.fine_duration = 0.2;
  h.coarse_steps = 3;
  h.coarse_step = 0.2;
  const auto dt = horizonStepDurations(h);
  ASSERT_EQ(dt.size(), 8u);
  EXPECT_NEAR(dt[0], 0.01, 1e-12);
  EXPECT_NEAR(std::accumulate(dt.begin(), dt.begin() + 5, 0.0), 0.2, 1e-12);
  for (int k = 1; k < 5; ++k) EXPECT_NEAR(dt[k] / dt[k - 1], dt[1] / dt[0], 1e-9);  // geometric
  EXPECT_NEAR(std::accumulate(dt.begin(), dt.end(), 0.0), 0.8, 1e-12);
}

TEST(MpcParameters, LoadsTheShippedConfig) {
  const auto p = loadMpcParameters("components/flight_controller/lib/config/mpc.yaml");
  EXPECT_EQ(p.horizon.fine_steps, 7);
  EXPECT_DOUBLE_EQ(p.joints.position_max[3], 1.6);
  EXPECT_DOUBLE_EQ(p.weights.com_position[2], 1000.0);
  EXPECT_DOUBLE_EQ(p.weights.rpy_error_integral[1], 10.0);  // scalar broadcast
  EXPECT_DOUBLE_EQ(p.jets.thrust_max, 227.03);
  EXPECT_EQ(p.qp.max_iterations, 50);
  EXPECT_TRUE(p.qp.warm_start_active_set);  // off in QpSettings, on for the MPC
}

TEST(MpcParameters, YamlErrorsNameFileLineAndField) {
  const std::string jets =
      std::string(std::getenv("IRONFLIGHT_SOURCE_DIR") ? std::getenv("IRONFLIGHT_SOURCE_DIR") : ".") +
      "/models/ironflight-mk3/jets.yaml";
  std::string m = message(writeTemp("mpc_unknown.yaml", "jets_file: " + jets + "\nweights:\n  com_positon: 1\n"));
  EXPECT_NE(m.find("unknown key 'com_positon' in weights"), std::string::npos) << m;
  EXPECT_NE(m.find(":3:"), std::string::npos) << m;
  m = message(writeTemp("mpc_size.yaml", "jets_file: " + jets + "\njoints:\n  posture: [1, 2]\n"));
  EXPECT_NE(m.find("joints.posture"), std::string::npos) << m;
  m = message(writeTemp("mpc_value.yaml", "jets_file: " + jets + "\nweights:\n  rpy: [1, -2, 3]\n"));
  EXPECT_NE(m.find("weights.rpy[1]"), std::string::npos) << m;
  m = message(writeTemp("mpc_bool.yaml", "jets_file: " + jets + "\nqp:\n  warm_start_active_set: maybe\n"));
  EXPECT_NE(m.find("qp.warm_start_active_set' must be true or false"), std::string::npos) << m;
  m = message(writeTemp("mpc_nojets.yaml", "gravity: 9.81\n"));
  EXPECT_NE(m.find("jets_file"), std::string::npos) << m;
}

// `base:` loads another file first; this file's keys override it (how a
// robot's config names only what differs from the default).
TEST(MpcParameters, BaseFileIsLoadedFirstAndOverridden) {
  const std::string src = std::getenv("IRONFLIGHT_SOURCE_DIR") ? std::getenv("IRONFLIGHT_SOURCE_DIR") : ".";
  const std::string base = src + "/components/flight_controller/lib/config/mpc.yaml";
  const MpcParameters d = loadMpcParameters(base);
  const MpcParameters p = loadMpcParameters(
      writeTemp("mpc_layered.yaml", "base: " + base + "\nweights:\n  joint_increment: 123\njoints:\n  posture: 0.2\n"));
  EXPECT_DOUBLE_EQ(p.weights.joint_increment[5], 123.0);
  EXPECT_DOUBLE_EQ(p.joints.posture[0], 0.2);
  EXPECT_NE(d.weights.joint_increment[5], 123.0);
  // Everything else is the base's, the jets model included (its path is
  // resolved beside the base file).
  EXPECT_EQ(p.weights.com_position, d.weights.com_position);
  EXPECT_EQ(p.joints.position_max, d.joints.position_max);
  EXPECT_EQ(p.horizon.joint_control_nodes, d.horizon.joint_control_nodes);
  EXPECT_DOUBLE_EQ(p.grounded_below_alpha, d.grounded_below_alpha);
  EXPECT_DOUBLE_EQ(p.jets.thrust_max, d.jets.thrust_max);
  EXPECT_DOUBLE_EQ(p.qp.eps_rel, d.qp.eps_rel);
}

TEST(MpcParameters, BadBaseFilesAreNamed) {
  std::string m = message(writeTemp("mpc_nobase.yaml", "base: does_not_exist.yaml\n"));
  EXPECT_NE(m.find("'base' names"), std::string::npos) << m;
  EXPECT_NE(m.find("does_not_exist.yaml"), std::string::npos) << m;
  const std::string a = std::string(::testing::TempDir()) + "mpc_cycle_a.yaml";
  writeTemp("mpc_cycle_b.yaml", "base: " + a + "\n");
  writeTemp("mpc_cycle_a.yaml", "base: " + std::string(::testing::TempDir()) + "mpc_cycle_b.yaml\n");
  m = message(a);
  EXPECT_NE(m.find("deep (a cycle?)"), std::string::npos) << m;
}
