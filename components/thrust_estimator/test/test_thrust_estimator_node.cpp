// The ThrustEstimator component on DDS: constant throttle, RPM and force-torque
// readings consistent with 100 N per jet are published by a test node while
// the test steps simulated time on /clock; the estimate settles at 100 N.
// Halfway the left elbow turns by 1.2 rad: the left forearm's FT sensor sees
// the turbine's weight from another angle (17 N less along the jet axis), and
// the estimate stays at 100 N only if the node takes the sensor's orientation
// from /joint_states. At the same time the robot accelerates upwards at
// 3 m/s^2 (the IMU says so): the sensors carry m*a = 8.4 N more, which the
// node removes (compensate_inertial_force). The first 0.3 s the turbines are
// still starting (no thrust) while the jet model expects idle: fusing that
// would teach the filter a bias of the idle thrust (15 N).
// Deactivating stops its output.
#include <gtest/gtest.h>
#include <unistd.h>

#include <geometry_msgs/msg/WrenchStampedPubSubTypes.h>
#include <ironflight_msgs/msg/JetCommandPubSubTypes.h>
#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <ironflight_msgs/msg/ThrustEstimatePubSubTypes.h>
#include <rosgraph_msgs/msg/ClockPubSubTypes.h>
#include <sensor_msgs/msg/ImuPubSubTypes.h>
#include <sensor_msgs/msg/JointStatePubSubTypes.h>

#include <cmath>
#include <map>
#include <iostream>
#include <mutex>
#include <vector>

#include "ironflight/testing/dds_test_support.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/msg_conversions.hpp"
#include "ironflight/jet_model/jet_model.hpp"
#include "ironflight/robot_model/sensor_frame_kinematics.hpp"
#include "ironflight/thrust_estimator_node/thrust_estimator_node.hpp"

using namespace ironflight::framework;
namespace msg = ironflight_msgs::msg;
using WrenchPST = geometry_msgs::msg::WrenchStampedPubSubType;

namespace {
const std::vector<std::string> kJets{"l_arm_jet_turbine", "r_arm_jet_turbine", "chest_l_jet_turbine",
                                     "chest_r_jet_turbine"};
const std::vector<std::string> kFtFrames{"l_arm_jet_ft", "r_arm_jet_ft", "chest_l_jet_ft", "chest_r_jet_ft"};
const std::vector<std::string> kArmJoints{"l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw", "l_elbow",
                                          "r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow"};
}  // namespace

TEST(ThrustEstimatorNode, ConstantInputsFor100NewtonsSettleAt100NewtonsAndDeactivateStopsOutput) {
  const auto model = ironflight::jet_model::loadJetModelParameters("models/ironflight-mk3/jets.yaml");
  const double kThrust = 100.0;
  const double throttle = ironflight::jet_model::steadyStateThrottle(model, kThrust);
  ironflight::jet_model::JetState truth{model.thrust_min, 0.0};  // idle once lit
  std::map<int, double> truth_at;                                // tick -> true thrust [N]
  const double kMass = 2.8;                                      // the component's default turbine_mass

  ironflight::thrust_estimator_node::registerComponents();
  Context ctx(ironflight::testing::isolatedOptions());
  NodeOptions o;
  o.use_sim_time = true;
  auto node = ComponentRegistry::instance().create("ironflight/ThrustEstimator", ctx, "thrust_estimator", o);
  Node test(ctx, "test_driver");
  auto clock = test.createPublisher<rosgraph_msgs::msg::ClockPubSubType>("/clock", QosProfile{}.reliable());
  auto telemetry = test.createPublisher<msg::JetTelemetryPubSubType>("/jets/telemetry", QosProfile{}.reliable());
  auto command = test.createPublisher<msg::JetCommandPubSubType>("/jets/command", QosProfile{}.reliable());
  auto joints = test.createPublisher<sensor_msgs::msg::JointStatePubSubType>("/joint_states", QosProfile{}.reliable());
  ironflight::robot_model::SensorFrameKinematics frames;  // the test's own copy, to make consistent readings
  frames.initialize(ironflight::robot_model::loadRobotModel("models/ironflight-mk3/ironflight_mk3.urdf"), kFtFrames);
  std::vector<double> arm_pose = {0.1, 0.15, 0.0, 0.1, 0.1, 0.15, 0.0, 0.1};
  auto imu = test.createPublisher<sensor_msgs::msg::ImuPubSubType>("/imu", QosProfile{}.reliable());
  double acceleration_up = 0.0;  // [m/s^2] of the whole robot (arms held still)
  std::vector<std::shared_ptr<Publisher<WrenchPST>>> ft;
  for (const auto& j : kJets) ft.push_back(test.createPublisher<WrenchPST>("/ft/" + j, QosProfile{}.reliable()));
  std::mutex m;
  std::vector<msg::ThrustEstimate> out;
  auto sub = test.createSubscription<msg::ThrustEstimatePubSubType>(
      "/estimation/thrust", QosProfile{}.reliable().keepLast(100), [&](const msg::ThrustEstimate& e) {
        std::lock_guard<std::mutex> l(m);
        out.push_back(e);
      });
  ASSERT_TRUE(node->configure().accepted);
  ASSERT_TRUE(node->activate().accepted);
  Executor exec;
  exec.add(*node);
  exec.add(test);
  exec.spinUntil(
      [&] {
        bool ok = sub->matchedPublishers() == 1 && clock->matchedSubscriptions() >= 1 &&
                  telemetry->matchedSubscriptions() == 1 && command->matchedSubscriptions() == 1 &&
                  joints->matchedSubscriptions() == 1 && imu->matchedSubscriptions() == 1;
        for (auto& p : ft) ok = ok && p->matchedSubscriptions() == 1;
        return ok;
      },
      std::chrono::seconds(10));

  auto count = [&] {
    std::lock_guard<std::mutex> l(m);
    return out.size();
  };
  auto tick = [&](int k, bool expect_output) {
    const double t = 0.01 * k;
    msg::JetCommand c;
    c.header().stamp(toTimeMsg(t));
    msg::JetTelemetry tm;
    tm.header().stamp(toTimeMsg(t));
    // The first 0.3 s the turbines are still starting (no thrust, no RPM yet),
    // then idle for 0.2 s, then throttled up for 100 N: the true thrust spools
    // up as the jet model says (the same model the estimator runs).
    const bool starting = k <= 30, idle = !starting && k <= 50;
    namespace T = msg::JetTelemetry_Constants;
    if (!starting && !idle) truth = ironflight::jet_model::integrate(model, truth, throttle, 0.01);
    const double thrust = starting ? 0.0 : truth.thrust;
    truth_at[k] = thrust;
    for (std::size_t i = 0; i < 4; ++i) {
      c.throttle()[i] = starting || idle ? 0.0 : throttle;
      tm.state()[i] = starting ? T::STATE_STARTING : idle ? T::STATE_IDLE : T::STATE_RUNNING;
      tm.throttle()[i] = c.throttle()[i];
      tm.rpm()[i] = starting ? 0.0 : 1000.0 * ironflight::jet_model::krpmFromThrust(model, thrust);
    }
    command->publish(c);
    telemetry->publish(tm);
    sensor_msgs::msg::JointState js;
    js.header().stamp(toTimeMsg(t));
    js.name(kArmJoints);
    js.position(arm_pose);
    joints->publish(js);
    sensor_msgs::msg::Imu im;  // level, so its specific force is g + a straight up
    im.header().stamp(toTimeMsg(t));
    im.orientation().w(1.0);
    im.linear_acceleration(toVector3Msg(Eigen::Vector3d(0.0, 0.0, 9.80665 + acceleration_up)));
    imu->publish(im);
    frames.setJointState(kArmJoints, arm_pose);
    for (std::size_t j = 0; j < ft.size(); ++j) {
      geometry_msgs::msg::WrenchStamped w;
      w.header().stamp(toTimeMsg(t));
      // No base estimate: base = world. Jet axis +z (the default) in the sensor
      // frame: thrust plus the turbine's weight, seen in the sensor frame.
      const Eigen::Matrix3d R_ws = frames.frameInBase(j).linear();
      const Eigen::Vector3d f = thrust * Eigen::Vector3d::UnitZ() +
                                R_ws.transpose() * Eigen::Vector3d(0.0, 0.0, -kMass * (9.80665 + acceleration_up));
      w.wrench().force(toVector3Msg(f));
      ft[j]->publish(w);
    }
    exec.spinUntil([] { return false; }, std::chrono::milliseconds(10));  // inputs first
    const std::size_t before = count();
    rosgraph_msgs::msg::Clock cl;
    cl.clock(toTimeMsg(t));
    clock->publish(cl);
    if (expect_output) exec.spinUntil([&] { return count() > before; }, std::chrono::milliseconds(300));
    else exec.spinUntil([] { return false; }, std::chrono::milliseconds(20));
  };
  for (int k = 1; k <= 150; ++k) tick(k, true);
  arm_pose[3] += 1.2;  // l_elbow
  acceleration_up = 3.0;
  for (int k = 151; k <= 300; ++k) tick(k, true);  // 3 s of simulated time in all
  {
    std::lock_guard<std::mutex> lock(m);
    ASSERT_GE(out.size(), 250u) << "the estimator did not publish at 100 Hz";
    const auto& last = out.back();
    EXPECT_NEAR(toSeconds(last.header().stamp()), 3.0, 1e-9);
    std::cout << "true thrust at the end: " << truth.thrust << " N\n";
    std::cout << "outputs: " << out.size() << " first_thrust_N: " << out.front().thrust()[0]
              << " final_thrust_N: " << last.thrust()[0] << " " << last.thrust()[1] << " " << last.thrust()[2] << " "
              << last.thrust()[3] << " final_thrust_std_N: " << std::sqrt(last.thrust_variance()[0]) << std::endl;
    // The estimate follows the truth all along once lit (0.6 s on). An FT
    // offset the filter cannot explain (weight seen from a wrong angle, the
    // inertial force, a bias learned during start-up) gets the FT samples
    // gated: the health check below (DEGRADED) catches it.
    double max_error = 0.0;
    double max_error_t = 0.0;
    for (const auto& e : out) {
      const double t = toSeconds(e.header().stamp());
      const auto it = truth_at.find(static_cast<int>(std::lround(t / 0.01)));
      if (t < 0.6 || it == truth_at.end()) continue;
      for (std::size_t j = 0; j < 4; ++j) {
        if (std::abs(e.thrust()[j] - it->second) <= max_error) continue;
        max_error = std::abs(e.thrust()[j] - it->second);
        max_error_t = t;
      }
    }
    std::cout << "largest thrust error from 0.6 s on: " << max_error << " N at t=" << max_error_t << " s\n";
    EXPECT_LT(max_error, 3.0) << "at t=" << max_error_t;
    for (std::size_t j = 0; j < 4; ++j) {
      EXPECT_NEAR(last.thrust()[j], truth.thrust, 3.0) << j;
      EXPECT_NEAR(last.thrust_rate()[j], truth.thrust_rate, 20.0) << j;
      EXPECT_GT(last.thrust_variance()[j], 0.0) << j;
      EXPECT_LT(last.thrust_variance()[j], 9.0) << j;
      EXPECT_TRUE(std::isfinite(last.thrust_rate_variance()[j])) << j;
      EXPECT_EQ(last.health()[j], msg::ThrustEstimate_Constants::HEALTH_OK) << j;
    }
  }
  ASSERT_TRUE(node->deactivate().accepted);
  const std::size_t at_deactivate = count();
  for (int k = 301; k <= 310; ++k) tick(k, false);
  EXPECT_EQ(count(), at_deactivate) << "an inactive estimator published";
}

TEST(ThrustEstimatorNode, BadParameterFailsConfigureNamingTheField) {
  ironflight::thrust_estimator_node::registerComponents();
  Context ctx(ironflight::testing::isolatedOptions());
  NodeOptions o;
  o.parameter_overrides["jets"] = {YAML::Node(std::vector<std::string>{"a", "b"}), "", 0};
  auto node = ComponentRegistry::instance().create("ironflight/ThrustEstimator", ctx, "thrust_estimator", o);
  node->configure();
  EXPECT_NE(node->currentState().id, LifecycleStateId::Inactive);
  EXPECT_NE(node->lastError().find("jets"), std::string::npos) << node->lastError();
}

TEST(ThrustEstimatorNode, TurbineMassesNeedOneValuePerJet) {
  ironflight::thrust_estimator_node::registerComponents();
  Context ctx(ironflight::testing::isolatedOptions());
  NodeOptions o;
  o.parameter_overrides["turbine_masses"] = {YAML::Node(std::vector<double>{2.1, 2.5}), "", 0};
  auto node = ComponentRegistry::instance().create("ironflight/ThrustEstimator", ctx, "thrust_estimator", o);
  node->configure();
  EXPECT_NE(node->currentState().id, LifecycleStateId::Inactive);
  EXPECT_NE(node->lastError().find("turbine_masses"), std::string::npos) << node->lastError();
}

TEST(ThrustEstimatorNode, LockedJointsAreWeldedAndAPatternMatchingNoneFailsConfigureNamingIt) {
  ironflight::thrust_estimator_node::registerComponents();
  Context ctx(ironflight::testing::isolatedOptions());
  NodeOptions o;
  o.parameter_overrides["locked_joints"] = {YAML::Node(std::vector<std::string>{"r_shoulder_*", "r_elbow"}), "", 0};
  auto welded = ComponentRegistry::instance().create("ironflight/ThrustEstimator", ctx, "welded", o);
  EXPECT_TRUE(welded->configure().accepted) << welded->lastError();
  EXPECT_EQ(welded->currentState().id, LifecycleStateId::Inactive);
  o.parameter_overrides["locked_joints"] = {YAML::Node(std::vector<std::string>{"l_elbow", "l_hip_*"}), "", 0};
  auto node = ComponentRegistry::instance().create("ironflight/ThrustEstimator", ctx, "thrust_estimator", o);
  node->configure();
  EXPECT_NE(node->currentState().id, LifecycleStateId::Inactive);
  EXPECT_EQ(node->lastError(), "parameter 'locked_joints': 'l_hip_*' matches no movable joint");
}
