// Helpers for the plant node's DDS tests: an isolated domain, polling, a
// spinning executor, the plant component, and a lockstep observer node.
#pragma once

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/context.hpp"
#include "ironflight/framework/executor.hpp"
#include "ironflight/plant_node/plant_node.hpp"

namespace ironflight::plant_node::testing {

using namespace ironflight::framework;

// A domain of this test process alone (tests of other blocks run in parallel).
inline int isolatedDomainId() { return 100 + static_cast<int>((getpid() * 7) % 120); }

inline ContextOptions isolatedOptions(const std::string& name) {
  ContextOptions o;
  o.domain_id = isolatedDomainId();
  o.participant_name = name;
  return o;
}

inline bool eventually(const std::function<bool()>& pred,
                       std::chrono::milliseconds timeout = std::chrono::milliseconds(60000)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// Spins an executor on a thread for the scope's lifetime. Stops on a flag
// checked by spinUntil, so a stop right after the start is not lost (spin()
// clears a cancel() that came before it).
class SpinThread {
 public:
  explicit SpinThread(Executor& e)
      : exec_(e), thread_([this] { exec_.spinUntil([this] { return stop_.load(); }, std::chrono::hours(24)); }) {}
  ~SpinThread() {
    stop_ = true;
    exec_.cancel();
    thread_.join();
  }

 private:
  Executor& exec_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

inline void setParameter(NodeOptions& o, const std::string& name, const YAML::Node& value,
                         const std::string& file = "", int line = 0) {
  o.parameter_overrides[name] = ParameterSource{value, file, line};
}

// Plant options for tests: lockstep with the given participants, unpaced.
inline NodeOptions plantOptions(const std::vector<std::string>& participants) {
  NodeOptions o;
  setParameter(o, "lockstep", YAML::Node(true));
  YAML::Node list(YAML::NodeType::Sequence);
  for (const auto& p : participants) list.push_back(p);
  setParameter(o, "lockstep_participants", list);
  setParameter(o, "real_time_factor", YAML::Node(0.0));
  setParameter(o, "lockstep_timeout", YAML::Node(20.0));
  return o;
}

inline std::unique_ptr<LifecycleNode> makePlant(Context& ctx, const NodeOptions& o) {
  static bool registered = false;
  if (!registered) {
    registerComponents();
    registered = true;
  }
  return ComponentRegistry::instance().create("ironflight/Plant", ctx, "plant", o);
}

inline std::string sourceDir() {
  const char* d = std::getenv("IRONFLIGHT_SOURCE_DIR");
  return d ? d : ".";
}

}  // namespace ironflight::plant_node::testing
