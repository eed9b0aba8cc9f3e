// Shared helpers for every DDS test of the project (one way to do each):
//   isolatedDomainId()   a DDS domain id reserved for this test process alone
//   isolatedOptions(n)   ContextOptions on that domain, participant name n
//   lockstepNodeOptions() NodeOptions of a lockstep participant
//   inGraph(ctx, name)   whether a node (fully qualified name) is in ctx's ROS graph
//   eventually(pred, t)  polls pred until it holds or t passes
//   SpinThread           spins an executor on a thread for a scope's lifetime
//   runIronflight(args)  runShell (shell.hpp) of build/bin/ironflight with args: exit code, stdout+stderr
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <chrono>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>

#include "ironflight/framework/context.hpp"
#include "ironflight/framework/executor.hpp"
#include "ironflight/framework/node.hpp"
#include "ironflight/testing/paths.hpp"
#include "ironflight/testing/shell.hpp"

namespace ironflight::testing {

// Tests of different blocks run in parallel (ctest -j): each process must
// have a domain of its own, or their graphs mix. A pid-derived guess can
// collide, so the id is reserved with an flock on /tmp/ironflight-test-domain-<id>.lock,
// held (file left open) until the process exits. Domains 100..219 (ports
// stay below 65535 with the default RTPS port mapping).
inline int isolatedDomainId() {
  static const int id = [] {
    constexpr int kFirst = 100, kCount = 120;
    const int start = static_cast<int>(getpid() % kCount);
    for (int k = 0; k < kCount; ++k) {
      const int candidate = kFirst + (start + k) % kCount;
      const std::string path = "/tmp/ironflight-test-domain-" + std::to_string(candidate) + ".lock";
      const int fd = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
      if (fd < 0) continue;
      if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return candidate;  // fd stays open: reservation held
      ::close(fd);
    }
    throw std::runtime_error("isolatedDomainId: all 120 test domains are in use");
  }();
  return id;
}

// Default options (loopback, humble) on isolatedDomainId() instead of the environment's ROS_DOMAIN_ID.
inline framework::ContextOptions isolatedOptions(const std::string& name = "test") {
  framework::ContextOptions o;
  o.domain_id = isolatedDomainId();
  o.participant_name = name;
  return o;
}

// Root namespace, lockstep (hence simulated time): its timers run only as /clock (a LockstepCoordinator) advances.
inline framework::NodeOptions lockstepNodeOptions() {
  framework::NodeOptions o;
  o.lockstep = true;
  return o;
}

// Local nodes are in at once, remote ones once their participant's ros_discovery_info has arrived.
inline bool inGraph(const framework::Context& ctx, const std::string& fq_name) {
  for (const auto& n : ctx.nodes())
    if (n.fullyQualified() == fq_name) return true;
  return false;
}

// Polls every 5 ms on the calling thread: true once pred() holds, false after `timeout` of wall time.
inline bool eventually(const std::function<bool()>& pred,
                       std::chrono::milliseconds timeout = std::chrono::milliseconds(10000)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// Spins an executor (with all its threads) on a thread for a scope's
// lifetime; joins even when an assertion returns early. The destructor
// cancels until the spin has returned.
class SpinThread {
 public:
  // Starts spinning `e` at once; `e` must outlive this object.
  explicit SpinThread(framework::Executor& e)
      : exec_(e), thread_([this] {
          exec_.spin();
          finished_ = true;
        }) {}
  ~SpinThread() {
    while (!finished_) {
      exec_.cancel();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    thread_.join();
  }
  SpinThread(const SpinThread&) = delete;
  SpinThread& operator=(const SpinThread&) = delete;

 private:
  framework::Executor& exec_;
  std::atomic<bool> finished_{false};
  std::thread thread_;
};

// The `ironflight` program of this build ($IRONFLIGHT_BIN_DIR, set by ctest) run through runShell (shell.hpp): its
// output (stdout and stderr) and exit code.
inline ShellRun runIronflight(const std::string& args) {
  const char* dir = std::getenv("IRONFLIGHT_BIN_DIR");
  return runShell(std::string(dir ? dir : "build/bin") + "/ironflight " + args);
}

}  // namespace ironflight::testing
