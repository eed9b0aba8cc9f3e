// Clocks, as rclcpp's: system time, steady time, and ROS time, which follows
// /clock (rosgraph_msgs/Clock) when the node's use_sim_time is set.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

namespace ironflight::framework {

class Notifier;

// Latest simulated time received on /clock for one node (each use_sim_time node has its own).
class SimTime {
 public:
  // The latest /clock time [ns]; 0 until the first /clock (started() tells it apart from a real time of 0).
  std::int64_t nowNs() const { return now_ns_.load(); }
  bool started() const { return started_.load(); }
  // Sets the time (from the node's /clock callback) and notifies every registered waiter still alive.
  void set(std::int64_t ns);
  // Registers a notifier woken on every set(), held weakly. Unused so far: executors wake on /clock's own sample.
  void addWaiter(const std::weak_ptr<Notifier>& n);

 private:
  std::atomic<std::int64_t> now_ns_{0};
  std::atomic<bool> started_{false};
  std::mutex mutex_;
  std::vector<std::weak_ptr<Notifier>> waiters_;
};

class Clock {
 public:
  enum class Kind { System, Steady, Ros };
  // Default: system time. A Ros clock with a SimTime follows /clock; without one it reads system time, as rclcpp's.
  Clock() = default;
  Clock(Kind kind, std::shared_ptr<SimTime> sim) : kind_(kind), sim_(std::move(sim)) {}

  // isSimulated(): the time comes from /clock (the Ros clock of a use_sim_time or lockstep node).
  Kind kind() const { return kind_; }
  bool isSimulated() const { return kind_ == Kind::Ros && sim_ != nullptr; }
  // Now [ns]: since the epoch (System, Ros without a SimTime), monotonic (Steady), or simulated (0 before /clock).
  std::int64_t nowNs() const;
  double nowSeconds() const { return static_cast<double>(nowNs()) * 1e-9; }

  // std::chrono::system_clock's and steady_clock's now [ns since their epochs], whatever a clock's kind.
  static std::int64_t systemNowNs();
  static std::int64_t steadyNowNs();

 private:
  Kind kind_ = Kind::System;
  std::shared_ptr<SimTime> sim_;
};

}  // namespace ironflight::framework
