// LifecycleRemote: drives a lifecycle node of another process (or host)
// through its ROS 2 services, the way `ros2 lifecycle get/set` does:
//   <node>/get_state     lifecycle_msgs/srv/GetState
//   <node>/change_state  lifecycle_msgs/srv/ChangeState
// Used by the interop test (test process -> peer process) and by
// interop_lifecycle_driver (network namespace -> network namespace).
// The node given must be spun by an executor (replies are matched there).
#pragma once

#include <lifecycle_msgs/srv/ChangeStatePubSubTypes.h>
#include <lifecycle_msgs/srv/GetStatePubSubTypes.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "ironflight/framework/node.hpp"

namespace ironflight::interop {

// lifecycle_msgs/msg/Transition ids and State ids used here.
namespace transition {
constexpr std::uint8_t kConfigure = 1;
constexpr std::uint8_t kCleanup = 2;
constexpr std::uint8_t kActivate = 3;
constexpr std::uint8_t kDeactivate = 4;
constexpr std::uint8_t kUnconfiguredShutdown = 5;
}  // namespace transition
namespace state {
constexpr std::uint8_t kUnconfigured = 1;
constexpr std::uint8_t kInactive = 2;
constexpr std::uint8_t kActive = 3;
constexpr std::uint8_t kFinalized = 4;
}  // namespace state

class LifecycleRemote {
 public:
  using ChangeClient = framework::Client<lifecycle_msgs::srv::ChangeState_RequestPubSubType,
                                         lifecycle_msgs::srv::ChangeState_ResponsePubSubType>;
  using GetClient = framework::Client<lifecycle_msgs::srv::GetState_RequestPubSubType,
                                      lifecycle_msgs::srv::GetState_ResponsePubSubType>;

  // target: fully qualified node name, e.g. "/peer".
  LifecycleRemote(framework::Node& node, const std::string& target)
      : change_(node.createClient<lifecycle_msgs::srv::ChangeState_RequestPubSubType,
                                  lifecycle_msgs::srv::ChangeState_ResponsePubSubType>(target + "/change_state")),
        get_(node.createClient<lifecycle_msgs::srv::GetState_RequestPubSubType,
                               lifecycle_msgs::srv::GetState_ResponsePubSubType>(target + "/get_state")) {}

  bool waitForServices(std::chrono::nanoseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    if (!change_->waitForService(timeout)) return false;
    const auto left = deadline - std::chrono::steady_clock::now();
    return get_->waitForService(std::max<std::chrono::nanoseconds>(left, std::chrono::nanoseconds(0)));
  }

  // Current primary state id; nullopt when no reply came in time.
  std::optional<std::uint8_t> state(std::chrono::nanoseconds timeout = std::chrono::seconds(5)) {
    auto r = get_->call(lifecycle_msgs::srv::GetState_Request{}, timeout);
    if (!r) return std::nullopt;
    return r->current_state().id();
  }

  // Requests a transition by id; the reply's success flag, nullopt on timeout.
  std::optional<bool> change(std::uint8_t transition_id, std::chrono::nanoseconds timeout = std::chrono::seconds(5)) {
    lifecycle_msgs::srv::ChangeState_Request req;
    req.transition().id(transition_id);
    auto r = change_->call(req, timeout);
    if (!r) return std::nullopt;
    return r->success();
  }

 private:
  std::shared_ptr<ChangeClient> change_;
  std::shared_ptr<GetClient> get_;
};

}  // namespace ironflight::interop
