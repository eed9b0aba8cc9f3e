// Every registered component type goes through the whole managed-node state
// machine twice, as a new user would drive it: configure, cleanup, configure
// again (parameters are declared once per node and re-read), activate,
// deactivate, cleanup, configure, activate, deactivate, shutdown. Components of
// the default mission get its parameters (launch_configs/takeoff_square.yaml),
// the others their defaults.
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
    for (const auto& [transition, expected] : steps) {
      SCOPED_TRACE("step " + std::to_string(++step) + ": " + transition);
      const auto outcome = std::string(transition) == "shutdown" ? node->shutdown() : node->trigger(transition);
      ASSERT_EQ(outcome.final_state, expected) << node->lastError();
      EXPECT_EQ(node->currentState().id, expected);
    }
  }
}
