// Executors: where callbacks run. DDS listeners only mark an entity ready and
// wake the executor; the executor's thread(s) take the samples and call the
// user's callbacks, as rclcpp's executors do. One entity's callbacks never
// run concurrently with each other, even on the multi-threaded executor.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace ironflight::framework {

class Node;

// Something with work to do when it is ready (a subscription with samples, a
// service with requests, a due timer).
class Executable {
 public:
  virtual ~Executable() = default;
  // Runs the pending work; returns whether anything was done.
  virtual bool execute() = 0;
  // Timers: time of the next run on the wall clock, if any (for waiting).
  virtual bool nextWallDeadline(std::chrono::steady_clock::time_point*) const { return false; }
  // Timers: whether a run is due now (executors check it after the ready queue, on every pass).
  virtual bool isDue() const { return false; }

  std::atomic<bool> queued{false};
  std::mutex execution_mutex;
};

// Wakes an executor; shared by every node it spins.
class Notifier {
 public:
  // Bumps the generation and wakes every waiting executor thread; callable from any thread.
  void notify();
  // Waits until notified after `seen` or until the deadline; returns the new generation.
  std::uint64_t waitUntil(std::uint64_t seen, std::chrono::steady_clock::time_point deadline);
  // Increases with each notify(): read it before looking for work, then waitUntil() it changes (no lost wake-up).
  std::uint64_t generation() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::uint64_t generation_ = 0;
};

// A node's queue of ready entities.
class CallbackQueue {
 public:
  // Empty, and without a notifier until an executor adds the node.
  CallbackQueue();
  // Queues the entity unless it is already queued, and notifies the executor; callable from any thread.
  void push(const std::shared_ptr<Executable>& e) { push(e, e.get()); }
  // From a listener that must not own the entity: `raw` is alive meanwhile.
  void push(const std::weak_ptr<Executable>& e, Executable* raw);
  // The oldest queued entity still alive (its queued flag cleared), or nullptr when none is left.
  std::shared_ptr<Executable> pop();
  // No entity queued (lockstep: nothing left for the current tick's ack).
  bool empty() const;
  // Set by Executor::add, cleared by remove(); notifies at once when entities are already queued.
  void setNotifier(std::shared_ptr<Notifier> n);
  std::shared_ptr<Notifier> notifier() const;

 private:
  mutable std::mutex mutex_;
  std::deque<std::weak_ptr<Executable>> ready_;
  std::shared_ptr<Notifier> notifier_;
};

// One executor pass over one node, in the order Executor::runOne keeps: its queued entities (data first), then its
// due timers. Each callback is counted as the node's work in flight and, for a lockstep node, runs under its
// lockstep callback lock (none runs if another thread holds it). Return whether anything ran. Used by executors and
// by a lockstep coordinator that runs a node of its own process (Node::runDrivenWork).
bool runReadyEntities(Node& node);
bool runDueTimers(Node& node);

class Executor {
 public:
  // threads = 1: single-threaded executor; > 1: multi-threaded.
  explicit Executor(int threads = 1);
  ~Executor();

  // The executor drains the node's queue and polls its timers until remove(); adding twice is a no-op. Not owned: the
  // node must be removed (or the executor no longer spun) before it is destroyed.
  void add(Node& node);
  void remove(Node& node);

  // Runs every callback that is ready now (and due timers); returns how many ran.
  int spinSome();
  // Runs callbacks until cancel() (from a callback or another thread).
  void spin();
  // Runs callbacks until pred() holds or the timeout passes; returns pred().
  bool spinUntil(const std::function<bool()>& pred, std::chrono::nanoseconds timeout);
  // Stops spin() on every thread (also when called before it) and makes a running spinUntil() return pred().
  void cancel();

 private:
  bool runOne();
  std::chrono::steady_clock::time_point nextWake(std::chrono::steady_clock::time_point limit);
  void worker();

  int threads_;
  std::shared_ptr<Notifier> notifier_;
  std::shared_ptr<const std::vector<Node*>> nodeList();
  std::mutex nodes_mutex_;
  std::vector<Node*> nodes_;
  std::shared_ptr<const std::vector<Node*>> nodes_snapshot_;  // rebuilt on add/remove
  std::atomic<bool> cancelled_{false};
};

}  // namespace ironflight::framework
