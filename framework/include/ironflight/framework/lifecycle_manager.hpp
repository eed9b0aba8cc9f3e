// LifecycleManager, in the spirit of nav2_lifecycle_manager: drives a list of
// managed nodes through their transitions over the standard lifecycle_msgs
// services (so it works on nodes in any process, ours or rclcpp's), in order,
// with a timeout per transition, and reports which node failed and why.
// It also watches the /heartbeat topic that every LifecycleNode publishes,
// to notice a node that died (a bond), and beats there itself for the
// operator (every 100 ms of wall time and, on simulated time, of simulated
// time, as its node's name): the safety supervisor's operator_heartbeat rule
// watches the link to the control room.
#pragma once

#include <ironflight_msgs/msg/HeartbeatPubSubTypes.h>

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "ironflight/framework/node.hpp"

namespace ironflight::framework {

struct TransitionResult {
  bool ok = false;
  std::string node;        // fully qualified
  std::string transition;  // label
  std::string message;     // why it failed
};

class LifecycleManager {
 public:
  // Subscribes to /heartbeat and beats there as `node` (spin it on an executor for both); transition_timeout bounds
  // each service wait and each call. The calls below block for up to that; make them from one thread (no lock).
  LifecycleManager(Node& node, std::chrono::milliseconds transition_timeout);
  ~LifecycleManager();

  // One transition of one node (label as ros2 lifecycle set takes it).
  TransitionResult transition(const std::string& fq_node, const std::string& label);
  // Runs every (transition, nodes) step in order; stops at the first failure.
  TransitionResult run(const std::vector<std::pair<std::string, std::vector<std::string>>>& steps);
  // Brings nodes down in reverse order: deactivate, cleanup, shutdown as needed.
  TransitionResult bringDown(const std::vector<std::string>& fq_nodes);
  // Current state id, or nullopt when the node does not answer.
  std::optional<std::uint8_t> state(const std::string& fq_node);

  // Seconds since the node's last heartbeat (nullopt: never heard).
  std::optional<double> heartbeatAge(const std::string& fq_node) const;
  // Nodes among `fq_nodes` whose heartbeat is older than `timeout`.
  std::vector<std::string> silentNodes(const std::vector<std::string>& fq_nodes, double timeout_s) const;

 private:
  struct Clients;
  Clients& clientsFor(const std::string& fq_node);

  Node& node_;
  std::chrono::milliseconds timeout_;
  std::map<std::string, std::unique_ptr<Clients>> clients_;
  mutable std::mutex heartbeat_mutex_;
  std::map<std::string, std::chrono::steady_clock::time_point> last_heartbeat_;
  std::shared_ptr<SubscriptionBase> heartbeat_sub_;
  std::shared_ptr<Publisher<ironflight_msgs::msg::HeartbeatPubSubType>> operator_heartbeat_pub_;
  std::shared_ptr<Timer> operator_heartbeat_timer_, operator_sim_heartbeat_timer_;
  std::mutex operator_heartbeat_mutex_;  // the two timers may run on two executor threads
  std::uint64_t operator_heartbeat_sequence_ = 0;
};

}  // namespace ironflight::framework
