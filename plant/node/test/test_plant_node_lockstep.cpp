// Lockstep determinism of the plant component: the plant node and a small
// controller node (reads /imu, publishes /joint_references and /jets/command
// from a timer on simulated time) in separate DDS participants fly the same
// closed loop twice; the ground-truth trajectories must be bit-identical.
// Participant loss: a second participant that disappears (its DDS participant
// destroyed) or stops acknowledging (lockstep_on_timeout: drop) is dropped and
// the loop goes on, every tick of it.
#include <gtest/gtest.h>

#include <ironflight_msgs/msg/JetCommandPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <sensor_msgs/msg/ImuPubSubTypes.h>
#include <sensor_msgs/msg/JointStatePubSubTypes.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <map>
#include <mutex>

#include "ironflight/framework/msg_conversions.hpp"
#include "plant_node_test_support.hpp"

using namespace ironflight::plant_node::testing;
using ironflight::plant_node::PlantNode;

namespace {

constexpr double kDuration = 1.0;  // simulated seconds per run

struct Trajectory {
  std::vector<std::int64_t> stamps;
  std::vector<double> values;  // per ground-truth sample: base pose (7) + joint positions
  std::vector<double> commands;
};

// 100 Hz on simulated time: shoulder pitch references driven by the IMU's
// pitch rate and a sine (a closed loop through the plant's noisy IMU).
class Controller {
 public:
  explicit Controller(Context& ctx) : node_(ctx, "controller", lockstepNodeOptions()) {
    const auto q = QosProfile{}.reliable().keepLast(100);
    refs_ = node_.createPublisher<sensor_msgs::msg::JointStatePubSubType>("/joint_references", q);
    jets_ = node_.createPublisher<ironflight_msgs::msg::JetCommandPubSubType>("/jets/command", q);
    subs_.push_back(node_.createSubscription<sensor_msgs::msg::ImuPubSubType>(
        "/imu", q, [this](const sensor_msgs::msg::Imu& m) { gyro_y_ = m.angular_velocity().y(); }));
    subs_.push_back(node_.createSubscription<nav_msgs::msg::OdometryPubSubType>(
        "/ground_truth/base", q, [this](const nav_msgs::msg::Odometry& m) {
          std::lock_guard<std::mutex> l(mutex_);
          const auto& p = m.pose().pose();
          base_[toNanoseconds(m.header().stamp())] = {p.position().x(),    p.position().y(),    p.position().z(),
                                                      p.orientation().w(), p.orientation().x(), p.orientation().y(),
                                                      p.orientation().z()};
        }));
    subs_.push_back(node_.createSubscription<sensor_msgs::msg::JointStatePubSubType>(
        "/ground_truth/joint_states", q, [this](const sensor_msgs::msg::JointState& m) {
          std::lock_guard<std::mutex> l(mutex_);
          joints_[toNanoseconds(m.header().stamp())] = m.position();
        }));
    timer_ = node_.createTimer(std::chrono::milliseconds(10), [this] {
      const double t = node_.clock().nowSeconds();
      const double ref = -0.3 + 0.2 * std::sin(2.0 * M_PI * t) + 2.0 * gyro_y_;
      sensor_msgs::msg::JointState js;
      js.header().stamp(toTimeMsg(node_.clock().nowNs()));
      js.name({"l_shoulder_pitch", "r_shoulder_pitch"});
      js.position({ref, ref});
      refs_->publish(js);
      ironflight_msgs::msg::JetCommand jc;
      for (int i = 0; i < 4; ++i) {
        jc.throttle()[i] = 20.0;
        jc.turbine_command()[i] = ironflight_msgs::msg::JetCommand_Constants::TURBINE_START;
      }
      jets_->publish(jc);
      std::lock_guard<std::mutex> l(mutex_);
      trajectory_.commands.push_back(ref);
    });
    exec_.add(node_);
    spin_ = std::make_unique<SpinThread>(exec_);
  }
  ~Controller() { spin_.reset(); }
  double now() const { return node_.clock().nowSeconds(); }
  bool matched() const {
    for (const auto& s : subs_)
      if (s->matchedPublishers() == 0) return false;
    return true;
  }
  // Samples with both the base pose and the joint positions, in time order.
  Trajectory trajectory() {
    std::lock_guard<std::mutex> l(mutex_);
    Trajectory t = trajectory_;
    for (const auto& [stamp, pose] : base_) {
      auto j = joints_.find(stamp);
      if (j == joints_.end()) continue;
      t.stamps.push_back(stamp);
      t.values.insert(t.values.end(), pose.begin(), pose.end());
      t.values.insert(t.values.end(), j->second.begin(), j->second.end());
    }
    return t;
  }

 private:
  Node node_;
  std::shared_ptr<Publisher<sensor_msgs::msg::JointStatePubSubType>> refs_;
  std::shared_ptr<Publisher<ironflight_msgs::msg::JetCommandPubSubType>> jets_;
  std::vector<std::shared_ptr<SubscriptionBase>> subs_;
  std::shared_ptr<Timer> timer_;
  double gyro_y_ = 0.0;
  std::mutex mutex_;
  std::map<std::int64_t, std::vector<double>> base_, joints_;
  Trajectory trajectory_;
  Executor exec_;
  std::unique_ptr<SpinThread> spin_;
};

Trajectory fly(int run) {
  Context plant_ctx(isolatedOptions("plant_run" + std::to_string(run)));
  auto plant = makePlant(plant_ctx, plantOptions({"/controller"}));
  Executor plant_exec;
  plant_exec.add(*plant);
  SpinThread plant_spin(plant_exec);
  Context ctrl_ctx(isolatedOptions("controller_run" + std::to_string(run)));
  Controller controller(ctrl_ctx);
  EXPECT_EQ(plant->configure().final_state, LifecycleStateId::Inactive) << plant->lastError();
  EXPECT_TRUE(eventually([&] { return controller.matched(); }));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(plant->activate().final_state, LifecycleStateId::Active);
  EXPECT_TRUE(eventually([&] { return controller.now() >= kDuration + 0.01; }))
      << static_cast<PlantNode&>(*plant).loopError();
  plant->deactivate();
  Trajectory t = controller.trajectory();
  plant_exec.remove(*plant);
  return t;
}

}  // namespace

TEST(PlantNodeLockstep, ClosedLoopGroundTruthIsBitIdenticalTwice) {
  const Trajectory a = fly(1);
  const Trajectory b = fly(2);
  // Compare up to kDuration (the runs are stopped at slightly different ticks).
  auto samplesUpTo = [](const Trajectory& t) {
    return static_cast<std::size_t>(
        std::count_if(t.stamps.begin(), t.stamps.end(), [](std::int64_t s) { return s <= 1000000000LL; }));
  };
  const std::size_t n = samplesUpTo(a);
  ASSERT_EQ(n, samplesUpTo(b));
  ASSERT_EQ(n, 1001u) << "a ground-truth sample per 1 ms tick, t = 0 .. 1 s, none lost";
  ASSERT_GE(a.values.size(), n * 7);
  const std::size_t per_sample = a.values.size() / a.stamps.size();
  ASSERT_GT(per_sample, 7u);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(a.stamps[i], b.stamps[i]);
    ASSERT_EQ(std::memcmp(&a.values[i * per_sample], &b.values[i * per_sample], per_sample * sizeof(double)), 0)
        << "ground truth differs at t = " << a.stamps[i] * 1e-9 << " s";
  }
  // The loop did something: the commanded shoulder moved the joint.
  double moved = 0.0;
  for (std::size_t j = 7; j < per_sample; ++j)
    moved = std::max(moved, std::abs(a.values[(n - 1) * per_sample + j] - a.values[j]));
  EXPECT_GT(moved, 0.01) << "no joint followed the references";
  const std::size_t commands = std::min(a.commands.size(), b.commands.size());
  ASSERT_GE(commands, 100u);
  for (std::size_t i = 0; i < 100; ++i) ASSERT_EQ(std::memcmp(&a.commands[i], &b.commands[i], sizeof(double)), 0);
}

// ---- participants that go away ---------------------------------------------------

namespace {

// A lockstep participant with no work: it only acknowledges /clock.
class Bystander {
 public:
  Bystander(Context& ctx, const std::string& name) : node_(ctx, name, lockstepNodeOptions()) {
    exec_.add(node_);
    spin_ = std::make_unique<SpinThread>(exec_);
  }
  ~Bystander() { spin_.reset(); }
  void stopAcknowledging() { spin_.reset(); }  // stays in the graph

 private:
  Node node_;
  Executor exec_;
  std::unique_ptr<SpinThread> spin_;
};

enum class Loss { ParticipantDestroyed, StopsAcknowledging };

// Flies 1 s with /controller and /victim; the victim goes away at 0.3 s.
void flyLosingAParticipant(Loss loss) {
  Context plant_ctx(isolatedOptions("plant_loss"));
  NodeOptions o = plantOptions({"/controller", "/victim"});  // timeout 20 s
  if (loss == Loss::StopsAcknowledging) {
    setParameter(o, "lockstep_on_timeout", YAML::Node("drop"));
    setParameter(o, "lockstep_timeout", YAML::Node(0.5));
  }
  auto plant = makePlant(plant_ctx, o);
  auto& plant_node = static_cast<PlantNode&>(*plant);
  Executor plant_exec;
  plant_exec.add(*plant);
  SpinThread plant_spin(plant_exec);
  Context ctrl_ctx(isolatedOptions("controller_loss"));
  Controller controller(ctrl_ctx);
  auto victim_ctx = std::make_unique<Context>(isolatedOptions("victim"));
  auto victim = std::make_unique<Bystander>(*victim_ctx, "victim");
  ASSERT_EQ(plant->configure().final_state, LifecycleStateId::Inactive) << plant->lastError();
  ASSERT_TRUE(eventually([&] { return controller.matched() && inGraph(plant_ctx, "/victim"); }));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_EQ(plant->activate().final_state, LifecycleStateId::Active);
  ASSERT_TRUE(eventually([&] { return controller.now() >= 0.3; })) << plant_node.loopError();
  EXPECT_TRUE(plant_node.lostParticipants().empty());
  if (loss == Loss::ParticipantDestroyed) {
    victim.reset();
    victim_ctx.reset();
  } else {
    victim->stopAcknowledging();
  }
  // Well inside the 20 s timeout of the stop policy: the graph let it go on.
  const auto wall0 = std::chrono::steady_clock::now();
  const double t_loss = controller.now();
  const bool done = eventually([&] { return controller.now() >= kDuration + 0.01; }, std::chrono::milliseconds(10000));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  plant->deactivate();
  std::cout << "[ figure   ] " << (loss == Loss::ParticipantDestroyed ? "participant destroyed" : "participant silent")
            << " at " << t_loss << " s simulated; " << wall << " s wall from there to " << kDuration + 0.01
            << " s simulated" << std::endl;
  ASSERT_TRUE(done) << "stopped at t = " << controller.now() << " s: " << plant_node.loopError();
  EXPECT_EQ(plant_node.loopError(), "");
  EXPECT_EQ(plant_node.lostParticipants(), std::vector<std::string>{"/victim"});
  const auto losses = plant_node.lockstepLosses();
  ASSERT_EQ(losses.size(), 1u);
  EXPECT_EQ(losses[0].node, "/victim");
  EXPECT_EQ(losses[0].reason,
            loss == Loss::ParticipantDestroyed ? LockstepLoss::Reason::LeftGraph : LockstepLoss::Reason::Timeout);
  EXPECT_GE(losses[0].t_ns, 300000000LL);
  // The surviving participant got a ground-truth sample for every 1 ms tick.
  const Trajectory t = controller.trajectory();
  ASSERT_GE(t.stamps.size(), 1001u);
  for (std::size_t i = 0; i <= 1000; ++i) ASSERT_EQ(t.stamps[i], static_cast<std::int64_t>(i) * 1000000) << i;
}

}  // namespace

TEST(PlantNodeLockstep, ParticipantWhoseDdsParticipantIsDestroyedIsDroppedAndTheLoopGoesOn) {
  flyLosingAParticipant(Loss::ParticipantDestroyed);
}

TEST(PlantNodeLockstep, DropPolicyDropsAParticipantThatStopsAcknowledging) {
  flyLosingAParticipant(Loss::StopsAcknowledging);
}

TEST(PlantNodeLockstep, BadTimeoutPolicyFailsConfigureNamingTheParameter) {
  Context ctx(isolatedOptions("plant_bad_policy"));
  NodeOptions o = plantOptions({});
  setParameter(o, "lockstep_on_timeout", YAML::Node("pause"));
  auto plant = makePlant(ctx, o);
  EXPECT_EQ(plant->configure().final_state, LifecycleStateId::Unconfigured);
  EXPECT_NE(plant->lastError().find("lockstep_on_timeout"), std::string::npos) << plant->lastError();
  EXPECT_NE(plant->lastError().find("pause"), std::string::npos) << plant->lastError();
}
