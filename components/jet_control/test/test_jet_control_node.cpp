// The JetControl component on DDS: arming starts the turbines, throttle
// follows the setpoint within the slew limit, and a supervisor shutdown acts
// on the very next command. Simulated time is stepped by the test.
#include <gtest/gtest.h>
#include <unistd.h>

#include <ironflight_msgs/msg/JetCommandPubSubTypes.h>
#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyStatusPubSubTypes.h>
#include <rosgraph_msgs/msg/ClockPubSubTypes.h>

#include <mutex>
#include <thread>

#include "ironflight/testing/dds_test_support.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/msg_conversions.hpp"
#include "ironflight/jet_control_node/jet_control_node.hpp"

using namespace ironflight::framework;
namespace msg = ironflight_msgs::msg;

TEST(JetControlNode, ArmsStartsFollowsSetpointAndShutsDownWithinOneCycle) {
  ironflight::jet_control_node::registerComponents();
  Context ctx(ironflight::testing::isolatedOptions());
  NodeOptions o;
  o.use_sim_time = true;
  o.parameter_overrides["supervisor_node"] = {YAML::Node("/safety_supervisor"), "", 0};
  auto node = ComponentRegistry::instance().create("ironflight/JetControl", ctx, "jet_control", o);
  LifecycleNode supervisor(ctx, "safety_supervisor");  // its heartbeat says "active"
  ASSERT_TRUE(supervisor.configure().accepted);
  ASSERT_TRUE(supervisor.activate().accepted);

  Node test(ctx, "test_driver");
  auto clock = test.createPublisher<rosgraph_msgs::msg::ClockPubSubType>("/clock", QosProfile{}.reliable());
  auto status = test.createPublisher<msg::SafetyStatusPubSubType>("/safety/status", QosProfile{}.reliable());
  auto telemetry = test.createPublisher<msg::JetTelemetryPubSubType>("/jets/telemetry", QosProfile{}.reliable());
  auto setpoint = test.createPublisher<msg::JetCommandPubSubType>("/jets/setpoint", QosProfile{}.reliable());
  std::mutex m;
  std::vector<msg::JetCommand> commands;
  auto sub = test.createSubscription<msg::JetCommandPubSubType>("/jets/command", QosProfile{}.reliable(),
                                                                [&](const msg::JetCommand& c) {
                                                                  std::lock_guard<std::mutex> lock(m);
                                                                  commands.push_back(c);
                                                                });
  ASSERT_TRUE(node->configure().accepted);
  ASSERT_TRUE(node->activate().accepted);
  Executor exec;
  exec.add(*node);
  exec.add(supervisor);
  exec.add(test);
  // Let discovery settle and the supervisor's wall-clock heartbeat arrive.
  exec.spinUntil([&] { return sub->matchedPublishers() == 1 && clock->matchedSubscriptions() >= 1; },
                 std::chrono::seconds(10));
  exec.spinUntil([] { return false; }, std::chrono::milliseconds(400));

  auto tick = [&](double t, bool shutdown) {
    msg::SafetyStatus s;
    s.header().stamp(toTimeMsg(t));
    s.armed(true);
    s.action(shutdown ? msg::SafetyStatus_Constants::ACTION_JETS_SHUTDOWN : msg::SafetyStatus_Constants::ACTION_NONE);
    status->publish(s);
    msg::JetTelemetry tm;
    tm.header().stamp(toTimeMsg(t));
    for (int i = 0; i < 4; ++i) {
      tm.state()[i] = msg::JetTelemetry_Constants::STATE_IDLE;
      tm.rpm()[i] = 40000.0;  // lit and above idle
    }
    telemetry->publish(tm);
    msg::JetCommand sp;
    sp.header().stamp(toTimeMsg(t));
    for (int i = 0; i < 4; ++i) sp.throttle()[i] = 50.0;
    setpoint->publish(sp);
    exec.spinUntil([] { return false; }, std::chrono::milliseconds(20));  // inputs first
    rosgraph_msgs::msg::Clock c;
    c.clock(toTimeMsg(t));
    clock->publish(c);
    const std::size_t before = [&] {
      std::lock_guard<std::mutex> l(m);
      return commands.size();
    }();
    exec.spinUntil(
        [&] {
          std::lock_guard<std::mutex> l(m);
          return commands.size() > before;
        },
        std::chrono::milliseconds(500));
  };
  for (int k = 1; k <= 30; ++k) tick(0.1 * k, false);
  std::vector<msg::JetCommand> nominal;
  {
    std::lock_guard<std::mutex> lock(m);
    nominal = commands;
  }
  ASSERT_GE(nominal.size(), 20u);
  bool started = false;
  double max_throttle = 0.0;
  for (std::size_t k = 0; k < nominal.size(); ++k) {
    started |= nominal[k].turbine_command()[0] == msg::JetCommand_Constants::TURBINE_START;
    max_throttle = std::max(max_throttle, nominal[k].throttle()[0]);
    if (k > 0) {  // slew limit: 50 %/s default at 10 Hz -> 5 % per command
      EXPECT_LE(nominal[k].throttle()[0] - nominal[k - 1].throttle()[0], 5.0 + 1e-9) << k;
    }
  }
  EXPECT_TRUE(started) << "arming did not start the turbines";
  EXPECT_GT(max_throttle, 20.0);
  EXPECT_LE(max_throttle, 50.0 + 1e-9);

  tick(3.1, true);  // the supervisor orders jets shutdown
  std::lock_guard<std::mutex> lock(m);
  ASSERT_GT(commands.size(), nominal.size());
  const auto& after = commands[nominal.size()];
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(after.turbine_command()[i], msg::JetCommand_Constants::TURBINE_STOP) << i;
    EXPECT_EQ(after.throttle()[i], 0.0) << i;
  }
}
