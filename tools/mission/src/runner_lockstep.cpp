#include "runner_lockstep.hpp"

#include <ironflight_msgs/msg/HeartbeatPubSubTypes.h>
#include <rosgraph_msgs/msg/ClockPubSubTypes.h>

#include <algorithm>

#include "ironflight/framework/internal_topics.hpp"
#include "ironflight/framework/msg_conversions.hpp"

namespace ironflight::mission {

using namespace framework;
using Heartbeat = ironflight_msgs::msg::HeartbeatPubSubType;
using ClockMsg = rosgraph_msgs::msg::ClockPubSubType;

RunnerLockstep::RunnerLockstep(Node& node, std::vector<std::string> others, std::int64_t decision_period_ns)
    : node_(node), period_ns_(decision_period_ns) {
  if (period_ns_ <= 0) throw std::invalid_argument("mission runner: the decision period must be positive");
  for (auto& o : others) others_acked_[o] = -1;
  // The QoS of a lockstep participant (Node, "lockstep"): the plant's reliable /clock and acks.
  const auto qos = QosProfile{}.reliable().keepLast(100);
  ack_pub_ = node.createPublisher<Heartbeat>(kLockstepAckTopic, qos);
  // Not kept by the node: destroyed (listeners detached) with this object.
  auto clock = std::make_shared<Subscription<ClockMsg>>(
      node, "/clock", qos, [this](const rosgraph_msgs::msg::Clock& c) { onClock(toNanoseconds(c.clock())); });
  clock->start(clock, CallbackThread::Middleware);
  auto acks = std::make_shared<Subscription<Heartbeat>>(
      node, kLockstepAckTopic, qos,
      [this](const ironflight_msgs::msg::Heartbeat& a) { onAck(a.node_name(), toNanoseconds(a.header().stamp())); });
  acks->start(acks, CallbackThread::Middleware);
  subs_ = {clock, acks};
  // The acks of nodes the plant drives in this process (Context::addLockstepAckListener).
  ack_listener_ =
      node.context().addLockstepAckListener([this](const std::string& name, std::int64_t t) { onAck(name, t); });
}

RunnerLockstep::~RunnerLockstep() {
  node_.context().removeLockstepAckListener(ack_listener_);
  open();
  subs_.clear();
}

void RunnerLockstep::onClock(std::int64_t t) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (t <= latest_clock_) return;  // re-published while others were slow: acknowledged or held already
    latest_clock_ = t;
    if (!open_) {
      if (t < next_decision_ns_) return;  // acknowledged ahead when the last decision tick was let go
      next_decision_ns_ = (t / period_ns_ + 1) * period_ns_;
      decision_ = t;
      decision_since_ = std::chrono::steady_clock::now();
      cv_.notify_all();
      return;
    }
  }
  acknowledge(t);
}

void RunnerLockstep::acknowledge(std::int64_t t) {
  ironflight_msgs::msg::Heartbeat ack;
  ack.header().stamp(toTimeMsg(t));
  ack.node_name(node_.fullyQualifiedName());
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (t <= acked_) return;
    acked_ = t;
    ack.sequence_number(++sequence_);
  }
  static_cast<Publisher<Heartbeat>*>(ack_pub_.get())->publish(ack);
}

void RunnerLockstep::onAck(const std::string& name, std::int64_t t) {
  bool wake = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = others_acked_.find(name);
    if (it == others_acked_.end()) return;  // this node's own, or not in the loop
    it->second = std::max(it->second, t);
    late_.erase(std::remove(late_.begin(), late_.end(), name), late_.end());
    // Only an ack the mission thread waits for wakes it.
    wake = decision_ > taken_ && t >= decision_;
  }
  if (wake) cv_.notify_all();
}

bool RunnerLockstep::othersAckedLocked(std::int64_t t) const {
  for (const auto& [name, acked] : others_acked_)
    if (acked < t && std::find(late_.begin(), late_.end(), name) == late_.end()) return false;
  return true;
}

std::optional<std::int64_t> RunnerLockstep::advance(std::chrono::milliseconds wall) {
  // Letting a decision tick go acknowledges every tick before the next one:
  // the coordinator takes an acknowledgement of t for all ticks up to t, and
  // the runner has nothing to do in between (one ack per decision instead of
  // one per tick; acknowledging each tick made the jets mission a third slower).
  std::optional<std::int64_t> release;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (holding_) release = next_decision_ns_ - 1;
    holding_ = false;
  }
  if (release) acknowledge(*release);
  std::unique_lock<std::mutex> lock(mutex_);
  const auto deadline = std::chrono::steady_clock::now() + wall;
  while (true) {
    if (open_) return std::nullopt;
    if (decision_ > taken_) {
      if (othersAckedLocked(decision_)) break;
      if (std::chrono::steady_clock::now() - decision_since_ >= kOthersTimeout) {
        for (const auto& [name, acked] : others_acked_)
          if (acked < decision_ && std::find(late_.begin(), late_.end(), name) == late_.end()) late_.push_back(name);
        break;
      }
    }
    if (cv_.wait_until(lock, deadline) == std::cv_status::timeout &&
        !(decision_ > taken_ && othersAckedLocked(decision_)))
      return std::nullopt;
  }
  taken_ = decision_;
  holding_ = true;
  return taken_;
}

bool RunnerLockstep::sawTicks() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latest_clock_ >= 0;
}

std::vector<std::string> RunnerLockstep::late() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return late_;
}

void RunnerLockstep::open() {
  std::int64_t latest;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    open_ = true;
    holding_ = false;
    latest = latest_clock_;
  }
  cv_.notify_all();
  if (latest >= 0) acknowledge(latest);  // a held or pending decision tick with it
}

}  // namespace ironflight::mission
