// Shared helpers for the framework's DDS tests.
#pragma once

#include <unistd.h>

#include <chrono>
#include <functional>
#include <thread>

#include "ironflight/framework/context.hpp"
#include "ironflight/framework/executor.hpp"

namespace ironflight::framework::testing {

// A domain id of this test process alone, so tests that run in parallel do
// not see each other's graph.
inline int isolatedDomainId() { return 100 + static_cast<int>(getpid() % 120); }

inline ContextOptions isolatedOptions(const std::string& name = "test") {
  ContextOptions o;
  o.domain_id = isolatedDomainId();
  o.participant_name = name;
  return o;
}

// Polls pred every 10 ms until it holds or the timeout passes.
inline bool eventually(const std::function<bool()>& pred,
                       std::chrono::milliseconds timeout = std::chrono::milliseconds(10000)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

// Spins an executor on a thread for the scope's lifetime (joins even when an
// assertion returns early).
class SpinThread {
 public:
  explicit SpinThread(Executor& e) : exec_(e), thread_([this] { exec_.spin(); }) {}
  ~SpinThread() {
    exec_.cancel();
    thread_.join();
  }

 private:
  Executor& exec_;
  std::thread thread_;
};

}  // namespace ironflight::framework::testing
