// The least-privilege SROS2 policy of a launch config (`ironflight security
// generate_policy`): what each participant of the launch may do, read off the
// endpoints its components really create.
//
// - One enclave per process of the launch (a process is one participant):
//   its components' profiles, each allowed exactly the topics it publishes and
//   subscribes and the services it serves or calls once configured and active
//   (brought up in a hidden scratch context, as the launch configures them).
// - The launcher's enclave (security.enclave; the process's own for a
//   one-process launch) adds its nodes: /_lifecycle_manager (the lifecycle
//   services of every component, /heartbeat, the transition events, and the
//   emergency stop ending a launch: /safety/command, /jets/telemetry) and the
//   mission runner (every topic the components publish; /safety/command,
//   /faults/inject, /lockstep/ack; every component service); security.enclave
//   the recorder (a participant of its own: every topic the components publish).
// - /operator: calls every component's lifecycle services, publishes
//   /safety/command, reads the supervisor's status and events, the
//   heartbeats and the transition events (`ros2 lifecycle set` from a secured shell).
// - /observer: reads every topic the components publish, nothing else.
// Both may also publish what a stock ROS 2 tool's node publishes by itself
// (/parameter_events, /rosout). The components' parameter services and
// /parameter_events come with their endpoints; the tools' and the launcher's
// own nodes serve none (NodeOptions::start_parameter_services).
#pragma once

#include <string>

#include "ironflight/framework/launch_config.hpp"
#include "ironflight/security/policy.hpp"

namespace ironflight::cli {

inline const std::string kOperatorEnclave = "/operator";
inline const std::string kObserverEnclave = "/observer";

// The policy above. Throws LaunchError when a component cannot be configured.
security::Policy launchPolicy(const framework::LaunchConfig& config);

}  // namespace ironflight::cli
