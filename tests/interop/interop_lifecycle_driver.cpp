// interop_lifecycle_driver: the other end of interop_lifecycle_peer, for runs
// where the driving side must live in its own network namespace (a second
// "host"). Walks the peer through configure -> activate -> deactivate ->
// cleanup -> shutdown and exchanges its topic while active, printing one
// "key=value" line per observation for the test to assert on:
//
//   interop_lifecycle_driver [--target /peer] [--domain N] [--interface A] [--peer A] [--no-shm]
//
//   services_ready=1
//   initial_state=1
//   configure_success=1 configure_state=2
//   activate_success=1 activate_state=3
//   chatter_received=1 chatter_frame_id=peer_chatter
//   pong_received=1 pong_frame_id=pong:ping_from_driver pong_sec=31415
//   deactivate_success=1 deactivate_state=2
//   cleanup_success=1 cleanup_state=1
//   shutdown_success=1 shutdown_state=4
//   done
// A missing reply prints success=timeout / state=timeout. Exit code 0 when the
// walk completed (the test judges the values), 1 on a setup error.
#include <std_msgs/msg/HeaderPubSubTypes.h>

#include <atomic>
#include <iostream>
#include <mutex>
#include <thread>

#include "context_flags.hpp"
#include "lifecycle_remote.hpp"

using namespace ironflight::framework;
using namespace ironflight::interop;
using namespace std::chrono_literals;

namespace {

std::string text(const std::optional<bool>& b) { return b ? (*b ? "1" : "0") : "timeout"; }
std::string text(const std::optional<std::uint8_t>& s) { return s ? std::to_string(*s) : "timeout"; }

}  // namespace

int main(int argc, char** argv) {
  try {
    std::vector<std::string> rest;
    ContextOptions options = parseContextFlags(argc, argv, "interop_lifecycle_driver", &rest);
    std::string target = "/peer";
    for (std::size_t i = 0; i < rest.size(); ++i) {
      if (rest[i] == "--target" && i + 1 < rest.size()) {
        target = rest[++i];
      } else {
        std::cerr << "interop_lifecycle_driver: unknown argument '" << rest[i] << "'\n";
        return 1;
      }
    }
    Context ctx(options);
    Node node(ctx, "interop_driver");
    std::mutex m;
    bool chatter = false, pong = false;
    std::string chatter_frame, pong_frame;
    std::int32_t pong_sec = 0;
    auto sub = node.createSubscription<std_msgs::msg::HeaderPubSubType>(target + "/chatter", QosProfile::defaults(),
                                                                        [&](const std_msgs::msg::Header& h) {
                                                                          std::lock_guard<std::mutex> lock(m);
                                                                          if (h.frame_id().rfind("pong:", 0) == 0) {
                                                                            pong = true;
                                                                            pong_frame = h.frame_id();
                                                                            pong_sec = h.stamp().sec();
                                                                          } else {
                                                                            chatter = true;
                                                                            chatter_frame = h.frame_id();
                                                                          }
                                                                        });
    auto ping = node.createPublisher<std_msgs::msg::HeaderPubSubType>("/interop/ping");
    LifecycleRemote remote(node, target);
    Executor exec;
    exec.add(node);
    std::thread spinner([&] { exec.spin(); });
    struct Joiner {
      Executor& e;
      std::thread& t;
      ~Joiner() {
        e.cancel();
        t.join();
      }
    } joiner{exec, spinner};

    const bool ready = remote.waitForServices(20s);
    std::cout << "services_ready=" << (ready ? 1 : 0) << std::endl;
    if (!ready) return 0;
    std::cout << "initial_state=" << text(remote.state()) << std::endl;
    auto step = [&](const char* name, std::uint8_t id) {
      const auto ok = remote.change(id);
      std::cout << name << "_success=" << text(ok) << " " << name << "_state=" << text(remote.state()) << std::endl;
    };
    step("configure", transition::kConfigure);
    step("activate", transition::kActivate);

    // Topic exchange while active: the peer's chatter, and our ping answered.
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    bool got_chatter = false, got_pong = false;
    while (std::chrono::steady_clock::now() < deadline) {
      std_msgs::msg::Header h;
      h.stamp().sec(31415);
      h.frame_id("ping_from_driver");
      ping->publish(h);
      std::this_thread::sleep_for(50ms);
      std::lock_guard<std::mutex> lock(m);
      got_chatter = chatter;
      got_pong = pong;
      if (got_chatter && got_pong) break;
    }
    {
      std::lock_guard<std::mutex> lock(m);
      std::cout << "chatter_received=" << (chatter ? 1 : 0) << " chatter_frame_id=" << chatter_frame << std::endl;
      std::cout << "pong_received=" << (pong ? 1 : 0) << " pong_frame_id=" << pong_frame << " pong_sec=" << pong_sec
                << std::endl;
    }
    step("deactivate", transition::kDeactivate);
    step("cleanup", transition::kCleanup);
    step("shutdown", transition::kUnconfiguredShutdown);
    std::cout << "done" << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "interop_lifecycle_driver: " << e.what() << "\n";
    return 1;
  }
}
