// interop_lifecycle_peer: a process hosting one LifecycleNode, driven from
// another process (or network namespace) through its lifecycle services.
//
//   interop_lifecycle_peer [--name peer] [--domain N] [--interface A] [--peer A] [--no-shm]
//
// The node (default /peer):
// - offers the standard lifecycle services and transition_event topic;
// - on configure creates the managed publisher ~/chatter (std_msgs/Header);
//   a 50 ms wall timer publishes {stamp.sec = count, frame_id "peer_chatter"}
//   on it, so data flows only while the node is active;
// - subscribes to /interop/ping and, while active, answers each sample on
//   ~/chatter with frame_id "pong:" + the ping's frame_id, same stamp.
// Prints "ready <domain>" once its endpoints exist and spins until SIGTERM/SIGINT.
#include <std_msgs/msg/HeaderPubSubTypes.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "context_flags.hpp"
#include "ironflight/framework/lifecycle_node.hpp"

using namespace ironflight::framework;
using namespace std::chrono_literals;

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

class PeerNode : public LifecycleNode {
 public:
  PeerNode(Context& ctx, const std::string& name) : LifecycleNode(ctx, name) {
    timer_ = createWallTimer(50ms, [this] {
      if (!chatter_) return;
      std_msgs::msg::Header h;
      h.stamp().sec(count_++);
      h.frame_id("peer_chatter");
      chatter_->publish(h);
    });
    ping_ = createSubscription<std_msgs::msg::HeaderPubSubType>(
        "/interop/ping", QosProfile::defaults(), [this](const std_msgs::msg::Header& ping) {
          if (!chatter_) return;
          std_msgs::msg::Header pong = ping;
          pong.frame_id("pong:" + ping.frame_id());
          chatter_->publish(pong);  // dropped unless active (managed publisher)
        });
  }

 protected:
  CallbackResult on_configure(LifecycleStateId) override {
    if (!chatter_) chatter_ = createPublisher<std_msgs::msg::HeaderPubSubType>("~/chatter");
    return CallbackResult::Success;
  }

 private:
  std::shared_ptr<Publisher<std_msgs::msg::HeaderPubSubType>> chatter_;
  std::shared_ptr<Timer> timer_;
  std::shared_ptr<Subscription<std_msgs::msg::HeaderPubSubType>> ping_;
  std::int32_t count_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  try {
    std::vector<std::string> rest;
    ContextOptions options = ironflight::interop::parseContextFlags(argc, argv, "interop_lifecycle_peer", &rest);
    std::string name = "peer";
    for (std::size_t i = 0; i < rest.size(); ++i) {
      if (rest[i] == "--name" && i + 1 < rest.size()) {
        name = rest[++i];
      } else {
        std::cerr << "interop_lifecycle_peer: unknown argument '" << rest[i] << "'\n";
        return 1;
      }
    }
    std::signal(SIGTERM, onSignal);
    std::signal(SIGINT, onSignal);
    Context ctx(options);
    PeerNode node(ctx, name);
    Executor exec;
    exec.add(node);
    std::cout << "ready " << ctx.domainId() << std::endl;
    while (!g_stop) exec.spinUntil([] { return g_stop.load(); }, 100ms);
    std::cout << "stopping in state " << static_cast<int>(node.currentState().id) << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "interop_lifecycle_peer: " << e.what() << "\n";
    return 1;
  }
}
