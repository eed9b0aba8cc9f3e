// Lockstep coordinator: owns simulated time. step(t) publishes /clock = t
// (reliable) and returns only when every participating node has acknowledged
// t on /lockstep/ack, i.e. has run all its work due at t. Between steps the
// owner (the plant) integrates physics. Protocol and the argument for its
// determinism: docs/architecture.md, "Lockstep".
#pragma once

#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "ironflight/framework/node.hpp"

namespace ironflight::framework {

struct LockstepError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class LockstepCoordinator {
 public:
  // participants: fully qualified names of the nodes in the loop.
  LockstepCoordinator(Node& node, std::vector<std::string> participants,
                      std::chrono::milliseconds ack_timeout = std::chrono::milliseconds(10000));

  // Publishes t and waits for every participant's acknowledgement of t.
  // Re-publishes t while waiting (a node that joined late still gets it).
  // Throws LockstepError naming the silent nodes after the timeout.
  void step(std::int64_t t_ns);
  std::int64_t now() const { return now_ns_; }
  std::uint64_t ticks() const { return ticks_; }

 private:
  std::shared_ptr<PublisherBase> clock_pub_;
  std::shared_ptr<SubscriptionBase> ack_sub_;
  std::vector<std::string> participants_;
  std::chrono::milliseconds timeout_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::map<std::string, std::int64_t> acked_;  // node -> latest acknowledged time
  std::int64_t now_ns_ = 0;
  std::uint64_t ticks_ = 0;
};

}  // namespace ironflight::framework
