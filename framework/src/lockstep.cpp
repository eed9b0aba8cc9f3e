#include "ironflight/framework/lockstep.hpp"

#include <ironflight_msgs/msg/HeartbeatPubSubTypes.h>
#include <rosgraph_msgs/msg/ClockPubSubTypes.h>

namespace ironflight::framework {

LockstepCoordinator::LockstepCoordinator(Node& node, std::vector<std::string> participants,
                                         std::chrono::milliseconds ack_timeout)
    : participants_(std::move(participants)), timeout_(ack_timeout) {
  clock_pub_ = node.createPublisher<rosgraph_msgs::msg::ClockPubSubType>("/clock", QosProfile{}.reliable().keepLast(100));
  // Acks are handled in the listener thread: step() blocks the coordinator's
  // own thread, which may be the one its executor would use.
  auto sub = std::make_shared<Subscription<ironflight_msgs::msg::HeartbeatPubSubType>>(
      node, "/lockstep/ack", QosProfile{}.reliable().keepLast(100), [this](const ironflight_msgs::msg::Heartbeat& a) {
        const std::int64_t t = static_cast<std::int64_t>(a.header().stamp().sec()) * 1000000000LL +
                               a.header().stamp().nanosec();
        {
          std::lock_guard<std::mutex> lock(mutex_);
          auto& latest = acked_[a.node_name()];
          latest = std::max(latest, t);
        }
        cv_.notify_all();
      });
  ack_sub_ = sub;
  node.adopt(sub);
  sub->start(sub);
}

void LockstepCoordinator::step(std::int64_t t_ns) {
  rosgraph_msgs::msg::Clock c;
  c.clock().sec(static_cast<std::int32_t>(t_ns / 1000000000));
  c.clock().nanosec(static_cast<std::uint32_t>(t_ns % 1000000000));
  auto* pub = static_cast<Publisher<rosgraph_msgs::msg::ClockPubSubType>*>(clock_pub_.get());
  const auto deadline = std::chrono::steady_clock::now() + timeout_;
  auto all_acked = [&] {
    for (const auto& p : participants_) {
      auto it = acked_.find(p);
      if (it == acked_.end() || it->second < t_ns) return false;
    }
    return true;
  };
  // The acks arrive on a listener thread; this thread drives the subscription.
  auto* sub = static_cast<Executable*>(ack_sub_.get());
  for (;;) {
    pub->publish(c);
    const auto retry = std::min(deadline, std::chrono::steady_clock::now() + std::chrono::milliseconds(200));
    for (;;) {
      {
        std::lock_guard<std::mutex> exec_lock(sub->execution_mutex);
        sub->execute();
      }
      std::unique_lock<std::mutex> lock(mutex_);
      if (all_acked()) {
        now_ns_ = t_ns;
        ++ticks_;
        return;
      }
      if (std::chrono::steady_clock::now() >= retry) break;
      cv_.wait_for(lock, std::chrono::microseconds(200));
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      std::string missing;
      std::lock_guard<std::mutex> lock(mutex_);
      for (const auto& p : participants_) {
        auto it = acked_.find(p);
        if (it == acked_.end() || it->second < t_ns) missing += (missing.empty() ? "" : ", ") + p;
      }
      throw LockstepError("lockstep: no acknowledgement of t=" + std::to_string(t_ns) + " ns within " +
                          std::to_string(timeout_.count()) + " ms from " + missing);
    }
  }
}

}  // namespace ironflight::framework
