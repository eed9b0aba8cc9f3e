// Launch configs (launch_configs/*.yaml): which components run, in which
// process, with which parameters and remappings, and the lifecycle sequence.
// The schema is in docs/launch.md; every error names the file and line.
#pragma once

#include <ctime>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "ironflight/framework/parameters.hpp"
#include "ironflight/framework/participant_security.hpp"

namespace ironflight::framework {

struct LaunchError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct ComponentConfig {
  std::string name;  // key used in processes/sequence; also the default node name
  std::string type;  // registered component type, e.g. "demo/Talker"
  std::string node_name;
  std::string name_space = "/";
  ParameterOverrides parameters;
  std::vector<std::string> remappings;
  int line = 0;
};

struct ProcessConfig {
  std::string name;
  std::string enclave;  // its participant's enclave (security.enclaves of its components, else security.enclave)
  std::string network_namespace;  // run inside `ip netns exec` (empty: this host)
  std::vector<std::string> components;
  std::vector<std::string> interfaces;  // per-process override of network.interfaces
  std::vector<std::string> peers;
  int line = 0;
};

// plugins: a shared library of out-of-tree component types (component_plugin.hpp), loaded before any component
// is created: a path (relative to the launch config's folder) or a bare name (lib<name>.so on the plugin path).
struct PluginConfig {
  std::string name;
  int line = 0;
};

struct LifecycleStep {
  std::string transition;  // configure | activate | deactivate | cleanup | shutdown
  std::vector<std::string> components;
  int line = 0;
};

// run.record: record the whole run into a rosbag2 bag (tools/bag, docs/recording.md).
struct RecordConfig {
  bool enabled = false;
  // ${name}: the launch's name; ${stamp}: start time as rosbag2 names bags (YYYY_MM_DD-HH_MM_SS).
  std::string path = "recordings/${name}_${stamp}";
  std::vector<std::string> topics;  // absolute topic names; empty: every topic
  std::string exclude;              // ECMAScript regex on topic names; empty: none
  bool include_internal = false;    // also record the framework's own topics (/lockstep/ack)
  int line = 0;
};

// security: DDS-Security for every participant of the launch (docs/security.md).
struct SecurityConfig {
  bool present = false;  // no section: the ROS_SECURITY_* environment decides, as for every CLI verb
  std::string keystore;  // `$(env NAME [DEFAULT])` substituted; relative to the working directory
  SecurityStrategy strategy = SecurityStrategy::Enforce;
  std::string enclave = "/";                    // the launcher's participant (manager, mission runner, recorder)
  std::map<std::string, std::string> enclaves;  // component -> enclave (one per process: one participant each)
  int line = 0;
};

// The record path with ${name} and ${stamp} (local time `now`) substituted.
std::string expandRecordPath(const std::string& pattern, const std::string& launch_name, std::time_t now);

struct LaunchConfig {
  std::string file;
  std::string name;
  std::string description;
  int domain_id = -1;
  std::string distro = "humble";
  std::vector<std::string> interfaces;
  std::vector<std::string> peers;
  bool shared_memory = true;
  double duration_s = 0.0;  // 0: until interrupted (or the mission ends)
  bool use_sim_time = false;
  RecordConfig record;
  SecurityConfig security;
  std::vector<PluginConfig> plugins;
  std::vector<ComponentConfig> components;
  std::vector<ProcessConfig> processes;
  std::string lifecycle_mode = "autostart";  // autostart | manual
  double transition_timeout_s = 10.0;
  std::vector<LifecycleStep> sequence;
  YAML::Node extra;  // the `mission:` group, read by the mission runner

  // The component with that key (throws LaunchError if none), and the process that runs it: every component of a parsed
  // config is in exactly one (the default process "main" without `processes:`), so nullptr means an unknown name.
  const ComponentConfig& component(const std::string& name) const;
  const ProcessConfig* processOf(const std::string& component) const;
};

// Parses and validates; throws LaunchError "file:line: message".
LaunchConfig loadLaunchConfig(const std::string& file);
// The same from text in memory; `file_label` stands for the file in errors and in LaunchConfig::file.
LaunchConfig parseLaunchConfig(const std::string& yaml_text, const std::string& file_label);

}  // namespace ironflight::framework
