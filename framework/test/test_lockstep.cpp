// Lockstep: a plant (coordinator) and a controller run a closed loop on
// simulated time, in separate DDS participants or in one process (the fast
// path). The trajectory must be bit-identical run to run, idle or loaded, and
// equal to the same loop computed without middleware (no sample lost or late).
// Faults: a participant that is destroyed (node or whole DDS participant)
// or that stops acknowledging (drop policy) is dropped and the others still
// get every tick; a stalled node runs nothing but keeps simulated time going.
#include <gtest/gtest.h>

#include <geometry_msgs/msg/PoseStampedPubSubTypes.h>
#include <ironflight_msgs/msg/HeartbeatPubSubTypes.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <mutex>
#include <set>
#include <thread>

#include "ironflight/framework/lifecycle_node.hpp"
#include "ironflight/framework/lockstep.hpp"
#include "ironflight/framework/node.hpp"
#include "test_support.hpp"

using namespace ironflight::framework;
using ironflight::framework::testing::eventually;
using ironflight::framework::testing::inGraph;
using ironflight::framework::testing::isolatedOptions;
using ironflight::framework::testing::lockstepNodeOptions;
using ironflight::framework::testing::SpinThread;
using Pose = geometry_msgs::msg::PoseStamped;
using PosePST = geometry_msgs::msg::PoseStampedPubSubType;

namespace {
constexpr std::int64_t kDt = 1000000;      // 1 ms plant step
constexpr std::int64_t kPeriod = 5000000;  // 200 Hz controller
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
  // `work`: wall time the timer callback takes before publishing (a slow
  // computation such as the MPC), so that another executor thread runs meanwhile.
  explicit Controller(Context& ctx, std::chrono::microseconds work = std::chrono::microseconds(0))
      : node_(ctx, "controller", lockstepNodeOptions()), work_(work) {
    cmd_ = node_.createPublisher<PosePST>("/command", QosProfile{}.reliable().keepLast(10));
    state_ = node_.createSubscription<PosePST>("/state", QosProfile{}.reliable().keepLast(10),
                                               [this](const Pose& p) { x_ = p.pose().position().x(); });
    timer_ = node_.createTimer(std::chrono::nanoseconds(kPeriod), [this] {
      const std::int64_t t = node_.clock().nowNs();
      {
        std::lock_guard<std::mutex> lock(threads_mutex_);
        threads_.insert(std::this_thread::get_id());
      }
      if (work_.count() > 0) std::this_thread::sleep_for(work_);
      cmd_->publish(stamped(control(x_, static_cast<double>(t) * 1e-9), t));
    });
  }
  Node& node() { return node_; }
  // The threads its timer ran on.
  std::set<std::thread::id> timerThreads() {
    std::lock_guard<std::mutex> lock(threads_mutex_);
    return threads_;
  }

 private:
  std::mutex threads_mutex_;
  std::set<std::thread::id> threads_;
  Node node_;
  std::chrono::microseconds work_;
  double x_ = 0.0;
  std::shared_ptr<Publisher<PosePST>> cmd_;
  std::shared_ptr<Subscription<PosePST>> state_;
  std::shared_ptr<Timer> timer_;
};

// `controller_threads` executor threads for the controller, whose timer
// callback takes `work` of wall time.
// In one process (`one_process`): plant and controller share a Context, and
// the coordinator runs the controller's ticks on its own thread (the fast
// path); *timer_threads gets the threads the controller's timer ran on.
struct FlyOptions {
  bool loaded = false;
  int controller_threads = 1;
  std::chrono::microseconds work{0};
  bool one_process = false;
  std::set<std::thread::id>* timer_threads = nullptr;
};

std::vector<double> fly(const FlyOptions& o);

std::vector<double> flyOverDds(bool loaded, int controller_threads = 1,
                               std::chrono::microseconds work = std::chrono::microseconds(0)) {
  FlyOptions o;
  o.loaded = loaded;
  o.controller_threads = controller_threads;
  o.work = work;
  return fly(o);
}

std::vector<double> fly(const FlyOptions& o) {
  const bool loaded = o.loaded;
  std::atomic<bool> stop_load{false};
  std::vector<std::thread> load;
  if (loaded)
    for (int i = 0; i < 3; ++i)
      load.emplace_back([&stop_load, i] {
        volatile double sink = 0;
        while (!stop_load) sink = sink + std::sqrt(static_cast<double>(i) + sink);
      });

  Context plant_ctx(isolatedOptions("plant"));
  std::optional<Context> ctrl_ctx;
  if (!o.one_process) ctrl_ctx.emplace(isolatedOptions("controller"));
  Controller controller(o.one_process ? plant_ctx : *ctrl_ctx, o.work);
  Executor ctrl_exec(o.controller_threads);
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
    coordinator.step(t);    // the controller has done its work for t
    plant_exec.spinSome();  // its command is here (FIFO per participant)
    x += 1e-3 * u;
    state_pub->publish(stamped(x, t));
    trajectory.push_back(x);
  }
  EXPECT_EQ(controller.node().driven(), o.one_process);
  coordinator.stopDriving();
  EXPECT_FALSE(controller.node().driven());
  if (o.timer_threads) *o.timer_threads = controller.timerThreads();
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
    ASSERT_EQ(std::memcmp(&idle[i], &reference[i], sizeof(double)), 0)
        << "DDS run differs from reference at tick " << i;
  }
  EXPECT_NE(reference.front(), reference.back());  // the loop did something
}

// The fast path: the controller in the plant's own process, on a two-thread
// executor that is spinning. The coordinator runs its ticks on the stepping
// thread (no executor thread runs its timer), and the trajectory is the
// reference's bit for bit, idle and loaded.
TEST(Lockstep, ParticipantsOfTheCoordinatorsProcessRunOnItsThreadBitIdentically) {
  const auto reference = flyWithoutMiddleware();
  for (const bool loaded : {false, true}) {
    FlyOptions o;
    o.loaded = loaded;
    o.controller_threads = 2;
    o.one_process = true;
    std::set<std::thread::id> threads;
    o.timer_threads = &threads;
    const auto run = fly(o);
    ASSERT_EQ(run.size(), reference.size());
    for (std::size_t i = 0; i < reference.size(); ++i)
      ASSERT_EQ(std::memcmp(&run[i], &reference[i], sizeof(double)), 0)
          << (loaded ? "loaded" : "idle") << " in-process run differs from the reference at tick " << i;
    ASSERT_EQ(threads.size(), 1u) << "the controller's timer ran on more than one thread";
    EXPECT_EQ(*threads.begin(), std::this_thread::get_id()) << "the timer ran on an executor thread";
  }
}

// Both cores: a plant, an estimator (reads the plant's /state, publishes /estimate; sends the plant nothing) and a
// controller (reads /estimate, commands the plant). The estimator's 300 us of work per tick gives the plant time to
// publish the state of t + dt while it still works on t.
enum class EstimatorLayout { OtherParticipant, OneProcessSerial, OneProcessOverlap, OneProcessSwitching };
struct EstimatorRun {
  std::vector<double> trajectory;
  std::set<std::thread::id> estimator_threads, controller_threads;
};

EstimatorRun flyWithEstimator(EstimatorLayout layout) {
  Context plant_ctx(isolatedOptions("plant"));
  std::optional<Context> estimator_ctx;
  if (layout == EstimatorLayout::OtherParticipant) estimator_ctx.emplace(isolatedOptions("estimator"));
  EstimatorRun run;
  std::mutex threads_mutex;
  Node estimator(estimator_ctx ? *estimator_ctx : plant_ctx, "estimator", lockstepNodeOptions());
  double x_seen = 1.0, x_estimate = 1.0;
  auto estimate_pub = estimator.createPublisher<PosePST>("/estimate", QosProfile{}.reliable().keepLast(10));
  auto state_sub = estimator.createSubscription<PosePST>("/state", QosProfile{}.reliable().keepLast(10),
                                                         [&](const Pose& p) { x_seen = p.pose().position().x(); });
  auto estimator_timer = estimator.createTimer(std::chrono::nanoseconds(kDt), [&] {
    const std::int64_t t = estimator.clock().nowNs();
    {
      std::lock_guard<std::mutex> lock(threads_mutex);
      run.estimator_threads.insert(std::this_thread::get_id());
    }
    std::this_thread::sleep_for(std::chrono::microseconds(300));
    x_estimate = 0.6 * x_estimate + 0.4 * x_seen;
    estimate_pub->publish(stamped(x_estimate, t));
  });
  Node controller(plant_ctx, "controller", lockstepNodeOptions());
  double x_estimated = 1.0;
  auto command_pub = controller.createPublisher<PosePST>("/command", QosProfile{}.reliable().keepLast(10));
  auto estimate_sub = controller.createSubscription<PosePST>(
      "/estimate", QosProfile{}.reliable().keepLast(10), [&](const Pose& p) { x_estimated = p.pose().position().x(); });
  auto controller_timer = controller.createTimer(std::chrono::nanoseconds(kPeriod), [&] {
    const std::int64_t t = controller.clock().nowNs();
    {
      std::lock_guard<std::mutex> lock(threads_mutex);
      run.controller_threads.insert(std::this_thread::get_id());
    }
    command_pub->publish(stamped(control(x_estimated, static_cast<double>(t) * 1e-9), t));
  });
  Executor estimator_exec, controller_exec;
  estimator_exec.add(estimator);
  controller_exec.add(controller);
  SpinThread spin_estimator(estimator_exec), spin_controller(controller_exec);

  Node plant(plant_ctx, "plant");
  double u = 0.0;
  auto state_pub = plant.createPublisher<PosePST>("/state", QosProfile{}.reliable().keepLast(10));
  auto cmd_sub = plant.createSubscription<PosePST>(
      "/command", QosProfile{}.reliable().keepLast(10), [&](const Pose& p) { u = p.pose().position().x(); },
      CallbackThread::Middleware);
  LockstepOptions options;
  options.overlap = layout == EstimatorLayout::OneProcessOverlap || layout == EstimatorLayout::OneProcessSwitching;
  if (layout ==
      EstimatorLayout::OneProcessSwitching) {  // probes of 40 ticks, 80 more each way: switches within the run
    options.overlap_probe_ticks = 40;
    options.overlap_exploit_ticks = 80;
  }
  LockstepCoordinator coordinator(plant, {"/estimator", "/controller"}, options);
  EXPECT_TRUE(eventually([&] {
    return state_pub->matchedSubscriptions() == 1 && estimate_pub->matchedSubscriptions() == 1 &&
           command_pub->matchedSubscriptions() == 1;
  }));
  double x = 1.0;
  state_pub->publish(stamped(x, 0));
  for (int k = 1; k <= 600; ++k) {
    const std::int64_t t = k * kDt;
    coordinator.step(t);  // the controller's command of t is in; the estimator may still work on t
    x += 1e-3 * u;
    state_pub->publish(stamped(x, t));
    run.trajectory.push_back(x);
  }
  coordinator.stopDriving();
  return run;
}

// The estimator runs beside the plant's integration on the helper thread, the controller (which commands the plant)
// on the stepping thread, and the trajectory is that of the serial run and of the estimator in another participant,
// bit for bit. It fails when the estimator takes its inputs on the helper thread: the state of t + dt is then often
// in its reader already.
TEST(Lockstep, ParticipantsThatSendTheCoordinatorNothingRunBesideItBitIdentically) {
  const EstimatorRun remote = flyWithEstimator(EstimatorLayout::OtherParticipant);
  const EstimatorRun serial = flyWithEstimator(EstimatorLayout::OneProcessSerial);
  const EstimatorRun overlap = flyWithEstimator(EstimatorLayout::OneProcessOverlap);
  const EstimatorRun switching = flyWithEstimator(EstimatorLayout::OneProcessSwitching);
  ASSERT_EQ(remote.trajectory.size(), 600u);
  for (const auto* run : {&serial, &overlap, &switching}) {
    const char* what = run == &serial ? "serial" : run == &overlap ? "overlapped" : "switching";
    ASSERT_EQ(run->trajectory.size(), remote.trajectory.size());
    for (std::size_t i = 0; i < remote.trajectory.size(); ++i)
      ASSERT_EQ(std::memcmp(&run->trajectory[i], &remote.trajectory[i], sizeof(double)), 0)
          << what << " run differs from the two-participant run at tick " << i;
  }
  EXPECT_NE(remote.trajectory.front(), remote.trajectory.back());
  const auto me = std::this_thread::get_id();
  EXPECT_EQ(serial.estimator_threads, std::set<std::thread::id>{me});
  EXPECT_EQ(overlap.controller_threads, std::set<std::thread::id>{me}) << "the controller feeds the plant";
  EXPECT_GE(overlap.estimator_threads.size() - overlap.estimator_threads.count(me), 1u)
      << "the estimator never ran on the helper thread";
  EXPECT_EQ(switching.estimator_threads.count(me), 1u) << "the serial probes run the estimator on the stepping thread";
  EXPECT_GE(switching.estimator_threads.size(), 2u) << "the overlapped probes run it on the helper";
}

// The chooser probes both ways and keeps the one whose probe took less wall time, then probes again.
TEST(Lockstep, OverlapChooserKeepsTheFasterWayAndProbesAgain) {
  using namespace std::chrono;
  for (const bool overlap_faster : {true, false}) {
    LockstepOverlapChooser chooser(10, 30);
    auto now = steady_clock::time_point{};
    std::vector<bool> ways;
    for (int k = 0; k < 100; ++k) {
      const bool overlapped = chooser.next(now);
      ways.push_back(overlapped);
      now += microseconds(overlapped == overlap_faster ? 100 : 150);  // the tick's wall time
    }
    for (int k = 0; k < 10; ++k) EXPECT_TRUE(ways[k]) << "tick " << k << ": the first probe overlaps";
    for (int k = 10; k < 20; ++k) EXPECT_FALSE(ways[k]) << "tick " << k << ": the second probe is serial";
    for (int k = 20; k < 50; ++k) EXPECT_EQ(ways[k], overlap_faster) << "tick " << k << ": the faster way";
    for (int k = 50; k < 60; ++k) EXPECT_TRUE(ways[k]) << "tick " << k << ": probing again";
    EXPECT_NEAR(chooser.overlappedProbeSeconds(), overlap_faster ? 1e-3 : 1.5e-3, 1e-9);
    EXPECT_NEAR(chooser.serialProbeSeconds(), overlap_faster ? 1.5e-3 : 1e-3, 1e-9);
  }
  EXPECT_THROW(LockstepOverlapChooser(0, 10), std::invalid_argument);
}

// A multi-threaded executor (the launcher's has two threads) must not
// acknowledge a tick while another of its threads still runs the node's
// callback for it: the coordinator would step on before the command is out.
TEST(Lockstep, MultiThreadedExecutorAcknowledgesOnlyAfterASlowCallbackFinished) {
  const auto reference = flyWithoutMiddleware();
  const auto run = flyOverDds(false, 2, std::chrono::microseconds(3000));
  ASSERT_EQ(run.size(), reference.size());
  for (std::size_t i = 0; i < reference.size(); ++i)
    ASSERT_EQ(std::memcmp(&run[i], &reference[i], sizeof(double)), 0)
        << "two executor threads and a 3 ms callback: the run differs from the reference at tick " << i;
}

// Two lockstep nodes in one process, one feeding the other, whose timers fire
// on the same ticks, each on its own executor (so they race freely): the
// consumer must see the producer's output of the previous tick, never the
// current one, whichever thread gets there first (docs/architecture.md). A
// 300 us pause before the consumer reads its input gives the producer ample
// time to publish first; before the tick tags, it did so in most ticks.
TEST(Lockstep, NodesOfOneProcessSeeEachOthersOutputsOfThePreviousTickOnly) {
  Context ctx(isolatedOptions("chain"));
  Node producer(ctx, "producer", lockstepNodeOptions()), consumer(ctx, "consumer", lockstepNodeOptions());
  auto estimate = producer.createPublisher<PosePST>("/estimate", QosProfile{}.reliable().keepLast(10));
  auto producer_timer = producer.createTimer(std::chrono::nanoseconds(kDt), [&] {
    const std::int64_t t = producer.clock().nowNs();
    estimate->publish(stamped(static_cast<double>(t), t));
  });
  std::atomic<std::int64_t> seen_stamp{-1};
  auto estimate_sub =
      consumer.createSubscription<PosePST>("/estimate", QosProfile{}.reliable().keepLast(10), [&](const Pose& p) {
        seen_stamp = static_cast<std::int64_t>(p.header().stamp().sec()) * 1000000000LL + p.header().stamp().nanosec();
      });
  std::mutex lags_mutex;
  std::vector<std::int64_t> lags;  // tick minus the stamp of the input used, per consumer tick
  auto consumer_timer = consumer.createTimer(std::chrono::nanoseconds(kDt), [&] {
    const std::int64_t t = consumer.clock().nowNs();
    std::this_thread::sleep_for(std::chrono::microseconds(300));
    const std::int64_t s = seen_stamp.load();
    std::lock_guard<std::mutex> lock(lags_mutex);
    if (s >= 0) lags.push_back(t - s);
  });
  Executor producer_exec, consumer_exec;
  producer_exec.add(producer);
  consumer_exec.add(consumer);
  SpinThread spin_producer(producer_exec), spin_consumer(consumer_exec);

  Node plant(ctx, "plant");
  LockstepCoordinator coordinator(plant, {"/producer", "/consumer"});
  ASSERT_TRUE(eventually([&] { return estimate->matchedSubscriptions() == 1; }));
  for (int k = 1; k <= 300; ++k) coordinator.step(k * kDt);

  std::lock_guard<std::mutex> lock(lags_mutex);
  ASSERT_GT(lags.size(), 250u);
  int same_tick = 0, other = 0;
  for (const auto lag : lags) {
    same_tick += lag == 0;
    other += lag != 0 && lag != kDt;
  }
  EXPECT_EQ(same_tick, 0) << "ticks whose input came from the same tick, of " << lags.size();
  EXPECT_EQ(other, 0) << "ticks whose input was older than the previous tick, of " << lags.size();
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

// ---- participants that go away ------------------------------------------------

namespace {

// A lockstep participant whose work is a timer at the tick period: it records
// the simulated time of every run, so a skipped tick shows as a gap.
class TickRecorder {
 public:
  TickRecorder(Context& ctx, const std::string& name) : node_(ctx, name, lockstepNodeOptions()) {
    timer_ = node_.createTimer(std::chrono::nanoseconds(kDt), [this] {
      std::lock_guard<std::mutex> lock(mutex_);
      runs_.push_back(node_.clock().nowNs());
    });
    exec_.add(node_);
    startSpinning();
  }
  ~TickRecorder() { stopSpinning(); }
  void startSpinning() { spin_ = std::make_unique<SpinThread>(exec_); }
  void stopSpinning() { spin_.reset(); }  // the node stays in the graph but stops acknowledging
  std::vector<std::int64_t> runs() {
    std::lock_guard<std::mutex> lock(mutex_);
    return runs_;
  }

 private:
  Node node_;
  std::shared_ptr<Timer> timer_;
  std::mutex mutex_;
  std::vector<std::int64_t> runs_;
  Executor exec_;
  std::unique_ptr<SpinThread> spin_;
};

// The timer armed on the first tick it saw and ran on every tick from the
// next one (or from `first`, if later) to `last`: no tick skipped.
void expectEveryTick(const std::vector<std::int64_t>& all_runs, std::int64_t last, std::int64_t first = 0) {
  std::vector<std::int64_t> runs;
  for (const auto t : all_runs)
    if (t >= first) runs.push_back(t);
  ASSERT_FALSE(runs.empty());
  if (first > 0) {
    EXPECT_EQ(runs.front(), first) << "no run at the first tick checked";
  }
  for (std::size_t i = 1; i < runs.size(); ++i)
    ASSERT_EQ(runs[i] - runs[i - 1], kDt) << "tick skipped or repeated after t = " << runs[i - 1];
  EXPECT_EQ(runs.back(), last);
}

enum class Loss { NodeDestroyed, ParticipantDestroyed };

void destroyedParticipantIsDropped(Loss loss) {
  Context plant_ctx(isolatedOptions("plant"));
  Context survivor_ctx(isolatedOptions("survivor"));
  auto victim_ctx = std::make_unique<Context>(isolatedOptions("victim"));
  TickRecorder survivor(survivor_ctx, "survivor");
  auto victim = std::make_unique<TickRecorder>(*victim_ctx, "victim");
  Node plant(plant_ctx, "plant");
  // Stop policy with a timeout far above the bound asserted below: only the
  // graph can have let the loop go on.
  LockstepCoordinator coordinator(plant, {"/survivor", "/victim"}, std::chrono::milliseconds(20000));
  ASSERT_TRUE(eventually([&] { return inGraph(plant_ctx, "/survivor") && inGraph(plant_ctx, "/victim"); }));

  constexpr int kTicks = 600, kLossAt = 200;
  double slowest_after_loss = 0.0;
  for (int k = 1; k <= kTicks; ++k) {
    if (k == kLossAt + 1) {
      victim.reset();  // stops its executor, destroys its node
      if (loss == Loss::ParticipantDestroyed) victim_ctx.reset();
    }
    const auto wall0 = std::chrono::steady_clock::now();
    ASSERT_NO_THROW(coordinator.step(k * kDt)) << "at tick " << k;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    if (k > kLossAt) slowest_after_loss = std::max(slowest_after_loss, wall);
  }
  EXPECT_EQ(coordinator.ticks(), static_cast<std::uint64_t>(kTicks));
  EXPECT_LT(slowest_after_loss, 2.0) << "the loss was noticed by the timeout, not the graph";
  std::cout << "[ figure   ] " << (loss == Loss::NodeDestroyed ? "node" : "DDS participant")
            << " destroyed: slowest step after the loss " << slowest_after_loss * 1e3 << " ms wall" << std::endl;
  const auto losses = coordinator.losses();
  ASSERT_EQ(losses.size(), 1u);
  EXPECT_EQ(coordinator.lossCount(), 1u);
  EXPECT_EQ(losses[0].node, "/victim");
  EXPECT_EQ(losses[0].reason, LockstepLoss::Reason::LeftGraph);
  EXPECT_GT(losses[0].t_ns, kLossAt * kDt);
  EXPECT_EQ(coordinator.lostParticipants(), std::vector<std::string>{"/victim"});
  ASSERT_TRUE(eventually([&] { return survivor.runs().size() >= static_cast<std::size_t>(kTicks - 1); }));
  expectEveryTick(survivor.runs(), kTicks * kDt);

  // The same name comes back: once it acknowledges, it is waited for again
  // (seen here as a second, timeout-free loss when it is destroyed again).
  if (!victim_ctx) victim_ctx = std::make_unique<Context>(isolatedOptions("victim2"));
  victim = std::make_unique<TickRecorder>(*victim_ctx, "victim");
  int k = kTicks;
  const auto back_by = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!coordinator.lostParticipants().empty() && std::chrono::steady_clock::now() < back_by)
    coordinator.step(++k * kDt);
  ASSERT_TRUE(coordinator.lostParticipants().empty()) << "the returning /victim was not taken back";
  const int back_at = k;
  for (int i = 0; i < 50; ++i) coordinator.step(++k * kDt);
  ASSERT_TRUE(eventually([&] { return !victim->runs().empty() && victim->runs().back() == k * kDt; }))
      << "the returning /victim did not get every tick after it was taken back";
  // Before it was taken back nothing waited for it: its /clock reader may
  // have matched before the coordinator saw its acks, and then it could take
  // two ticks in one go (and skip a run). Every tick is owed from the first
  // step that certainly waited for it.
  expectEveryTick(victim->runs(), k * kDt, (back_at + 1) * kDt);
  EXPECT_LE(victim->runs().front(), (back_at + 1) * kDt);
  victim.reset();
  for (int i = 0; i < 50; ++i) coordinator.step(++k * kDt);
  EXPECT_EQ(coordinator.lossCount(), 2u);
  EXPECT_EQ(coordinator.lostParticipants(), std::vector<std::string>{"/victim"});
  ASSERT_TRUE(eventually([&] { return survivor.runs().back() == k * kDt; }));
  expectEveryTick(survivor.runs(), k * kDt);
}

}  // namespace

TEST(LockstepFaults, DestroyedNodeIsDroppedAndTheOtherParticipantGetsEveryTick) {
  destroyedParticipantIsDropped(Loss::NodeDestroyed);
}

TEST(LockstepFaults, DestroyedDdsParticipantIsDroppedAndTheOtherParticipantGetsEveryTick) {
  destroyedParticipantIsDropped(Loss::ParticipantDestroyed);
}

// The child's role in KilledProcessIsDroppedWhenItsLeaseExpires: a lockstep
// participant in a process of its own, spinning until it is killed. Run only
// when that test starts this binary with the domain to join.
TEST(LockstepFaults, DISABLED_ChildParticipant) {
  const char* domain = std::getenv("IRONFLIGHT_LOCKSTEP_CHILD_DOMAIN");
  if (!domain) GTEST_SKIP() << "only run as the child of KilledProcessIsDroppedWhenItsLeaseExpires";
  ContextOptions o;
  o.domain_id = std::atoi(domain);
  o.participant_name = "child";
  Context ctx(o);
  Node node(ctx, "child", lockstepNodeOptions());
  Executor exec;
  exec.add(node);
  exec.spin();  // until SIGKILL
}

namespace {
// Kills the child on every path out of the test.
struct ChildProcess {
  pid_t pid = -1;
  ~ChildProcess() { kill(); }
  void kill() {
    if (pid <= 0) return;
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    pid = -1;
  }
};
}  // namespace

// A process that is killed deletes nothing: its DDS participant leaves the
// graph when its lease (10 s, context.cpp) expires, and only then is it dropped.
TEST(LockstepFaults, KilledProcessIsDroppedWhenItsLeaseExpires) {
  Context plant_ctx(isolatedOptions("plant"));
  Context survivor_ctx(isolatedOptions("survivor"));
  TickRecorder survivor(survivor_ctx, "survivor");
  ChildProcess child;
  const std::string domain = std::to_string(plant_ctx.domainId());
  ::setenv("IRONFLIGHT_LOCKSTEP_CHILD_DOMAIN", domain.c_str(), 1);
  std::vector<std::string> args = {"test_lockstep", "--gtest_filter=LockstepFaults.DISABLED_ChildParticipant",
                                   "--gtest_also_run_disabled_tests"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  ASSERT_EQ(::posix_spawn(&child.pid, "/proc/self/exe", nullptr, nullptr, argv.data(), environ), 0);
  ::unsetenv("IRONFLIGHT_LOCKSTEP_CHILD_DOMAIN");
  Node plant(plant_ctx, "plant");
  LockstepCoordinator coordinator(plant, {"/survivor", "/child"}, std::chrono::milliseconds(30000));
  ASSERT_TRUE(eventually([&] { return inGraph(plant_ctx, "/survivor") && inGraph(plant_ctx, "/child"); },
                         std::chrono::milliseconds(20000)));
  int k = 0;
  for (; k < 200; ++k) coordinator.step((k + 1) * kDt);
  child.kill();
  const auto wall0 = std::chrono::steady_clock::now();
  ASSERT_NO_THROW(coordinator.step(++k * kDt));
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::cout << "[ figure   ] killed process dropped after " << waited << " s wall (participant lease 10 s)"
            << std::endl;
  EXPECT_LT(waited, 25.0) << "dropped by the 30 s timeout, not by the graph";
  for (int i = 0; i < 100; ++i) coordinator.step(++k * kDt);
  ASSERT_EQ(coordinator.losses().size(), 1u);
  EXPECT_EQ(coordinator.losses()[0].node, "/child");
  EXPECT_EQ(coordinator.losses()[0].reason, LockstepLoss::Reason::LeftGraph);
  EXPECT_EQ(coordinator.losses()[0].t_ns, 201 * kDt);
  ASSERT_TRUE(eventually([&] { return survivor.runs().back() == k * kDt; }));
  expectEveryTick(survivor.runs(), k * kDt);
}

TEST(LockstepFaults, DropPolicyDropsASilentParticipantAfterTheTimeoutAndTakesItBack) {
  Context plant_ctx(isolatedOptions("plant"));
  Context survivor_ctx(isolatedOptions("survivor"));
  Context silent_ctx(isolatedOptions("silent"));
  TickRecorder survivor(survivor_ctx, "survivor");
  TickRecorder silent(silent_ctx, "silent");
  Node plant(plant_ctx, "plant");
  LockstepOptions options;
  options.ack_timeout = std::chrono::milliseconds(500);
  options.on_timeout = LockstepTimeoutPolicy::Drop;
  LockstepCoordinator coordinator(plant, {"/survivor", "/silent"}, options);
  ASSERT_TRUE(eventually([&] { return inGraph(plant_ctx, "/survivor") && inGraph(plant_ctx, "/silent"); }));

  int k = 0;
  for (; k < 100; ++k) coordinator.step((k + 1) * kDt);
  silent.stopSpinning();  // alive and in the graph, but acknowledges nothing
  const auto wall0 = std::chrono::steady_clock::now();
  coordinator.step(++k * kDt);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::cout << "[ figure   ] silent participant dropped after " << waited * 1e3 << " ms wall (timeout 500 ms)"
            << std::endl;
  EXPECT_GE(waited, 0.5);
  EXPECT_LT(waited, 2.5);
  ASSERT_EQ(coordinator.losses().size(), 1u);
  EXPECT_EQ(coordinator.losses()[0].node, "/silent");
  EXPECT_EQ(coordinator.losses()[0].reason, LockstepLoss::Reason::Timeout);
  EXPECT_EQ(coordinator.losses()[0].t_ns, k * kDt);
  // Still in the graph, but not waited for: the next ticks are quick.
  const auto wall1 = std::chrono::steady_clock::now();
  for (int i = 0; i < 200; ++i) coordinator.step(++k * kDt);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - wall1).count(), 2.0);
  EXPECT_EQ(coordinator.lostParticipants(), std::vector<std::string>{"/silent"});

  // It resumes: it works through the /clock it missed, acknowledges the latest
  // tick and is waited for again.
  silent.startSpinning();
  const auto back_by = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!coordinator.lostParticipants().empty() && std::chrono::steady_clock::now() < back_by)
    coordinator.step(++k * kDt);
  ASSERT_TRUE(coordinator.lostParticipants().empty());
  for (int i = 0; i < 50; ++i) coordinator.step(++k * kDt);
  ASSERT_TRUE(eventually([&] { return silent.runs().back() == k * kDt; }));
  EXPECT_EQ(coordinator.lossCount(), 1u);
  ASSERT_TRUE(eventually([&] { return survivor.runs().back() == k * kDt; }));
  expectEveryTick(survivor.runs(), k * kDt);
}

TEST(LockstepFaults, TimeoutPolicyNamesParseAndBadOnesAreRefused) {
  EXPECT_EQ(parseLockstepTimeoutPolicy("stop"), LockstepTimeoutPolicy::Stop);
  EXPECT_EQ(parseLockstepTimeoutPolicy("drop"), LockstepTimeoutPolicy::Drop);
  EXPECT_STREQ(toString(LockstepTimeoutPolicy::Drop), "drop");
  try {
    parseLockstepTimeoutPolicy("pause");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'pause'"), std::string::npos) << e.what();
  }
}

// ---- a stalled node ------------------------------------------------------------

namespace {
// The stalled component: a lifecycle node (so it has a heartbeat) with a 5 ms
// timer on simulated time that publishes /out, and a /data subscription.
class Stallee {
 public:
  explicit Stallee(Context& ctx) : node_(ctx, "stallee", lockstepNodeOptions()) {
    const auto q = QosProfile{}.reliable().keepLast(10);
    out_ = node_.createPublisher<PosePST>("/out", q);
    data_ = node_.createSubscription<PosePST>("/data", q, [this](const Pose&) { ++data_seen_; });
    timer_ = node_.createTimer(std::chrono::nanoseconds(kPeriod), [this] {
      const std::int64_t t = node_.clock().nowNs();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        runs_.push_back(t);
      }
      out_->publish(stamped(0.0, t));
    });
    exec_.add(node_);
    spin_ = std::make_unique<SpinThread>(exec_);
  }
  ~Stallee() { spin_.reset(); }
  LifecycleNode& node() { return node_; }
  // From another thread of the component (not its executor).
  bool publishOut(std::int64_t t) { return out_->publish(stamped(0.0, t)); }
  std::vector<std::int64_t> runs() {
    std::lock_guard<std::mutex> lock(mutex_);
    return runs_;
  }
  int dataSeen() const { return data_seen_; }

 private:
  LifecycleNode node_;
  std::shared_ptr<Publisher<PosePST>> out_;
  std::shared_ptr<Subscription<PosePST>> data_;
  std::shared_ptr<Timer> timer_;
  std::mutex mutex_;
  std::vector<std::int64_t> runs_;
  std::atomic<int> data_seen_{0};
  Executor exec_;
  std::unique_ptr<SpinThread> spin_;
};
}  // namespace

TEST(LockstepFaults, StalledNodeRunsNothingButKeepsAcknowledgingAndResumes) {
  Context plant_ctx(isolatedOptions("plant"));
  Context stallee_ctx(isolatedOptions("stallee"));
  Stallee stallee(stallee_ctx);
  ASSERT_EQ(stallee.node().configure().final_state, LifecycleStateId::Inactive);
  ASSERT_EQ(stallee.node().activate().final_state, LifecycleStateId::Active);
  constexpr int kFrom = 201, kUntil = 601, kEnd = 700;  // ticks [ms]: stalled for 201..600
  stallee.node().stallDuring(kFrom * kDt, kUntil * kDt);

  Node plant(plant_ctx, "plant");
  std::atomic<int> heartbeats{0};
  std::mutex outs_mutex;
  std::vector<std::int64_t> outs;  // stamps of the stallee's /out
  auto hb_sub = plant.createSubscription<ironflight_msgs::msg::HeartbeatPubSubType>(
      "/heartbeat", QosProfile::defaults().bestEffort(),
      [&](const ironflight_msgs::msg::Heartbeat& h) {
        if (h.node_name() == "/stallee") ++heartbeats;
      },
      CallbackThread::Middleware);
  auto out_sub = plant.createSubscription<PosePST>(
      "/out", QosProfile{}.reliable().keepLast(10),
      [&](const Pose& p) {
        std::lock_guard<std::mutex> lock(outs_mutex);
        outs.push_back(static_cast<std::int64_t>(p.header().stamp().sec()) * 1000000000LL +
                       p.header().stamp().nanosec());
      },
      CallbackThread::Middleware);
  auto data_pub = plant.createPublisher<PosePST>("/data", QosProfile{}.reliable().keepLast(10));
  LockstepCoordinator coordinator(plant, {"/stallee"}, std::chrono::milliseconds(5000));
  ASSERT_TRUE(eventually([&] { return data_pub->matchedSubscriptions() == 1 && out_sub->matchedPublishers() == 1; }));
  ASSERT_TRUE(eventually([&] { return heartbeats >= 2; }));

  int hb_at_stall = 0, data_at_stall = 0;
  for (int k = 1; k <= kEnd; ++k) {
    data_pub->publish(stamped(0.0, k * kDt));  // an input for tick k, before /clock = k
    ASSERT_NO_THROW(coordinator.step(k * kDt)) << "tick " << k;
    if (k == kFrom - 1) {
      ASSERT_TRUE(eventually([&] { return stallee.dataSeen() == kFrom - 1; }));
    }
    if (k >= kFrom && k < kUntil) {
      EXPECT_TRUE(stallee.node().stalled());
      // Paced: the stall lasts ~0.8 s of wall time, eight heartbeat periods.
      std::this_thread::sleep_for(std::chrono::microseconds(2000));
      if (k == kFrom + 50) {
        EXPECT_FALSE(stallee.publishOut(k * kDt)) << "a stalled node published";
      }
      if (k == kFrom + 100) {  // a heartbeat sent before the stall has landed by now
        hb_at_stall = heartbeats;
        data_at_stall = stallee.dataSeen();
      }
    }
    if (k == kUntil - 1) {
      EXPECT_EQ(heartbeats.load(), hb_at_stall) << "a stalled node's heartbeat went on";
      EXPECT_EQ(stallee.dataSeen(), data_at_stall) << "a stalled node's subscription ran";
      // The input published before /clock(kFrom) was taken before the stall began.
      EXPECT_EQ(data_at_stall, kFrom);
      EXPECT_EQ(stallee.node().clock().nowNs(), k * kDt) << "simulated time stopped for the stalled node";
    }
  }
  EXPECT_FALSE(stallee.node().stalled());
  EXPECT_EQ(coordinator.ticks(), static_cast<std::uint64_t>(kEnd)) << "acknowledgements stopped";
  EXPECT_TRUE(coordinator.lostParticipants().empty());

  // Timer runs: armed at 1 ms, every 5 ms up to 196 ms; none while stalled;
  // at the resume tick (missed periods skipped), then every 5 ms to 696 ms.
  std::vector<std::int64_t> expected;
  for (std::int64_t t = 6; t < kFrom; t += 5) expected.push_back(t * kDt);
  for (std::int64_t t = kUntil; t <= kEnd; t += 5) expected.push_back(t * kDt);
  EXPECT_EQ(stallee.runs(), expected);
  ASSERT_TRUE(eventually([&] {
    std::lock_guard<std::mutex> lock(outs_mutex);
    return outs.size() == expected.size();
  }));
  {
    std::lock_guard<std::mutex> lock(outs_mutex);
    EXPECT_EQ(outs, expected) << "published while stalled, or lost";
  }
  // After resuming: the inputs that waited (the reader's depth, 10, the last
  // of them published for the resume tick) and the later ones.
  EXPECT_TRUE(eventually([&] { return stallee.dataSeen() == data_at_stall + 10 + (kEnd - kUntil); }))
      << stallee.dataSeen();
  EXPECT_TRUE(eventually([&] { return heartbeats > hb_at_stall; })) << "heartbeat did not resume";
}

TEST(LockstepFaults, StallWindowNeedsSimulatedTime) {
  Context ctx(isolatedOptions());
  Node wall(ctx, "wall_clock_node");
  EXPECT_THROW(wall.stallDuring(0, 1), std::logic_error);
  NodeOptions o;
  o.use_sim_time = true;
  Node sim(ctx, "sim_node", o);
  EXPECT_THROW(sim.stallDuring(5, 1), std::invalid_argument);
  EXPECT_NO_THROW(sim.stallDuring(1, 5));
}
