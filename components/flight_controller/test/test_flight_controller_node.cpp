// The FlightController component alone on DDS: bad parameters fail configure
// naming the field; once active it reports WAITING (and commands nothing)
// until estimates arrive, and it waits for every turbine to be lit before
// starting the take-off reference, and a supervisor LAND switches it to the
// landing ramp. Simulated time is stepped by the test.
// The closed loop with the plant is tests/closed_loop.
#include <gtest/gtest.h>

#include <ironflight_msgs/msg/ControllerStatusPubSubTypes.h>
#include <ironflight_msgs/msg/FlightReferencePubSubTypes.h>
#include <ironflight_msgs/msg/JetCommandPubSubTypes.h>
#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyStatusPubSubTypes.h>
#include <ironflight_msgs/msg/ThrustEstimatePubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <rosgraph_msgs/msg/ClockPubSubTypes.h>
#include <sensor_msgs/msg/JointStatePubSubTypes.h>

#include <mutex>

#include "ironflight/flight_controller_node/flight_controller_node.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/msg_conversions.hpp"
#include "ironflight/testing/dds_test_support.hpp"

using namespace ironflight::framework;
using ironflight::testing::eventually;
using ironflight::testing::isolatedOptions;
namespace msg = ironflight_msgs::msg;

namespace {

std::unique_ptr<LifecycleNode> makeController(Context& ctx, NodeOptions o) {
  static bool registered = false;
  if (!registered) ironflight::flight_controller_node::registerComponents();
  registered = true;
  o.use_sim_time = true;
  return ComponentRegistry::instance().create("ironflight/FlightController", ctx, "flight_controller", o);
}

}  // namespace

TEST(FlightControllerNode, BadParametersFailConfigureNamingTheField) {
  Context ctx(isolatedOptions("fc_bad"));
  NodeOptions o;
  o.parameter_overrides["jet_frames"] = {YAML::Load("[a, b]"), "test.yaml", 7};
  auto fc = makeController(ctx, o);
  EXPECT_NE(fc->configure().result, CallbackResult::Success);
  EXPECT_NE(fc->lastError().find("jet_frames"), std::string::npos) << fc->lastError();

  NodeOptions o2;
  o2.parameter_overrides["model"] = {YAML::Node("/no/such/robot.urdf"), "test.yaml", 8};
  Context ctx2(isolatedOptions("fc_bad2"));
  auto fc2 = makeController(ctx2, o2);
  EXPECT_NE(fc2->configure().result, CallbackResult::Success);
  EXPECT_NE(fc2->lastError().find("robot.urdf"), std::string::npos) << fc2->lastError();
}

TEST(FlightControllerNode, WaitsForEstimatesAndLitJetsThenHoldsLandsAndStopsOnTheSupervisorsDecisions) {
  Context ctx(isolatedOptions("fc"));
  auto fc = makeController(ctx, {});
  Node test(ctx, "test_driver");
  const auto q = QosProfile{}.reliable().keepLast(10);
  auto clock = test.createPublisher<rosgraph_msgs::msg::ClockPubSubType>("/clock", QosProfile::clock());
  auto base = test.createPublisher<nav_msgs::msg::OdometryPubSubType>("/estimation/base", q);
  auto thrust = test.createPublisher<msg::ThrustEstimatePubSubType>("/estimation/thrust", q);
  auto joints = test.createPublisher<sensor_msgs::msg::JointStatePubSubType>("/joint_states", q);
  std::mutex m;
  std::vector<msg::ControllerStatus> statuses;
  auto telemetry = test.createPublisher<msg::JetTelemetryPubSubType>("/jets/telemetry", q);
  auto safety = test.createPublisher<msg::SafetyStatusPubSubType>("/safety/status", q);
  std::vector<std::uint8_t> phases;
  std::vector<double> alphas;
  auto ref_sub = test.createSubscription<msg::FlightReferencePubSubType>("/flight/reference", q,
                                                                         [&](const msg::FlightReference& r) {
                                                                           std::lock_guard<std::mutex> lock(m);
                                                                           phases.push_back(r.phase());
                                                                           alphas.push_back(r.alpha());
                                                                         });
  int joint_references = 0;
  auto jref_sub = test.createSubscription<sensor_msgs::msg::JointStatePubSubType>(
      "/joint_references", q, [&](const sensor_msgs::msg::JointState&) {
        std::lock_guard<std::mutex> lock(m);
        ++joint_references;
      });
  int setpoints = 0;
  auto status_sub = test.createSubscription<msg::ControllerStatusPubSubType>("/controller/status", q,
                                                                             [&](const msg::ControllerStatus& s) {
                                                                               std::lock_guard<std::mutex> lock(m);
                                                                               statuses.push_back(s);
                                                                             });
  auto sp_sub = test.createSubscription<msg::JetCommandPubSubType>("/jets/setpoint", q, [&](const msg::JetCommand&) {
    std::lock_guard<std::mutex> lock(m);
    ++setpoints;
  });
  ASSERT_EQ(fc->configure().result, CallbackResult::Success) << fc->lastError();
  ASSERT_EQ(fc->activate().result, CallbackResult::Success) << fc->lastError();
  Executor exec;
  exec.add(*fc);
  exec.add(test);
  ASSERT_TRUE(eventually([&] {
    return clock->matchedSubscriptions() > 0 && status_sub->matchedPublishers() > 0 &&
           base->matchedSubscriptions() > 0 && joints->matchedSubscriptions() > 0;
  }));
  auto step = [&](std::int64_t ns, bool with_estimates) {
    if (with_estimates) {
      nav_msgs::msg::Odometry o;
      o.header().stamp(toTimeMsg(ns));
      o.pose().pose().position().z(0.63);
      o.pose().pose().orientation().w(1.0);
      base->publish(o);
      msg::ThrustEstimate t;
      t.header().stamp(toTimeMsg(ns));
      for (auto& v : t.thrust()) v = 11.0;
      thrust->publish(t);
      sensor_msgs::msg::JointState j;
      j.header().stamp(toTimeMsg(ns));
      for (const char* n : {"l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw", "l_elbow", "r_shoulder_pitch",
                            "r_shoulder_roll", "r_shoulder_yaw", "r_elbow"}) {
        j.name().push_back(n);
        j.position().push_back(0.15);
        j.velocity().push_back(0.0);
      }
      joints->publish(j);
    }
    rosgraph_msgs::msg::Clock c;
    c.clock(toTimeMsg(ns));
    clock->publish(c);
    ASSERT_TRUE(exec.spinUntil([&] { return fc->clock().nowNs() == ns; }, std::chrono::seconds(5)));
    for (int k = 0; k < 5; ++k) exec.spinSome();
  };
  for (int k = 1; k <= 4; ++k) step(k * 5000000LL, false);
  ASSERT_TRUE(eventually([&] {
    exec.spinSome();
    std::lock_guard<std::mutex> lock(m);
    return !statuses.empty();
  }));
  {
    std::lock_guard<std::mutex> lock(m);
    EXPECT_EQ(statuses.back().status(), msg::ControllerStatus_Constants::STATUS_WAITING);
    EXPECT_NE(statuses.back().message().find("/estimation/base"), std::string::npos) << statuses.back().message();
    statuses.clear();
  }
  // Estimates but no jet telemetry: the take-off reference does not start.
  for (int k = 5; k <= 30; ++k) step(k * 5000000LL, true);
  ASSERT_TRUE(eventually([&] {
    exec.spinSome();
    std::lock_guard<std::mutex> lock(m);
    return !statuses.empty();
  }));
  {
    std::lock_guard<std::mutex> lock(m);
    EXPECT_EQ(statuses.back().status(), msg::ControllerStatus_Constants::STATUS_WAITING);
    EXPECT_EQ(statuses.back().phase(), msg::FlightReference_Constants::PHASE_SPOOL_UP);
    EXPECT_NE(statuses.back().message().find("turbine"), std::string::npos) << statuses.back().message();
    EXPECT_EQ(setpoints, 0);
  }
  // Turbines lit: the take-off reference starts.
  ASSERT_TRUE(eventually([&] {
    return telemetry->matchedSubscriptions() > 0 && safety->matchedSubscriptions() > 0 &&
           ref_sub->matchedPublishers() > 0;
  }));
  msg::JetTelemetry lit;
  for (auto& st : lit.state()) st = msg::JetTelemetry_Constants::STATE_IDLE;
  telemetry->publish(lit);
  for (int k = 31; k <= 60; ++k) step(k * 5000000LL, true);
  ASSERT_TRUE(eventually([&] {
    exec.spinSome();
    std::lock_guard<std::mutex> lock(m);
    return !phases.empty() && phases.back() == msg::FlightReference_Constants::PHASE_TAKEOFF;
  })) << "take-off reference did not start once the jets were lit";
  // The supervisor's HOLD: the alpha ramp stops where it is.
  msg::SafetyStatus decision;
  decision.action(msg::SafetyStatus_Constants::ACTION_HOLD);
  safety->publish(decision);
  for (int k = 61; k <= 70; ++k) step(k * 5000000LL, true);
  {
    std::lock_guard<std::mutex> lock(m);
    alphas.clear();
  }
  for (int k = 71; k <= 100; ++k) step(k * 5000000LL, true);
  {
    std::lock_guard<std::mutex> lock(m);
    ASSERT_GE(alphas.size(), 20u);
    EXPECT_GT(alphas.front(), 0.0);
    EXPECT_EQ(alphas.front(), alphas.back()) << "HOLD did not stop the alpha ramp";
    EXPECT_EQ(phases.back(), msg::FlightReference_Constants::PHASE_TAKEOFF);
  }
  // The supervisor's LAND: the reference ramps back down (still on the ground).
  decision.action(msg::SafetyStatus_Constants::ACTION_LAND);
  safety->publish(decision);
  for (int k = 101; k <= 130; ++k) step(k * 5000000LL, true);
  ASSERT_TRUE(eventually([&] {
    exec.spinSome();
    std::lock_guard<std::mutex> lock(m);
    return !phases.empty() && phases.back() == msg::FlightReference_Constants::PHASE_LANDING;
  })) << "LAND from the supervisor did not switch the reference to landing";
  int setpoints_before = 0, joint_references_before = 0;
  {
    std::lock_guard<std::mutex> lock(m);
    EXPECT_GT(setpoints, 0);  // flying: setpoints for jet control every 10 Hz boundary
    EXPECT_GT(joint_references, 0);
  }
  // The supervisor's JETS_SHUTDOWN: no more commands, the mission stops.
  decision.action(msg::SafetyStatus_Constants::ACTION_JETS_SHUTDOWN);
  safety->publish(decision);
  for (int k = 131; k <= 140; ++k) step(k * 5000000LL, true);
  {
    std::lock_guard<std::mutex> lock(m);
    setpoints_before = setpoints;
    joint_references_before = joint_references;
    alphas.clear();
    statuses.clear();
  }
  for (int k = 141; k <= 180; ++k) step(k * 5000000LL, true);
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(setpoints, setpoints_before) << "throttle setpoints after the jets were shut down";
  EXPECT_EQ(joint_references, joint_references_before) << "joint references after the jets were shut down";
  ASSERT_FALSE(statuses.empty());
  EXPECT_EQ(statuses.back().status(), msg::ControllerStatus_Constants::STATUS_WAITING);
  EXPECT_NE(statuses.back().message().find("shut down"), std::string::npos) << statuses.back().message();
  ASSERT_GE(alphas.size(), 20u);
  EXPECT_EQ(alphas.front(), alphas.back()) << "the landing ramp went on after the jets were shut down";
  EXPECT_EQ(phases.back(), msg::FlightReference_Constants::PHASE_LANDING);
}
