// The ThrustEstimator component on DDS: constant throttle, RPM and force-torque
// readings consistent with 100 N per jet are published by a test node while
// the test steps simulated time on /clock; the estimate settles at 100 N.
// Deactivating the node stops its output.
#include <gtest/gtest.h>
#include <unistd.h>

#include <geometry_msgs/msg/WrenchStampedPubSubTypes.h>
#include <ironflight_msgs/msg/JetCommandPubSubTypes.h>
#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <ironflight_msgs/msg/ThrustEstimatePubSubTypes.h>
#include <rosgraph_msgs/msg/ClockPubSubTypes.h>

#include <cmath>
#include <iostream>
#include <mutex>
#include <vector>

#include "ironflight/testing/dds_test_support.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/msg_conversions.hpp"
#include "ironflight/jet_model/jet_model.hpp"
#include "ironflight/thrust_estimator_node/thrust_estimator_node.hpp"

using namespace ironflight::framework;
namespace msg = ironflight_msgs::msg;
using WrenchPST = geometry_msgs::msg::WrenchStampedPubSubType;

namespace {
const std::vector<std::string> kJets{"l_arm_jet_turbine", "r_arm_jet_turbine", "chest_l_jet_turbine",
                                     "chest_r_jet_turbine"};
}  // namespace

TEST(ThrustEstimatorNode, ConstantInputsFor100NewtonsSettleAt100NewtonsAndDeactivateStopsOutput) {
  const auto model = ironflight::jet_model::loadJetModelParameters("models/ironflight-mk3/jets.yaml");
  const double kThrust = 100.0;
  const double throttle = ironflight::jet_model::steadyStateThrottle(model, kThrust);
  const double rpm = 1000.0 * ironflight::jet_model::krpmFromThrust(model, kThrust);
  const double kMass = 2.8;  // the component's default turbine_mass

  ironflight::thrust_estimator_node::registerComponents();
  Context ctx(ironflight::testing::isolatedOptions());
  NodeOptions o;
  o.use_sim_time = true;
  auto node = ComponentRegistry::instance().create("ironflight/ThrustEstimator", ctx, "thrust_estimator", o);
  Node test(ctx, "test_driver");
  auto clock = test.createPublisher<rosgraph_msgs::msg::ClockPubSubType>("/clock", QosProfile{}.reliable());
  auto telemetry = test.createPublisher<msg::JetTelemetryPubSubType>("/jets/telemetry", QosProfile{}.reliable());
  auto command = test.createPublisher<msg::JetCommandPubSubType>("/jets/command", QosProfile{}.reliable());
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
  exec.spinUntil([&] {
    bool ok = sub->matchedPublishers() == 1 && clock->matchedSubscriptions() >= 1 &&
              telemetry->matchedSubscriptions() == 1 && command->matchedSubscriptions() == 1;
    for (auto& p : ft) ok = ok && p->matchedSubscriptions() == 1;
    return ok;
  }, std::chrono::seconds(10));

  auto count = [&] { std::lock_guard<std::mutex> l(m); return out.size(); };
  auto tick = [&](int k, bool expect_output) {
    const double t = 0.01 * k;
    msg::JetCommand c;
    c.header().stamp(toTimeMsg(t));
    msg::JetTelemetry tm;
    tm.header().stamp(toTimeMsg(t));
    for (std::size_t i = 0; i < 4; ++i) {
      c.throttle()[i] = throttle;
      tm.state()[i] = msg::JetTelemetry_Constants::STATE_RUNNING;
      tm.throttle()[i] = throttle;
      tm.rpm()[i] = rpm;
    }
    command->publish(c);
    telemetry->publish(tm);
    for (auto& p : ft) {
      geometry_msgs::msg::WrenchStamped w;
      w.header().stamp(toTimeMsg(t));
      // Sensor level (no base estimate: identity), jet axis +z: thrust plus the turbine's weight.
      w.wrench().force(toVector3Msg(Eigen::Vector3d(0.0, 0.0, kThrust - kMass * 9.80665)));
      p->publish(w);
    }
    exec.spinUntil([] { return false; }, std::chrono::milliseconds(10));  // inputs first
    const std::size_t before = count();
    rosgraph_msgs::msg::Clock cl;
    cl.clock(toTimeMsg(t));
    clock->publish(cl);
    if (expect_output) exec.spinUntil([&] { return count() > before; }, std::chrono::milliseconds(300));
    else exec.spinUntil([] { return false; }, std::chrono::milliseconds(20));
  };
  for (int k = 1; k <= 300; ++k) tick(k, true);  // 3 s of simulated time
  {
    std::lock_guard<std::mutex> lock(m);
    ASSERT_GE(out.size(), 250u) << "the estimator did not publish at 100 Hz";
    const auto& last = out.back();
    EXPECT_NEAR(toSeconds(last.header().stamp()), 3.0, 1e-9);
    std::cout << "outputs: " << out.size() << " first_thrust_N: " << out.front().thrust()[0]
              << " final_thrust_N: " << last.thrust()[0] << " " << last.thrust()[1] << " " << last.thrust()[2]
              << " " << last.thrust()[3] << " final_thrust_std_N: " << std::sqrt(last.thrust_variance()[0])
              << std::endl;
    for (std::size_t j = 0; j < 4; ++j) {
      EXPECT_NEAR(last.thrust()[j], kThrust, 3.0) << j;
      EXPECT_LT(std::abs(last.thrust_rate()[j]), 20.0) << j;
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
