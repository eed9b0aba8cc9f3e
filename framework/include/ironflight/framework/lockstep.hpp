// Lockstep coordinator: owns simulated time. step(t) publishes /clock = t
// (reliable) and returns only when every participating node has acknowledged
// t on /lockstep/ack, i.e. has run all its work due at t. Between steps the
// owner (the plant) integrates physics. Protocol and the argument for its
// determinism: docs/architecture.md, "Lockstep".
//
// Participants that go away (fault injection: a crashed component) do not stop
// the loop:
//   - a participant that was seen in the ROS graph (ros_discovery_info) and is
//     no longer there (its node was destroyed, or its DDS participant was
//     removed or its lease expired) is dropped from the set step() waits for
//     (noticed within graph_check_period of wall time while step() waits);
//   - with LockstepTimeoutPolicy::Drop, a participant that has not acknowledged
//     the current tick after ack_timeout (wall time) is dropped the same way;
//     with Stop (the default) step() throws LockstepError instead.
// Each drop is logged once on stderr ("lockstep: participant /x left the graph
// at t=... s; continuing without it") and recorded (losses()). A dropped
// participant that acknowledges a tick at or after the one it was dropped at
// is waited for again from then on.
//
// In one process (the fast path, docs/architecture.md "Lockstep in one
// process"): a participant that is a lockstep Node of the coordinator's own
// Context is driven by step() itself, on its thread: its /clock arrives
// through Fast DDS's synchronous intra-process delivery, step() runs its
// queued callbacks and due timers as an executor would, and it acknowledges
// as before. No thread hop per tick; its executor leaves it alone until
// stopDriving() (the loop stops) or the coordinator goes. Participants in
// other processes are waited for on the wire, as the mission runner is.
//
// On two cores (LockstepOptions::overlap, docs/architecture.md "Both cores"):
// a local participant none of whose publishers' topics the coordinator's node
// subscribes to takes its inputs of t on step()'s thread, and the rest of its
// tick runs on a helper thread; step(t) returns once the others have
// acknowledged, so that the owner integrates to t + dt meanwhile, and the next
// step() waits for it first. Its outputs of t reach nobody before t + dt (the
// one-tick delay), so the result is the same bit for bit.
//
// Inputs: the participant list (fully qualified node names), acks on
// /lockstep/ack, the graph of the coordinator node's Context.
// Outputs: /clock; now(), ticks(), losses(), lostParticipants().
// Thread safety: step() from one thread; the accessors from any thread.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "ironflight/framework/executor.hpp"
#include "ironflight/framework/node.hpp"

namespace ironflight::framework {

struct LockstepError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// What step() does when a participant stays silent for the ack timeout.
enum class LockstepTimeoutPolicy {
  Stop,  // throw LockstepError naming the silent nodes (the loop stops)
  Drop,  // drop the silent nodes, complete the tick, keep stepping
};
// "stop" / "drop"; throws std::invalid_argument naming the bad value.
LockstepTimeoutPolicy parseLockstepTimeoutPolicy(const std::string& text);
// The text parseLockstepTimeoutPolicy reads back.
const char* toString(LockstepTimeoutPolicy policy);

struct LockstepOptions {
  std::chrono::milliseconds ack_timeout{10000};
  LockstepTimeoutPolicy on_timeout = LockstepTimeoutPolicy::Stop;
  // How often step() looks at the ROS graph for participants that left
  // (wall time; the graph is only read, never waited for).
  std::chrono::milliseconds graph_check_period{10};
  // Runs the local participants that do not publish to the coordinator's node on a helper thread, beside the
  // owner's integration (above), at the ticks where LockstepOverlapChooser finds that faster; off: every tick is
  // complete when step() returns.
  bool overlap = true;
  // LockstepOverlapChooser's stages [ticks].
  int overlap_probe_ticks = 1000;
  int overlap_exploit_ticks = 8000;
};

// Whether step() overlaps (LockstepOptions::overlap on): both ways give the same result bit for bit, so
// the choice is only about wall time, measured. Ticks alternate in stages: probe_ticks overlapped,
// probe_ticks serial, then exploit_ticks the way whose probe took less wall time, and again (the
// load and the work per tick change along a run). A busy second core (the recorder's thread) made the
// overlapped default mission slower than the serial one, recorded: 2.92/2.88 against 3.14/3.08.
class LockstepOverlapChooser {
 public:
  // Stages [ticks]: LockstepOptions::overlap_probe_ticks, overlap_exploit_ticks.
  LockstepOverlapChooser(int probe_ticks, int exploit_ticks);
  // Whether the tick starting at `now` runs overlapped.
  bool next(std::chrono::steady_clock::time_point now);
  // Wall time of the last probes [s] (0 before the first).
  double overlappedProbeSeconds() const { return probe_s_[0]; }
  double serialProbeSeconds() const { return probe_s_[1]; }

 private:
  enum class Stage { ProbeOverlapped, ProbeSerial, Exploit };
  int probe_ticks_, exploit_ticks_;
  Stage stage_ = Stage::ProbeOverlapped;
  int ticks_in_stage_ = -1;  // -1: no tick yet
  std::chrono::steady_clock::time_point stage_start_{};
  double probe_s_[2] = {0.0, 0.0};
  bool best_overlapped_ = true;
};

// One participant dropped from the set step() waits for.
struct LockstepLoss {
  enum class Reason { LeftGraph, Timeout };
  std::string node;       // fully qualified name
  std::int64_t t_ns = 0;  // the tick step() was completing when it was dropped
  Reason reason = Reason::LeftGraph;
};
// "left the graph" or "ack timeout".
const char* toString(LockstepLoss::Reason reason);

class LockstepCoordinator {
 public:
  // participants: fully qualified names of the nodes in the loop.
  LockstepCoordinator(Node& node, std::vector<std::string> participants,
                      std::chrono::milliseconds ack_timeout = std::chrono::milliseconds(10000));
  // With every option. Both throw std::invalid_argument unless ack_timeout > 0; a name listed twice is waited for once.
  // step() drives the /lockstep/ack subscription itself: the node need not be spun while it waits.
  LockstepCoordinator(Node& node, std::vector<std::string> participants, const LockstepOptions& options);

  // Hands the participants of this process back to their executors (stopDriving() then destroys nothing).
  ~LockstepCoordinator();
  // The loop stops: the local participants go back to their executors (their services and timers run without
  // ticks); the next step() drives them again.
  void stopDriving();

  // Waits for the previous tick to be complete, publishes t and waits for every participant still in the loop to
  // acknowledge t, but those whose rest of t runs on the helper thread (overlap). Re-publishes t every 200 ms while
  // waiting (a node that joined late still gets it). Throws LockstepError naming the silent nodes after the timeout
  // under the Stop policy.
  void step(std::int64_t t_ns);
  // LockstepOptions::overlap, from the next step() on (the plant's lockstep_overlap parameter).
  void setOverlap(bool on);
  // The last completed tick [ns] (0 before the first step()) and how many step() calls completed.
  std::int64_t now() const { return now_ns_; }
  std::uint64_t ticks() const { return ticks_; }

  // Every drop so far, in order (a participant dropped twice appears twice).
  std::vector<LockstepLoss> losses() const;
  // losses().size(), without copying them.
  std::size_t lossCount() const;
  // Listed participants step() does not wait for at the moment (dropped and
  // not back), in list order.
  std::vector<std::string> lostParticipants() const;
  // As given to the constructor (ack_timeout also when given alone).
  const LockstepOptions& options() const { return options_; }

 private:
  struct Participant {
    std::int64_t acked = -1;  // latest acknowledged time
    bool waited_for = true;   // in the set step() waits for
    // Since it was (re)admitted. Only a participant known to exist can
    // "leave": one seen in the graph is dropped as soon as it is absent; one
    // that acknowledged but was never seen (its graph entry may trail its
    // first ack) only once absent for kUnseenGrace.
    bool seen_in_graph = false;
    bool acked_since_admission = false;
    std::optional<std::chrono::steady_clock::time_point> absent_since;
    std::int64_t dropped_at = 0;
  };
  static constexpr std::chrono::milliseconds kUnseenGrace{500};
  void onAck(const std::string& name, std::int64_t t);
  // Drops the waited-for participants absent from the graph (rate limited).
  void checkGraph(std::int64_t t_ns, std::chrono::steady_clock::time_point now);
  // Caller holds mutex_; returns the warning to print.
  std::string dropLocked(const std::string& name, Participant& p, std::int64_t t_ns, LockstepLoss::Reason reason);
  // Every waited-for participant acknowledged t, those in `except` aside.
  bool allAckedLocked(std::int64_t t_ns, const std::vector<std::string>& except = {}) const;
  void warn(const std::vector<std::string>& messages) const;
  // Makes this coordinator drive the local participant n (once; stopDriving() lets go).
  void drive(const std::string& name, Node& n);
  // Runs the work of every listed participant of this process but those in `except` (the fast path).
  void driveLocalParticipants(const std::vector<std::string>& except = {});
  void publishClock(std::int64_t t_ns);
  // Waits for the acknowledgements of t (those in `except` aside), driving the local participants meanwhile;
  // re-publishes t, applies the timeout policy.
  void awaitAcks(std::int64_t t_ns, const std::vector<std::string>& except);
  // Overlap (if `overlap`, this tick): the local participants that take their inputs of t here and run the rest of t
  // on the helper thread.
  std::vector<std::string> handOverIndependent(std::int64_t t_ns, bool overlap);
  // Whether one of the node's publishers' topics is one the coordinator's node subscribes to (cached by generation).
  bool feedsCoordinator(const std::string& name, Node& n);
  // The tick the helper thread may still be running: waits for it and for every acknowledgement of it.
  void finishPendingTick();

  Node& node_;
  LockstepOptions options_;
  std::shared_ptr<PublisherBase> clock_pub_;
  std::shared_ptr<SubscriptionBase> ack_sub_;
  // ack_sub_'s callback reaches the coordinator through this: the node keeps the subscription, and a participant
  // on another thread may still publish an ack while the coordinator goes (the destructor clears it, under its lock).
  struct AckGate {
    std::mutex mutex;
    LockstepCoordinator* coordinator = nullptr;
  };
  std::shared_ptr<AckGate> ack_gate_ = std::make_shared<AckGate>();
  int ack_listener_ = -1;           // Context::addLockstepAckListener: the acks of driven nodes
  std::vector<std::string> order_;  // participants in list order
  mutable std::mutex mutex_;
  // Woken by acks and by work queued for a driven participant.
  std::shared_ptr<Notifier> wake_ = std::make_shared<Notifier>();
  std::set<std::string> driven_;  // the local participants set to driven (step()'s thread only)
  std::map<std::string, Participant> participants_;
  std::vector<LockstepLoss> losses_;
  std::chrono::steady_clock::time_point last_graph_check_{};
  std::int64_t now_ns_ = 0;
  std::uint64_t ticks_ = 0;
  // Overlap (step()'s thread only, but overlap_).
  class Helper;
  std::unique_ptr<Helper> helper_;
  std::atomic<bool> overlap_{true};
  LockstepOverlapChooser chooser_;
  std::int64_t pending_tick_ = -1;  // handed to the helper, not yet known complete
  struct Feeds {
    std::uint64_t generation = ~0ULL, coordinator_generation = ~0ULL;
    bool feeds = true;
  };
  std::map<std::string, Feeds> feeds_;
  std::set<std::string> coordinator_topics_;
  std::uint64_t coordinator_topics_generation_ = ~0ULL;
};

}  // namespace ironflight::framework
