// Every registered component type goes through the whole managed-node state
// machine twice, as a new user would drive it: configure, cleanup, configure
// again (parameters are declared once per node and re-read), activate,
// deactivate, cleanup, configure, activate, deactivate, shutdown. Components of
// the default mission get its parameters (launch_configs/takeoff_square.yaml),
// the others their defaults. After every configure the node has the same
// subscriptions and services as after the first (cleanup released what
// configure created), and a node shuts down from each primary state.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "../components.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/launch_config.hpp"
#include "ironflight/framework/lifecycle_node.hpp"
#include "ironflight/testing/dds_test_support.hpp"
#include "ironflight/testing/paths.hpp"

using namespace ironflight;
using framework::LifecycleStateId;

namespace {
// The node's subscriptions and services (timers of an earlier configure may linger cancelled: not counted).
std::size_t endpointCount(framework::Node& node) {
  std::size_t n = 0;
  for (const auto& e : *node.executables())
    if (dynamic_cast<framework::SubscriptionBase*>(e.get()) || dynamic_cast<framework::ServiceBase*>(e.get())) ++n;
  return n;
}
}  // namespace

TEST(ComponentLifecycle, EveryComponentTypeCyclesThroughTheWholeStateMachineTwice) {
  cli::registerAllComponents();
  const auto config =
      framework::loadLaunchConfig(ironflight::testing::sourceDir() + "/launch_configs/takeoff_square.yaml");
  std::map<std::string, framework::ParameterOverrides> mission_parameters;
  for (const auto& cc : config.components) mission_parameters.emplace(cc.type, cc.parameters);

  const auto types = framework::ComponentRegistry::instance().types();
  ASSERT_FALSE(types.empty());
  for (const auto& [type, description] : types) {
    SCOPED_TRACE(type);
    framework::NodeOptions o;
    auto it = mission_parameters.find(type);
    if (it != mission_parameters.end()) o.parameter_overrides = it->second;
    std::string name = "cycle_";
    for (char c : type) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    framework::Context ctx(ironflight::testing::isolatedOptions(name));
    auto node = framework::ComponentRegistry::instance().create(type, ctx, name, o);
    const std::pair<const char*, LifecycleStateId> steps[] = {
        {"configure", LifecycleStateId::Inactive},  {"cleanup", LifecycleStateId::Unconfigured},
        {"configure", LifecycleStateId::Inactive},  {"activate", LifecycleStateId::Active},
        {"deactivate", LifecycleStateId::Inactive}, {"cleanup", LifecycleStateId::Unconfigured},
        {"configure", LifecycleStateId::Inactive},  {"activate", LifecycleStateId::Active},
        {"deactivate", LifecycleStateId::Inactive}, {"shutdown", LifecycleStateId::Finalized},
    };
    int step = 0;
    std::size_t configured_endpoints = 0;
    for (const auto& [transition, expected] : steps) {
      SCOPED_TRACE("step " + std::to_string(++step) + ": " + transition);
      const auto outcome = std::string(transition) == "shutdown" ? node->shutdown() : node->trigger(transition);
      ASSERT_EQ(outcome.final_state, expected) << node->lastError();
      EXPECT_EQ(node->currentState().id, expected);
      if (std::string(transition) == "configure") {
        if (configured_endpoints == 0) configured_endpoints = endpointCount(*node);
        EXPECT_EQ(endpointCount(*node), configured_endpoints) << "endpoints of an earlier configure are still there";
      }
    }
  }
}

TEST(ComponentLifecycle, EveryComponentTypeShutsDownFromUnconfiguredAndFromActive) {
  cli::registerAllComponents();
  const auto config =
      framework::loadLaunchConfig(ironflight::testing::sourceDir() + "/launch_configs/takeoff_square.yaml");
  std::map<std::string, framework::ParameterOverrides> mission_parameters;
  for (const auto& cc : config.components) mission_parameters.emplace(cc.type, cc.parameters);
  for (const auto& [type, description] : framework::ComponentRegistry::instance().types()) {
    SCOPED_TRACE(type);
    framework::NodeOptions o;
    auto it = mission_parameters.find(type);
    if (it != mission_parameters.end()) o.parameter_overrides = it->second;
    std::string name = "down_";
    for (char c : type) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    framework::Context ctx(ironflight::testing::isolatedOptions(name));
    {
      auto node = framework::ComponentRegistry::instance().create(type, ctx, name, o);
      EXPECT_EQ(node->shutdown().final_state, LifecycleStateId::Finalized) << node->lastError();
    }
    auto node = framework::ComponentRegistry::instance().create(type, ctx, name, o);
    ASSERT_EQ(node->configure().final_state, LifecycleStateId::Inactive) << node->lastError();
    ASSERT_EQ(node->activate().final_state, LifecycleStateId::Active) << node->lastError();
    EXPECT_EQ(node->shutdown().final_state, LifecycleStateId::Finalized) << node->lastError();
  }
}
