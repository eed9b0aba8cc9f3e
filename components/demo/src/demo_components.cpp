#include "ironflight/demo/demo_components.hpp"

#include <std_msgs/msg/HeaderPubSubTypes.h>

#include <atomic>
#include <iostream>

#include "ironflight/framework/component_registry.hpp"

namespace ironflight::demo {

using namespace framework;

namespace {

class Talker : public LifecycleNode {
 public:
  using LifecycleNode::LifecycleNode;

 protected:
  CallbackResult on_configure(LifecycleStateId) override {
    rate_hz_ = parameters().declare<double>("rate_hz", 10.0, "publication rate", ParameterRange{0.1, 1000.0});
    pub_ = createPublisher<std_msgs::msg::HeaderPubSubType>("chatter");
    // Kept by the node, which releases it with the configuration (cleanup, error processing, shutdown).
    createTimer(std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate_hz_)), [this] {
      if (currentState().id != LifecycleStateId::Active) return;
      std_msgs::msg::Header h;
      const std::int64_t now = clock().nowNs();
      h.stamp().sec(static_cast<std::int32_t>(now / 1000000000));
      h.stamp().nanosec(static_cast<std::uint32_t>(now % 1000000000));
      h.frame_id("hello " + std::to_string(++count_));
      pub_->publish(h);
    });
    return CallbackResult::Success;
  }

 private:
  double rate_hz_ = 10.0;
  std::uint64_t count_ = 0;
  std::shared_ptr<Publisher<std_msgs::msg::HeaderPubSubType>> pub_;
};

class Listener : public LifecycleNode {
 public:
  using LifecycleNode::LifecycleNode;
  ~Listener() override {
    if (heard_ > 0) IRONFLIGHT_INFO(*this) << "heard " << heard_ << " messages";
  }

 protected:
  CallbackResult on_configure(LifecycleStateId) override {
    log_every_ = parameters().declare<int>("log_every", 10, "log one message in N", ParameterRange{1, 1e6});
    // Kept by the node, which releases it with the configuration.
    createSubscription<std_msgs::msg::HeaderPubSubType>(
        "chatter", QosProfile::defaults(), [this](const std_msgs::msg::Header& h) {
          if (currentState().id != LifecycleStateId::Active) return;
          if (++heard_ % static_cast<std::uint64_t>(log_every_) == 1 || log_every_ == 1)
            IRONFLIGHT_INFO(*this) << "I heard: '" << h.frame_id() << "'";
        });
    return CallbackResult::Success;
  }

 private:
  int log_every_ = 10;
  std::atomic<std::uint64_t> heard_{0};
};

}  // namespace

void registerComponents() {
  auto& r = ComponentRegistry::instance();
  r.add<Talker>("demo/Talker", "publishes std_msgs/Header on 'chatter' at rate_hz while active");
  r.add<Listener>("demo/Listener", "logs what it hears on 'chatter' while active");
}

}  // namespace ironflight::demo
