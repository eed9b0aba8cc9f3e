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

// Latest simulated time received on /clock for one context.
class SimTime {
 public:
  std::int64_t nowNs() const { return now_ns_.load(); }
  bool started() const { return started_.load(); }
  void set(std::int64_t ns);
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
  Clock() = default;
  Clock(Kind kind, std::shared_ptr<SimTime> sim) : kind_(kind), sim_(std::move(sim)) {}

  Kind kind() const { return kind_; }
  bool isSimulated() const { return kind_ == Kind::Ros && sim_ != nullptr; }
  std::int64_t nowNs() const;
  double nowSeconds() const { return static_cast<double>(nowNs()) * 1e-9; }

  static std::int64_t systemNowNs();
  static std::int64_t steadyNowNs();

 private:
  Kind kind_ = Kind::System;
  std::shared_ptr<SimTime> sim_;
};

}  // namespace ironflight::framework
