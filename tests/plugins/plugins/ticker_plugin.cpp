// Test plugin: "test_plugin/Ticker" publishes std_msgs/Header on ~ "ticks" at 20 Hz while active.
#include <std_msgs/msg/HeaderPubSubTypes.h>

#include <atomic>

#include "ironflight/framework/component_plugin.hpp"

namespace {

using namespace ironflight::framework;

class Ticker : public LifecycleNode {
 public:
  using LifecycleNode::LifecycleNode;
  ~Ticker() override { IRONFLIGHT_INFO(*this) << "ticked " << count_ << " times"; }

 protected:
  CallbackResult on_configure(LifecycleStateId) override {
    if (!pub_) pub_ = createPublisher<std_msgs::msg::HeaderPubSubType>("ticks");
    // Kept by the node, which releases it with the configuration.
    createTimer(std::chrono::milliseconds(50), [this] {
      if (currentState().id != LifecycleStateId::Active) return;
      std_msgs::msg::Header h;
      h.frame_id("tick " + std::to_string(++count_));
      pub_->publish(h);
    });
    return CallbackResult::Success;
  }

 private:
  std::atomic<std::uint64_t> count_{0};
  std::shared_ptr<Publisher<std_msgs::msg::HeaderPubSubType>> pub_;
};

}  // namespace

IRONFLIGHT_REGISTER_COMPONENT(Ticker, "test_plugin/Ticker", "publishes std_msgs/Header on 'ticks' at 20 Hz")
