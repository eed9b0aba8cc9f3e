// The ROS 2 parameter services of a node, driven from another participant by
// a client that speaks only rcl_interfaces (as `ros2 param` does): list, get,
// describe, types, set (accepted and each kind of refusal), atomic sets, and
// the /parameter_events a successful set publishes.
#include <gtest/gtest.h>

#include <rcl_interfaces/msg/ParameterEventPubSubTypes.h>
#include <rcl_interfaces/msg/ParameterType.h>
#include <rcl_interfaces/srv/DescribeParametersPubSubTypes.h>
#include <rcl_interfaces/srv/GetParameterTypesPubSubTypes.h>
#include <rcl_interfaces/srv/GetParametersPubSubTypes.h>
#include <rcl_interfaces/srv/ListParametersPubSubTypes.h>
#include <rcl_interfaces/srv/SetParametersAtomicallyPubSubTypes.h>
#include <rcl_interfaces/srv/SetParametersPubSubTypes.h>

#include <mutex>
#include <string>
#include <vector>

#include "ironflight/framework/lifecycle_node.hpp"
#include "ironflight/testing/dds_test_support.hpp"

using namespace ironflight::framework;
using namespace std::chrono_literals;
using ironflight::testing::SpinThread;
namespace ri = rcl_interfaces;
namespace pt = rcl_interfaces::msg::ParameterType_Constants;

namespace {

// Declares its parameters on configure; `live_gain` is read every cycle, so it may change while active.
class Tuned : public LifecycleNode {
 public:
  Tuned(Context& ctx, const NodeOptions& o) : LifecycleNode(ctx, "tuned", o) {}
  double configured_rate_hz = 0.0;

 protected:
  CallbackResult on_configure(LifecycleStateId) override {
    auto& p = parameters();
    configured_rate_hz = p.declare<double>("rate_hz", 10.0, "loop rate", ParameterRange{1.0, 1000.0});
    p.declare<long>("count", 4, "buffers", ParameterRange{1, 8});
    p.declare<std::string>("frame", "base_link", "body frame", std::nullopt, /*read_only=*/true);
    p.declare<double>("live_gain", 1.0);
    p.declare<std::vector<double>>("ukf.alpha", {0.1, 0.2});
    p.declare<std::string>("ukf.beta", "b");
    p.declare<bool>("ukf.inner.gamma", true);
    return CallbackResult::Success;
  }
  ParameterSetResult onSetParameter(const std::string& name, const YAML::Node& value) override {
    if (name == "live_gain") return {};
    return LifecycleNode::onSetParameter(name, value);
  }
};

ri::msg::Parameter doubleParameter(const std::string& name, double v) {
  ri::msg::Parameter p;
  p.name(name);
  p.value().type(pt::PARAMETER_DOUBLE);
  p.value().double_value(v);
  return p;
}
ri::msg::Parameter integerParameter(const std::string& name, std::int64_t v) {
  ri::msg::Parameter p;
  p.name(name);
  p.value().type(pt::PARAMETER_INTEGER);
  p.value().integer_value(v);
  return p;
}
ri::msg::Parameter stringParameter(const std::string& name, const std::string& v) {
  ri::msg::Parameter p;
  p.name(name);
  p.value().type(pt::PARAMETER_STRING);
  p.value().string_value(v);
  return p;
}

}  // namespace

TEST(ParameterServices, ARos2OnlyClientListsGetsDescribesAndSetsAndSeesTheEvents) {
  Context server_ctx(ironflight::testing::isolatedOptions("param_server"));
  NodeOptions o;
  o.parameter_overrides = parameterOverridesFromYaml(YAML::Load("rate_hz: 50.0\n"), "p.yaml");
  Tuned node(server_ctx, o);
  Executor server_exec;
  server_exec.add(node);
  SpinThread server_spin(server_exec);
  ASSERT_EQ(node.configure().final_state, LifecycleStateId::Inactive);
  ASSERT_EQ(node.configured_rate_hz, 50.0);

  Context tool_ctx(ironflight::testing::isolatedOptions("param_tool"));
  Node tool(tool_ctx, "tool");
  std::mutex m;
  std::vector<ri::msg::ParameterEvent> events;
  auto events_sub = tool.createSubscription<ri::msg::ParameterEventPubSubType>(
      "/parameter_events", QosProfile::parameters(), [&](const ri::msg::ParameterEvent& e) {
        std::lock_guard<std::mutex> lock(m);
        if (e.node() == "/tuned") events.push_back(e);
      });
  Executor tool_exec;
  tool_exec.add(tool);
  SpinThread tool_spin(tool_exec);

  const QosProfile qos = QosProfile::parameters();
  auto list = tool.createClient<ri::srv::ListParameters_RequestPubSubType, ri::srv::ListParameters_ResponsePubSubType>(
      "/tuned/list_parameters", qos);
  auto get = tool.createClient<ri::srv::GetParameters_RequestPubSubType, ri::srv::GetParameters_ResponsePubSubType>(
      "/tuned/get_parameters", qos);
  auto describe =
      tool.createClient<ri::srv::DescribeParameters_RequestPubSubType, ri::srv::DescribeParameters_ResponsePubSubType>(
          "/tuned/describe_parameters", qos);
  auto types =
      tool.createClient<ri::srv::GetParameterTypes_RequestPubSubType, ri::srv::GetParameterTypes_ResponsePubSubType>(
          "/tuned/get_parameter_types", qos);
  auto set = tool.createClient<ri::srv::SetParameters_RequestPubSubType, ri::srv::SetParameters_ResponsePubSubType>(
      "/tuned/set_parameters", qos);
  auto atomic =
      tool.createClient<ri::srv::SetParametersAtomically_RequestPubSubType,
                        ri::srv::SetParametersAtomically_ResponsePubSubType>("/tuned/set_parameters_atomically", qos);
  ASSERT_TRUE(list->waitForService(10s));
  ASSERT_TRUE(get->waitForService(10s));
  ASSERT_TRUE(describe->waitForService(10s));
  ASSERT_TRUE(types->waitForService(10s));
  ASSERT_TRUE(set->waitForService(10s));
  ASSERT_TRUE(atomic->waitForService(10s));
  // The publisher is matched before anything is set (volatile: an earlier event would be lost).
  ASSERT_TRUE(ironflight::testing::eventually([&] { return events_sub->matchedPublishers() > 0; }));

  // list: every name, recursively; by prefix and depth as rclcpp counts it.
  auto listed = [&](std::vector<std::string> prefixes, std::uint64_t depth) {
    ri::srv::ListParameters_Request req;
    req.prefixes(prefixes);
    req.depth(depth);
    auto r = list->call(req, 5s);
    EXPECT_TRUE(r.has_value());
    return r ? r->result() : ri::msg::ListParametersResult{};
  };
  auto all = listed({}, 0);
  EXPECT_EQ(all.names(), (std::vector<std::string>{"count", "frame", "live_gain", "rate_hz", "ukf.alpha", "ukf.beta",
                                                   "ukf.inner.gamma"}));
  EXPECT_EQ(all.prefixes(), (std::vector<std::string>{"ukf", "ukf.inner"}));
  EXPECT_EQ(listed({}, 1).names(), (std::vector<std::string>{"count", "frame", "live_gain", "rate_hz"}));
  auto ukf = listed({"ukf"}, 2);
  EXPECT_EQ(ukf.names(), (std::vector<std::string>{"ukf.alpha", "ukf.beta"}));
  EXPECT_EQ(ukf.prefixes(), (std::vector<std::string>{"ukf"}));
  EXPECT_EQ(listed({"ukf"}, 0).names(), (std::vector<std::string>{"ukf.alpha", "ukf.beta", "ukf.inner.gamma"}));

  // get: the override, typed; an undeclared name empties the answer (as rclcpp).
  ri::srv::GetParameters_Request greq;
  greq.names({"rate_hz", "frame", "ukf.alpha", "ukf.inner.gamma", "count"});
  auto values = get->call(greq, 5s);
  ASSERT_TRUE(values.has_value());
  ASSERT_EQ(values->values().size(), 5u);
  EXPECT_EQ(values->values()[0].type(), pt::PARAMETER_DOUBLE);
  EXPECT_EQ(values->values()[0].double_value(), 50.0);
  EXPECT_EQ(values->values()[1].type(), pt::PARAMETER_STRING);
  EXPECT_EQ(values->values()[1].string_value(), "base_link");
  EXPECT_EQ(values->values()[2].type(), pt::PARAMETER_DOUBLE_ARRAY);
  EXPECT_EQ(values->values()[2].double_array_value(), (std::vector<double>{0.1, 0.2}));
  EXPECT_EQ(values->values()[3].type(), pt::PARAMETER_BOOL);
  EXPECT_TRUE(values->values()[3].bool_value());
  EXPECT_EQ(values->values()[4].type(), pt::PARAMETER_INTEGER);
  EXPECT_EQ(values->values()[4].integer_value(), 4);
  greq.names({"rate_hz", "nope"});
  values = get->call(greq, 5s);
  ASSERT_TRUE(values.has_value());
  EXPECT_TRUE(values->values().empty());

  // describe: type, description, range, read-only.
  ri::srv::DescribeParameters_Request dreq;
  dreq.names({"rate_hz", "count", "frame"});
  auto descriptors = describe->call(dreq, 5s);
  ASSERT_TRUE(descriptors.has_value());
  ASSERT_EQ(descriptors->descriptors().size(), 3u);
  const auto& rate = descriptors->descriptors()[0];
  EXPECT_EQ(rate.name(), "rate_hz");
  EXPECT_EQ(rate.type(), pt::PARAMETER_DOUBLE);
  EXPECT_EQ(rate.description(), "loop rate");
  EXPECT_FALSE(rate.read_only());
  ASSERT_EQ(rate.floating_point_range().size(), 1u);
  EXPECT_EQ(rate.floating_point_range()[0].from_value(), 1.0);
  EXPECT_EQ(rate.floating_point_range()[0].to_value(), 1000.0);
  EXPECT_TRUE(rate.integer_range().empty());
  const auto& count = descriptors->descriptors()[1];
  EXPECT_EQ(count.type(), pt::PARAMETER_INTEGER);
  ASSERT_EQ(count.integer_range().size(), 1u);
  EXPECT_EQ(count.integer_range()[0].from_value(), 1);
  EXPECT_EQ(count.integer_range()[0].to_value(), 8);
  EXPECT_TRUE(descriptors->descriptors()[2].read_only());

  // types: PARAMETER_NOT_SET for a name never declared.
  ri::srv::GetParameterTypes_Request treq;
  treq.names({"rate_hz", "count", "nope", "ukf.beta"});
  auto t = types->call(treq, 5s);
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->types(), (std::vector<std::uint8_t>{pt::PARAMETER_DOUBLE, pt::PARAMETER_INTEGER, pt::PARAMETER_NOT_SET,
                                                   pt::PARAMETER_STRING}));

  // set: each parameter on its own, one result each.
  ri::srv::SetParameters_Request sreq;
  sreq.parameters({doubleParameter("rate_hz", 20.0), integerParameter("rate_hz", 30), integerParameter("count", 9),
                   stringParameter("frame", "odom"), doubleParameter("nope", 1.0)});
  auto results = set->call(sreq, 5s);
  ASSERT_TRUE(results.has_value());
  ASSERT_EQ(results->results().size(), 5u);
  EXPECT_TRUE(results->results()[0].successful());
  EXPECT_FALSE(results->results()[1].successful());
  EXPECT_EQ(results->results()[1].reason(),
            "Wrong parameter type, parameter {rate_hz} is of type {double}, setting it to {integer} is not allowed.");
  EXPECT_FALSE(results->results()[2].successful());
  EXPECT_EQ(results->results()[2].reason(), "Parameter {count} doesn't comply with integer range.");
  EXPECT_FALSE(results->results()[3].successful());
  EXPECT_EQ(results->results()[3].reason(), "parameter 'frame' cannot be set because it is read-only");
  EXPECT_FALSE(results->results()[4].successful());
  EXPECT_EQ(results->results()[4].reason(), "parameter 'nope' cannot be set because it was not declared");
  EXPECT_EQ(node.parameters().get<double>("rate_hz"), 20.0);
  EXPECT_EQ(node.parameters().get<long>("count"), 4);

  // The accepted one is announced: node, changed_parameters with its new value.
  ASSERT_TRUE(ironflight::testing::eventually([&] {
    std::lock_guard<std::mutex> lock(m);
    return !events.empty();
  }));
  {
    std::lock_guard<std::mutex> lock(m);
    ASSERT_EQ(events.size(), 1u);
    EXPECT_TRUE(events[0].new_parameters().empty());
    EXPECT_TRUE(events[0].deleted_parameters().empty());
    ASSERT_EQ(events[0].changed_parameters().size(), 1u);
    EXPECT_EQ(events[0].changed_parameters()[0].name(), "rate_hz");
    EXPECT_EQ(events[0].changed_parameters()[0].value().type(), pt::PARAMETER_DOUBLE);
    EXPECT_EQ(events[0].changed_parameters()[0].value().double_value(), 20.0);
  }

  // Atomically: all or none.
  ri::srv::SetParametersAtomically_Request areq;
  areq.parameters({doubleParameter("rate_hz", 40.0), integerParameter("count", 9)});
  auto atomic_result = atomic->call(areq, 5s);
  ASSERT_TRUE(atomic_result.has_value());
  EXPECT_FALSE(atomic_result->result().successful());
  EXPECT_EQ(atomic_result->result().reason(), "Parameter {count} doesn't comply with integer range.");
  EXPECT_EQ(node.parameters().get<double>("rate_hz"), 20.0);
  areq.parameters({doubleParameter("rate_hz", 40.0), integerParameter("count", 5)});
  atomic_result = atomic->call(areq, 5s);
  ASSERT_TRUE(atomic_result.has_value());
  EXPECT_TRUE(atomic_result->result().successful()) << atomic_result->result().reason();
  EXPECT_EQ(node.parameters().get<double>("rate_hz"), 40.0);
  EXPECT_EQ(node.parameters().get<long>("count"), 5);
  ASSERT_TRUE(ironflight::testing::eventually([&] {
    std::lock_guard<std::mutex> lock(m);
    return events.size() >= 2;
  }));
  {
    std::lock_guard<std::mutex> lock(m);
    ASSERT_EQ(events[1].changed_parameters().size(), 2u);
    EXPECT_EQ(events[1].changed_parameters()[0].name(), "rate_hz");
    EXPECT_EQ(events[1].changed_parameters()[1].name(), "count");
    EXPECT_EQ(events[1].changed_parameters()[1].value().integer_value(), 5);
  }

  // Active: the lifecycle node refuses what is read on configure, the component accepts what it reads live.
  ASSERT_EQ(node.activate().final_state, LifecycleStateId::Active);
  sreq.parameters({doubleParameter("rate_hz", 30.0), doubleParameter("live_gain", 2.0)});
  results = set->call(sreq, 5s);
  ASSERT_TRUE(results.has_value());
  ASSERT_EQ(results->results().size(), 2u);
  EXPECT_FALSE(results->results()[0].successful());
  EXPECT_EQ(results->results()[0].reason(), "read on configure: deactivate and clean up, or set it before configure");
  EXPECT_TRUE(results->results()[1].successful());
  EXPECT_EQ(node.parameters().get<double>("rate_hz"), 40.0);
  EXPECT_EQ(node.parameters().get<double>("live_gain"), 2.0);

  // The value set is what the next configure reads.
  ASSERT_EQ(node.deactivate().final_state, LifecycleStateId::Inactive);
  ASSERT_EQ(node.cleanup().final_state, LifecycleStateId::Unconfigured);
  ASSERT_EQ(node.configure().final_state, LifecycleStateId::Inactive) << node.lastError();
  EXPECT_EQ(node.configured_rate_hz, 40.0);
  // The event of the last set travels to the tool's reader on its own: wait for it, as for the others.
  EXPECT_TRUE(ironflight::testing::eventually([&] {
    std::lock_guard<std::mutex> lock(m);
    return events.size() >= 3;
  }));
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(events.size(), 3u);  // the two sets, and live_gain
}
