// RunnerLockstep (the mission runner's part in the plant's lockstep) against
// the real LockstepCoordinator and a lockstep participant, in one process:
// decision ticks are held until the mission thread lets them go, handed on
// only after the other participant finished them, the ticks between two
// decisions need nothing of the runner, and open() lets everything through.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "../src/runner_lockstep.hpp"
#include "ironflight/framework/lockstep.hpp"
#include "ironflight/testing/dds_test_support.hpp"

namespace {

using namespace ironflight::framework;
using ironflight::mission::RunnerLockstep;
using ironflight::testing::eventually;
using ironflight::testing::inGraph;
using ironflight::testing::isolatedOptions;
using ironflight::testing::lockstepNodeOptions;
using ironflight::testing::SpinThread;

constexpr std::int64_t kMs = 1000000;

// A lockstep participant whose work at every tick takes 20 ms of wall time:
// it records the tick it finished last.
class SlowWorker {
 public:
  explicit SlowWorker(Context& ctx) : node_(ctx, "worker", lockstepNodeOptions()) {
    timer_ = node_.createTimer(std::chrono::milliseconds(1), [this] {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      finished_ = node_.clock().nowNs();
    });
    exec_.add(node_);
    spin_ = std::make_unique<SpinThread>(exec_);
  }
  ~SlowWorker() { spin_.reset(); }
  std::int64_t finished() const { return finished_.load(); }

 private:
  Node node_;
  std::shared_ptr<Timer> timer_;
  std::atomic<std::int64_t> finished_{-1};
  Executor exec_;
  std::unique_ptr<SpinThread> spin_;
};

// Steps the coordinator 1 ms at a time on a thread; records each completed tick.
class Stepper {
 public:
  Stepper(LockstepCoordinator& c, int ticks)
      : thread_([this, &c, ticks] {
          try {
            for (int k = 1; k <= ticks; ++k) {
              c.step(k * kMs);
              std::lock_guard<std::mutex> lock(mutex_);
              completed_ = k * kMs;
            }
          } catch (const LockstepError&) {  // a failed test never let a tick go: the step timed out
          }
        }) {}
  ~Stepper() { thread_.join(); }
  std::int64_t completed() {
    std::lock_guard<std::mutex> lock(mutex_);
    return completed_;
  }

 private:
  std::mutex mutex_;
  std::int64_t completed_ = 0;
  std::thread thread_;
};

TEST(RunnerLockstep, HoldsDecisionTicksUntilLetGoAndHandsThemOnAfterTheOthers) {
  Context ctx(isolatedOptions("runner_lockstep"));
  SlowWorker worker(ctx);
  Node runner_node(ctx, "runner");
  RunnerLockstep gate(runner_node, {"/worker"}, 10 * kMs);
  Node plant(ctx, "plant");
  LockstepCoordinator coordinator(plant, {"/worker", "/runner"}, std::chrono::milliseconds(20000));
  ASSERT_TRUE(eventually([&] { return inGraph(ctx, "/worker") && inGraph(ctx, "/runner"); }));
  Stepper stepper(coordinator, 40);

  // The first tick is a decision tick (the worker's timer only arms on it).
  auto t = gate.advance(std::chrono::milliseconds(10000));
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(*t, 1 * kMs);
  // Held: the plant does not complete the tick while the mission thread holds it.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(stepper.completed(), 0) << "a held decision tick was completed";

  // Letting it go acknowledges ticks 2..9 ms ahead: the plant runs on to the
  // next decision tick (10 ms) without the runner, and waits there.
  for (const std::int64_t expected : {10 * kMs, 20 * kMs, 30 * kMs}) {
    t = gate.advance(std::chrono::milliseconds(10000));
    ASSERT_TRUE(t.has_value());
    EXPECT_EQ(*t, expected);
    EXPECT_EQ(worker.finished(), expected) << "handed on before the worker finished the tick";
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    EXPECT_EQ(stepper.completed(), expected - kMs) << "the plant went past a held decision tick";
  }
  EXPECT_TRUE(gate.late().empty());

  // The stepper's last tick; open() lets it through.
  t = gate.advance(std::chrono::milliseconds(10000));
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(*t, 40 * kMs);
  gate.open();  // everything from here goes through: the stepper's last tick completes
  ASSERT_TRUE(eventually([&] { return stepper.completed() == 40 * kMs; }));
  EXPECT_FALSE(gate.advance(std::chrono::milliseconds(50)).has_value()) << "open: nothing is held any more";
}

TEST(RunnerLockstep, AParticipantThatNeverAcknowledgesIsDecidedWithoutAndNamed) {
  Context ctx(isolatedOptions("runner_lockstep_late"));
  Node runner_node(ctx, "runner");
  // "/ghost" is not in the loop (the plant does not wait for it); the runner was told to.
  RunnerLockstep gate(runner_node, {"/ghost"}, 10 * kMs);
  Node plant(ctx, "plant");
  LockstepCoordinator coordinator(plant, {"/runner"}, std::chrono::milliseconds(20000));
  ASSERT_TRUE(eventually([&] { return inGraph(ctx, "/runner"); }));
  Stepper stepper(coordinator, 1);
  const auto wall0 = std::chrono::steady_clock::now();
  std::optional<std::int64_t> t;
  while (!t && std::chrono::steady_clock::now() - wall0 < std::chrono::seconds(20))
    t = gate.advance(std::chrono::milliseconds(100));
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(*t, 1 * kMs);
  EXPECT_GE(std::chrono::steady_clock::now() - wall0, RunnerLockstep::kOthersTimeout);
  EXPECT_EQ(gate.late(), std::vector<std::string>{"/ghost"});
  gate.open();
}

}  // namespace
