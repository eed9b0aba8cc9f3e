// Lockstep: a plant (coordinator) and a controller in separate DDS
// participants run a closed loop on simulated time. The trajectory must be
// bit-identical run to run, idle or loaded, and equal to the same loop
// computed without middleware (no sample lost or late).
#include <gtest/gtest.h>

#include <geometry_msgs/msg/PoseStampedPubSubTypes.h>

#include <atomic>
#include <cstring>
#include <cmath>
#include <thread>

#include "ironflight/framework/lockstep.hpp"
#include "ironflight/framework/node.hpp"
#include "test_support.hpp"

using namespace ironflight::framework;
using ironflight::framework::testing::isolatedOptions;
using ironflight::framework::testing::SpinThread;
using Pose = geometry_msgs::msg::PoseStamped;
using PosePST = geometry_msgs::msg::PoseStampedPubSubType;

namespace {
constexpr std::int64_t kDt = 1000000;         // 1 ms plant step
constexpr std::int64_t kPeriod = 5000000;     // 200 Hz controller
constexpr int kTicks = 1500;

double control(double x, double t) { return -2.0 * x + 0.3 * std::sin(7.0 * t); }

Pose stamped(double value, std::int64_t t) {
  Pose p;
  p.header().stamp().sec(static_cast<std::int32_t>(t / 1000000000));
  p.header().stamp().nanosec(static_cast<std::uint32_t>(t % 1000000000));
  p.pose().position().x(value);
  return p;
}

// The controller component: caches its input, computes in its timer.
class Controller {
 public:
  explicit Controller(Context& ctx) : node_(ctx, "controller", lockstepOptions()) {
    cmd_ = node_.createPublisher<PosePST>("/command", QosProfile{}.reliable().keepLast(10));
    state_ = node_.createSubscription<PosePST>("/state", QosProfile{}.reliable().keepLast(10),
                                               [this](const Pose& p) { x_ = p.pose().position().x(); });
    timer_ = node_.createTimer(std::chrono::nanoseconds(kPeriod), [this] {
      const std::int64_t t = node_.clock().nowNs();
      cmd_->publish(stamped(control(x_, static_cast<double>(t) * 1e-9), t));
    });
  }
  Node& node() { return node_; }

 private:
  static NodeOptions lockstepOptions() {
    NodeOptions o;
    o.lockstep = true;
    return o;
  }
  Node node_;
  double x_ = 0.0;
  std::shared_ptr<Publisher<PosePST>> cmd_;
  std::shared_ptr<Subscription<PosePST>> state_;
  std::shared_ptr<Timer> timer_;
};

std::vector<double> flyOverDds(bool loaded) {
  std::atomic<bool> stop_load{false};
  std::vector<std::thread> load;
  if (loaded)
    for (int i = 0; i < 3; ++i)
      load.emplace_back([&stop_load, i] {
        volatile double sink = 0;
        while (!stop_load) sink = sink + std::sqrt(static_cast<double>(i) + sink);
      });

  Context plant_ctx(isolatedOptions("plant"));
  Context ctrl_ctx(isolatedOptions("controller"));
  Controller controller(ctrl_ctx);
  Executor ctrl_exec;
  ctrl_exec.add(controller.node());
  SpinThread spin(ctrl_exec);

  Node plant(plant_ctx, "plant");
  double u = 0.0;
  auto state_pub = plant.createPublisher<PosePST>("/state", QosProfile{}.reliable().keepLast(10));
  auto cmd_sub = plant.createSubscription<PosePST>("/command", QosProfile{}.reliable().keepLast(10),
                                                   [&](const Pose& p) { u = p.pose().position().x(); });
  Executor plant_exec;
  plant_exec.add(plant);
  LockstepCoordinator coordinator(plant, {"/controller"});
  EXPECT_TRUE(ironflight::framework::testing::eventually([&] { return state_pub->matchedSubscriptions() == 1; }));

  double x = 1.0;
  state_pub->publish(stamped(x, 0));
  std::vector<double> trajectory;
  for (int k = 1; k <= kTicks; ++k) {
    const std::int64_t t = k * kDt;
    coordinator.step(t);      // the controller has done its work for t
    plant_exec.spinSome();    // its command is here (FIFO per participant)
    x += 1e-3 * u;
    state_pub->publish(stamped(x, t));
    trajectory.push_back(x);
  }
  stop_load = true;
  for (auto& th : load) th.join();
  return trajectory;
}

std::vector<double> flyWithoutMiddleware() {
  double x = 1.0, u = 0.0, x_seen = 1.0;
  bool armed = false;
  std::int64_t next = 0;
  std::vector<double> trajectory;
  for (int k = 1; k <= kTicks; ++k) {
    const std::int64_t t = k * kDt;
    if (!armed) {  // the framework's timers arm on their first tick
      armed = true;
      next = t + kPeriod;
    } else if (t >= next) {
      next += kPeriod;
      u = control(x_seen, static_cast<double>(t) * 1e-9);
    }
    x += 1e-3 * u;
    x_seen = x;
    trajectory.push_back(x);
  }
  return trajectory;
}
}  // namespace

TEST(Lockstep, ClosedLoopIsBitIdenticalIdleOrLoadedAndLosesNothing) {
  const auto reference = flyWithoutMiddleware();
  const auto idle = flyOverDds(false);
  const auto loaded = flyOverDds(true);
  ASSERT_EQ(idle.size(), reference.size());
  ASSERT_EQ(loaded.size(), reference.size());
  for (std::size_t i = 0; i < reference.size(); ++i) {
    ASSERT_EQ(std::memcmp(&idle[i], &loaded[i], sizeof(double)), 0) << "idle and loaded runs differ at tick " << i;
    ASSERT_EQ(std::memcmp(&idle[i], &reference[i], sizeof(double)), 0) << "DDS run differs from reference at tick " << i;
  }
  EXPECT_NE(reference.front(), reference.back());  // the loop did something
}

TEST(Lockstep, MissingParticipantIsReportedByName) {
  Context ctx(isolatedOptions());
  Node plant(ctx, "plant");
  LockstepCoordinator coordinator(plant, {"/ghost"}, std::chrono::milliseconds(300));
  try {
    coordinator.step(kDt);
    FAIL() << "expected a LockstepError";
  } catch (const LockstepError& e) {
    EXPECT_NE(std::string(e.what()).find("/ghost"), std::string::npos) << e.what();
  }
}
