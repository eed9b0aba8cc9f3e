// Helpers for the plant node's DDS tests: an isolated domain, polling, a
// spinning executor, the plant component, and a lockstep observer node.
#pragma once

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/context.hpp"
#include "ironflight/framework/executor.hpp"
#include "ironflight/plant_node/plant_node.hpp"
#include "ironflight/testing/dds_test_support.hpp"
#include "ironflight/testing/paths.hpp"

namespace ironflight::plant_node::testing {

using namespace ironflight::framework;

using ironflight::testing::inGraph;
using ironflight::testing::isolatedDomainId;
using ironflight::testing::isolatedOptions;
using ironflight::testing::lockstepNodeOptions;
using ironflight::testing::SpinThread;
// Plant runs need a longer default timeout than the framework's.
inline bool eventually(const std::function<bool()>& pred,
                       std::chrono::milliseconds timeout = std::chrono::milliseconds(60000)) {
  return ironflight::testing::eventually(pred, timeout);
}

inline void setParameter(NodeOptions& o, const std::string& name, const YAML::Node& value, const std::string& file = "",
                         int line = 0) {
  o.parameter_overrides[name] = ParameterSource{value, file, line};
}

// Plant options for tests: lockstep with the given participants, unpaced.
inline NodeOptions plantOptions(const std::vector<std::string>& participants) {
  NodeOptions o;
  setParameter(o, "lockstep", YAML::Node(true));
  YAML::Node list(YAML::NodeType::Sequence);
  for (const auto& p : participants) list.push_back(p);
  setParameter(o, "lockstep_participants", list);
  setParameter(o, "real_time_factor", YAML::Node(0.0));
  setParameter(o, "lockstep_timeout", YAML::Node(20.0));
  return o;
}

inline std::unique_ptr<LifecycleNode> makePlant(Context& ctx, const NodeOptions& o) {
  static bool registered = false;
  if (!registered) {
    registerComponents();
    registered = true;
  }
  return ComponentRegistry::instance().create("ironflight/Plant", ctx, "plant", o);
}

using ironflight::testing::sourceDir;

}  // namespace ironflight::plant_node::testing
