#include "ironflight/framework/lifecycle_manager.hpp"

#include <ironflight_msgs/msg/HeartbeatPubSubTypes.h>
#include <lifecycle_msgs/srv/ChangeStatePubSubTypes.h>
#include <lifecycle_msgs/srv/GetAvailableTransitionsPubSubTypes.h>
#include <lifecycle_msgs/srv/GetStatePubSubTypes.h>

#include <algorithm>

#include "ironflight/framework/lifecycle_state_machine.hpp"

namespace ironflight::framework {

namespace lm = lifecycle_msgs;

struct LifecycleManager::Clients {
  std::shared_ptr<Client<lm::srv::ChangeState_RequestPubSubType, lm::srv::ChangeState_ResponsePubSubType>> change;
  std::shared_ptr<Client<lm::srv::GetState_RequestPubSubType, lm::srv::GetState_ResponsePubSubType>> get;
  std::shared_ptr<
      Client<lm::srv::GetAvailableTransitions_RequestPubSubType, lm::srv::GetAvailableTransitions_ResponsePubSubType>>
      available;
};

LifecycleManager::LifecycleManager(Node& node, std::chrono::milliseconds timeout) : node_(node), timeout_(timeout) {
  heartbeat_sub_ = node_.createSubscription<ironflight_msgs::msg::HeartbeatPubSubType>(
      "/heartbeat", QosProfile::defaults().bestEffort(), [this](const ironflight_msgs::msg::Heartbeat& h) {
        std::lock_guard<std::mutex> lock(heartbeat_mutex_);
        last_heartbeat_[h.node_name()] = std::chrono::steady_clock::now();
      });
  // The operator's heartbeat, as lifecycle nodes beat: on the wall clock every
  // 100 ms, so the robot's supervisor knows the control room is there, and on
  // simulated time also every 100 ms of it (the supervisor's operator_heartbeat
  // rule counts simulated seconds: the wall beats alone would come 2 s of it
  // apart at 20 times real time).
  operator_heartbeat_pub_ = node_.createPublisher<ironflight_msgs::msg::HeartbeatPubSubType>(
      "/heartbeat", QosProfile::defaults().bestEffort());
  auto beat = [this] {
    ironflight_msgs::msg::Heartbeat h;
    const std::int64_t now = node_.clock().nowNs();
    h.header().stamp().sec(static_cast<std::int32_t>(now / 1000000000));
    h.header().stamp().nanosec(static_cast<std::uint32_t>(now % 1000000000));
    h.node_name(node_.fullyQualifiedName());
    h.lifecycle_state_id(0);  // not a lifecycle node: PRIMARY_STATE_UNKNOWN
    std::lock_guard<std::mutex> lock(operator_heartbeat_mutex_);
    h.sequence_number(++operator_heartbeat_sequence_);
    operator_heartbeat_pub_->publish(h);
  };
  operator_heartbeat_timer_ = node_.createWallTimer(std::chrono::milliseconds(100), beat);
  if (node_.clock().isSimulated())
    operator_sim_heartbeat_timer_ = node_.createTimer(std::chrono::milliseconds(100), beat);
}

LifecycleManager::~LifecycleManager() = default;

LifecycleManager::Clients& LifecycleManager::clientsFor(const std::string& fq) {
  auto& c = clients_[fq];
  if (!c) {
    c = std::make_unique<Clients>();
    c->change = node_.createClient<lm::srv::ChangeState_RequestPubSubType, lm::srv::ChangeState_ResponsePubSubType>(
        fq + "/change_state");
    c->get = node_.createClient<lm::srv::GetState_RequestPubSubType, lm::srv::GetState_ResponsePubSubType>(
        fq + "/get_state");
    c->available =
        node_.createClient<lm::srv::GetAvailableTransitions_RequestPubSubType,
                           lm::srv::GetAvailableTransitions_ResponsePubSubType>(fq + "/get_available_transitions");
  }
  return *c;
}

std::optional<std::uint8_t> LifecycleManager::state(const std::string& fq) {
  auto& c = clientsFor(fq);
  if (!c.get->waitForService(timeout_)) return std::nullopt;
  auto r = c.get->call(lm::srv::GetState_Request{}, timeout_);
  if (!r) return std::nullopt;
  return r->current_state().id();
}

TransitionResult LifecycleManager::transition(const std::string& fq, const std::string& label) {
  TransitionResult res{false, fq, label, ""};
  auto& c = clientsFor(fq);
  if (!c.change->waitForService(timeout_) || !c.available->waitForService(timeout_)) {
    res.message = "its lifecycle services did not appear within " + std::to_string(timeout_.count()) + " ms";
    return res;
  }
  auto avail = c.available->call(lm::srv::GetAvailableTransitions_Request{}, timeout_);
  if (!avail) {
    res.message = "get_available_transitions timed out";
    return res;
  }
  const lm::msg::TransitionDescription* match = nullptr;
  for (const auto& t : avail->available_transitions())
    if (t.transition().label() == label) match = &t;
  if (!match) {
    const auto s = state(fq);
    res.message = "'" + label + "' is not available in state '" +
                  (s ? stateLabel(static_cast<LifecycleStateId>(*s)) : "unknown") + "'";
    return res;
  }
  lm::srv::ChangeState_Request req;
  req.transition().id(match->transition().id());
  auto r = c.change->call(req, timeout_);
  if (!r) {
    res.message = "change_state did not answer within " + std::to_string(timeout_.count()) + " ms";
    return res;
  }
  if (!r->success()) {
    const auto s = state(fq);
    res.message = "the node refused it and is now '" +
                  std::string(s ? stateLabel(static_cast<LifecycleStateId>(*s)) : "unknown") +
                  "' (see the node's log for the reason)";
    return res;
  }
  res.ok = true;
  return res;
}

TransitionResult LifecycleManager::run(const std::vector<std::pair<std::string, std::vector<std::string>>>& steps) {
  for (const auto& [label, nodes] : steps) {
    for (const auto& n : nodes) {
      auto r = transition(n, label);
      if (!r.ok) return r;
    }
  }
  return {true, "", "", ""};
}

TransitionResult LifecycleManager::bringDown(const std::vector<std::string>& fq_nodes) {
  TransitionResult first_failure{true, "", "", ""};
  for (auto it = fq_nodes.rbegin(); it != fq_nodes.rend(); ++it) {
    auto s = state(*it);
    if (!s) continue;  // gone already
    if (*s == 3) {
      auto r = transition(*it, "deactivate");
      if (!r.ok && first_failure.ok) first_failure = r;
    }
    s = state(*it);
    if (s && *s != 4) {
      auto r = transition(*it, "shutdown");
      if (!r.ok && first_failure.ok) first_failure = r;
    }
  }
  return first_failure;
}

std::optional<double> LifecycleManager::heartbeatAge(const std::string& fq) const {
  std::lock_guard<std::mutex> lock(heartbeat_mutex_);
  auto it = last_heartbeat_.find(fq);
  if (it == last_heartbeat_.end()) return std::nullopt;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second).count();
}

std::vector<std::string> LifecycleManager::silentNodes(const std::vector<std::string>& fq_nodes,
                                                       double timeout_s) const {
  std::vector<std::string> out;
  for (const auto& n : fq_nodes) {
    const auto age = heartbeatAge(n);
    if (!age || *age > timeout_s) out.push_back(n);
  }
  return out;
}

}  // namespace ironflight::framework
