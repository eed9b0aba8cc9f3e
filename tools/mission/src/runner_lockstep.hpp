// RunnerLockstep: the mission runner's part in the plant's lockstep loop
// (docs/mission.md, "Deterministic missions"). The plant lists the runner's
// node among its lockstep participants; this class acknowledges for it. It
// holds the decision ticks (the first tick at or after each multiple of the
// decision period) until the mission thread has looked at the graph's state
// and acted (a transition, a command, a fault), hands a decision tick to the
// mission thread only once every other participant has acknowledged it, and
// letting it go acknowledges every tick before the next decision tick at once. So every step of a mission begins at
// the same simulated tick in every run, and a component's transition falls
// between two of its ticks, never in the middle of one.
//
// Why the wait for the others: a component that has not finished tick t when
// its change_state request comes would run t's timers active or inactive
// depending on which came first. Why the state is then complete: each
// participant publishes its outputs of t before its acknowledgement, and this
// process receives both through one channel in order (docs/architecture.md,
// "Lockstep"); nothing of t + dt exists before the runner's acknowledgement.
//
// Inputs: /clock (reliable), /lockstep/ack of the other participants (on the wire, or handed over in the
// process by the nodes the plant drives: framework::Context::addLockstepAckListener).
// Outputs: /lockstep/ack for this node.
// Threads: the middleware's (the two subscriptions: they record, notify and
// acknowledge the other ticks, never wait) and the mission thread (advance, open).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "ironflight/framework/node.hpp"

namespace ironflight::mission {

class RunnerLockstep {
 public:
  // others: fully qualified names of the participants to wait for before a
  // decision tick is handed on (the plant's lockstep_participants but this node).
  RunnerLockstep(framework::Node& node, std::vector<std::string> others, std::int64_t decision_period_ns);
  ~RunnerLockstep();

  // Mission thread: lets the held decision tick go (acknowledges it) and waits
  // up to `wall` for the next one; returns its simulated time [ns], or nullopt.
  std::optional<std::int64_t> advance(std::chrono::milliseconds wall);
  // Whether any /clock came yet (simulated time runs).
  bool sawTicks() const;
  // Participants that did not acknowledge a decision tick within
  // kOthersTimeout (a lost component): handed on without them, named once.
  std::vector<std::string> late() const;
  // From now on every tick is acknowledged as it comes (the mission is over).
  void open();

  static constexpr std::chrono::milliseconds kOthersTimeout{2000};

 private:
  void onClock(std::int64_t t);
  void onAck(const std::string& name, std::int64_t t);
  void acknowledge(std::int64_t t);  // publishes the ack of t unless a later one went out
  bool othersAckedLocked(std::int64_t t) const;

  framework::Node& node_;
  const std::int64_t period_ns_;
  std::shared_ptr<framework::PublisherBase> ack_pub_;
  std::vector<std::shared_ptr<framework::SubscriptionBase>> subs_;
  int ack_listener_ = -1;  // framework::Context::addLockstepAckListener
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::map<std::string, std::int64_t> others_acked_;  // latest acknowledged tick per participant
  std::vector<std::string> late_;
  std::int64_t latest_clock_ = -1;     // newest /clock seen
  std::int64_t next_decision_ns_ = 0;  // the first tick at or after this is a decision tick
  std::int64_t decision_ = -1;         // newest decision tick (not acknowledged before the mission took it)
  std::chrono::steady_clock::time_point decision_since_{};  // when it came
  std::int64_t taken_ = -1;                                 // newest decision tick handed to the mission thread
  bool holding_ = false;                                    // the mission thread holds taken_
  std::int64_t acked_ = -1;                                 // newest tick acknowledged
  std::uint64_t sequence_ = 0;                              // of the acknowledgements
  bool open_ = false;
};

}  // namespace ironflight::mission
