#include "launch_policy.hpp"

#include <algorithm>
#include <chrono>
#include <set>
#include <thread>

#include "components.hpp"
#include "ironflight/framework/component_plugin.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/lifecycle_node.hpp"
#include "ironflight/framework/names.hpp"
#include "ironflight/mission/mission_runner.hpp"

namespace ironflight::cli {

namespace {

using framework::ComponentConfig;
using framework::Context;
using framework::ContextOptions;
using framework::LaunchConfig;
using framework::LaunchError;

const char* const kLifecycleServices[] = {"change_state", "get_state", "get_available_states",
                                          "get_available_transitions", "get_transition_graph"};

void addUnique(std::vector<std::string>& list, const std::string& name) {
  if (std::find(list.begin(), list.end(), name) == list.end()) list.push_back(name);
}

// What one node does, from its DDS endpoints: rt/ writers publish, rt/ readers subscribe, an rq/ reader serves,
// an rq/ writer calls (the rr/ endpoints are their other halves; ros_discovery_info is the permissions' own).
security::Rules rulesOf(const std::vector<framework::EndpointInfo>& endpoints) {
  security::Rules r;
  for (const auto& e : endpoints) {
    std::string ros;
    bool is_service = false;
    if (!framework::rosTopicFromDds(e.dds_topic, &ros, &is_service)) continue;
    if (!is_service) addUnique(e.is_reader ? r.subscribe : r.publish, ros);
    else if (e.dds_topic.rfind("rq/", 0) == 0) addUnique(e.is_reader ? r.reply : r.request, ros);
  }
  return r;
}

// Endpoints appear through discovery callbacks: read until two looks 200 ms apart agree.
std::vector<framework::EndpointInfo> settledEndpoints(const Context& ctx, const std::string& ns,
                                                      const std::string& name) {
  auto key = [](const std::vector<framework::EndpointInfo>& v) {
    std::set<std::pair<std::string, bool>> k;
    for (const auto& e : v) k.insert({e.dds_topic, e.is_reader});
    return k;
  };
  auto last = ctx.localEndpoints(ns, name);
  for (int i = 0; i < 50; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    auto now = ctx.localEndpoints(ns, name);
    if (key(now) == key(last) && !now.empty()) return now;
    last = std::move(now);
  }
  return last;
}

// The component configured as the launch configures it (every endpoint exists once configured; activating would
// start the plant's simulated time), its rules read, then shut down.
security::Rules componentRules(Context& ctx, const LaunchConfig& c, const ComponentConfig& cc) {
  framework::NodeOptions o;
  o.name_space = cc.name_space;
  o.remappings = cc.remappings;
  o.parameter_overrides = cc.parameters;
  const std::string where = c.file + ":" + std::to_string(cc.line) + ": component '" + cc.name + "': ";
  std::unique_ptr<framework::LifecycleNode> node;
  try {
    node = framework::ComponentRegistry::instance().create(cc.type, ctx, cc.node_name, o);
  } catch (const std::exception& e) {
    throw LaunchError(where + e.what());
  }
  if (node->configure().final_state != framework::LifecycleStateId::Inactive)
    throw LaunchError(where + "configure failed: " + node->lastError());
  security::Rules rules = rulesOf(settledEndpoints(ctx, node->nameSpace(), node->name()));
  node->shutdown();
  return rules;
}

}  // namespace

security::Policy launchPolicy(const LaunchConfig& c) {
  registerAllComponents();
  framework::loadLaunchPlugins(c);
  ContextOptions scratch = ContextOptions::fromEnvironment();
  scratch.security = {};  // the keystore may not exist yet: the scratch graph is never secured, and hidden
  scratch.hidden = true;
  scratch.participant_name = c.name + "/generate_policy";
  Context ctx(scratch);

  security::Policy policy;
  std::vector<std::string> published, services;  // every component's, for the launcher, operator and observer
  std::vector<std::string> lifecycle_services, transition_events;
  for (const auto& p : c.processes) {
    security::Enclave& enclave = policy.enclave(p.enclave);
    for (const auto& name : p.components) {
      const ComponentConfig& cc = c.component(name);
      security::Profile& profile = enclave.profile(cc.name_space, cc.node_name);
      profile.allow = componentRules(ctx, c, cc);
      for (const auto& t : profile.allow.publish) addUnique(published, t);
      for (const auto& s : profile.allow.reply) addUnique(services, s);
      const std::string fq = framework::fullyQualifiedNodeName(cc.name_space, cc.node_name);
      for (const char* s : kLifecycleServices) addUnique(lifecycle_services, fq + "/" + s);
      addUnique(transition_events, fq + "/transition_event");
    }
  }

  const bool in_process = c.processes.size() == 1 && c.processes[0].network_namespace.empty();
  security::Enclave& launcher = policy.enclave(in_process ? c.processes[0].enclave : c.security.enclave);
  security::Profile& manager = launcher.profile("/", "_lifecycle_manager");
  // Its heartbeat, the lifecycle nodes' beats and events; and the emergency stop that ends a launch without a
  // mission (mission::shutDownJets: /safety/command, then /jets/telemetry until the turbines are off).
  manager.allow.publish = {"/heartbeat", "/safety/command"};
  manager.allow.subscribe = transition_events;
  for (const char* t : {"/heartbeat", "/jets/telemetry"}) manager.allow.subscribe.push_back(t);
  manager.allow.request = lifecycle_services;
  security::Profile& runner = launcher.profile("/", mission::kMissionRunnerNode.substr(1));
  runner.allow.subscribe = published;
  runner.allow.publish = {"/faults/inject", "/lockstep/ack", "/safety/command"};
  runner.allow.request = services;
  // The recorder has a participant of its own, in security.enclave.
  security::Profile& recorder = policy.enclave(c.security.enclave).profile("/", "_ironflight_recorder");
  recorder.allow.subscribe = published;

  // A stock ROS 2 tool's node also publishes /parameter_events and /rosout (rclpy creates both), nothing else.
  const std::vector<std::string> tool_node = {"/parameter_events", "/rosout"};
  security::Profile& op = policy.enclave(kOperatorEnclave).profile("/", "operator");
  op.allow.publish = tool_node;
  op.allow.publish.push_back("/safety/command");
  op.allow.request = lifecycle_services;
  op.allow.subscribe = transition_events;
  for (const char* t : {"/heartbeat", "/safety/events", "/safety/status"}) op.allow.subscribe.push_back(t);
  security::Profile& observer = policy.enclave(kObserverEnclave).profile("/", "observer");
  observer.allow.subscribe = published;
  observer.allow.publish = tool_node;
  // Every list sorted once, here.
  for (auto& e : policy.enclaves)
    for (auto& pr : e.profiles)
      for (auto* list : {&pr.allow.publish, &pr.allow.subscribe, &pr.allow.reply, &pr.allow.request})
        std::sort(list->begin(), list->end());
  return policy;
}

}  // namespace ironflight::cli
