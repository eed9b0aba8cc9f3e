// The ironflight/Plant component over DDS: lifecycle, sensor rates on
// simulated time, jet commands, fault injection (service, parameter) and
// configuration errors. The plant runs in lockstep with an observer node in
// another participant, so no sample is lost and every run is reproducible.
#include <gtest/gtest.h>

#include <geometry_msgs/msg/WrenchStampedPubSubTypes.h>
#include <ironflight_msgs/msg/JetCommandPubSubTypes.h>
#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <ironflight_msgs/msg/ThrustEstimatePubSubTypes.h>
#include <ironflight_msgs/srv/InjectFaultPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <rosgraph_msgs/msg/ClockPubSubTypes.h>
#include <sensor_msgs/msg/ImuPubSubTypes.h>
#include <sensor_msgs/msg/JointStatePubSubTypes.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <mutex>

#include <lifecycle_msgs/srv/ChangeStatePubSubTypes.h>
#include "ironflight/framework/msg_conversions.hpp"
#include "plant_node_test_support.hpp"

using namespace ironflight::plant_node::testing;
using ironflight::plant_node::PlantNode;
namespace msgs = ironflight_msgs::msg;

namespace {

QosProfile reliable() { return QosProfile{}.reliable().keepLast(100); }

// A lockstep participant that records what the plant publishes and may send
// jet commands from a 100 Hz timer on simulated time.
class Observer {
 public:
  explicit Observer(Context& ctx, std::function<void(std::int64_t, msgs::JetCommand&)> command = nullptr)
      : node_(ctx, "observer", lockstepNodeOptions()), command_(std::move(command)) {
    subs_.push_back(node_.createSubscription<sensor_msgs::msg::ImuPubSubType>(
        "/imu", reliable(), [this](const sensor_msgs::msg::Imu& m) {
          std::lock_guard<std::mutex> l(mutex_);
          imu_.push_back(toSeconds(m.header().stamp()));
          imu_frame_ = m.header().frame_id();
        }));
    subs_.push_back(node_.createSubscription<nav_msgs::msg::OdometryPubSubType>(
        "/camera/odom", reliable(), [this](const nav_msgs::msg::Odometry& m) {
          std::lock_guard<std::mutex> l(mutex_);
          camera_.push_back(toSeconds(m.header().stamp()));
          camera_received_at_.push_back(node_.clock().nowSeconds());
        }));
    subs_.push_back(node_.createSubscription<msgs::ThrustEstimatePubSubType>(
        "/ground_truth/thrust", reliable(), [this](const msgs::ThrustEstimate& m) {
          std::lock_guard<std::mutex> l(mutex_);
          thrust_.push_back({toSeconds(m.header().stamp()), m.thrust()});
        }));
    subs_.push_back(node_.createSubscription<msgs::JetTelemetryPubSubType>("/jets/telemetry", reliable(),
                                                                           [this](const msgs::JetTelemetry& m) {
                                                                             std::lock_guard<std::mutex> l(mutex_);
                                                                             telemetry_states_.push_back(m.state()[0]);
                                                                             last_rpm_ = m.rpm()[0];
                                                                           }));
    subs_.push_back(node_.createSubscription<geometry_msgs::msg::WrenchStampedPubSubType>(
        "/ft/l_arm_jet_turbine", reliable(), [this](const geometry_msgs::msg::WrenchStamped&) { ++ft_; }));
    subs_.push_back(node_.createSubscription<sensor_msgs::msg::JointStatePubSubType>(
        "/joint_states", reliable(), [this](const sensor_msgs::msg::JointState&) { ++joint_states_; }));
    inject_ = node_.createClient<ironflight_msgs::srv::InjectFault_RequestPubSubType,
                                 ironflight_msgs::srv::InjectFault_ResponsePubSubType>("/plant/inject_fault");
    if (command_) {
      cmd_pub_ = node_.createPublisher<msgs::JetCommandPubSubType>("/jets/command", reliable());
      timer_ = node_.createTimer(std::chrono::milliseconds(10), [this] {
        msgs::JetCommand c;
        const std::int64_t t = node_.clock().nowNs();
        c.header().stamp(toTimeMsg(t));
        command_(t, c);
        cmd_pub_->publish(c);
      });
    }
    exec_.add(node_);
    spin_ = std::make_unique<SpinThread>(exec_);
  }
  ~Observer() { spin_.reset(); }

  Node& node() { return node_; }
  double now() const { return node_.clock().nowSeconds(); }
  bool matched() const {
    for (const auto& s : subs_)
      if (s->matchedPublishers() == 0) return false;
    return true;
  }
  template <class F>
  auto read(F f) {
    std::lock_guard<std::mutex> l(mutex_);
    return f(*this);
  }

  std::vector<double> imu_, camera_, camera_received_at_;
  std::string imu_frame_;
  std::vector<std::pair<double, std::array<double, 4>>> thrust_;
  std::vector<std::uint8_t> telemetry_states_;
  double last_rpm_ = 0.0;
  std::atomic<int> ft_{0}, joint_states_{0};

 private:
  Node node_;
  std::function<void(std::int64_t, msgs::JetCommand&)> command_;
  std::vector<std::shared_ptr<SubscriptionBase>> subs_;
  std::shared_ptr<Publisher<msgs::JetCommandPubSubType>> cmd_pub_;
  std::shared_ptr<Timer> timer_;
  std::mutex mutex_;

 public:
  std::shared_ptr<
      Client<ironflight_msgs::srv::InjectFault_RequestPubSubType, ironflight_msgs::srv::InjectFault_ResponsePubSubType>>
      inject_;

 private:
  Executor exec_;
  std::unique_ptr<SpinThread> spin_;
};

// The plant in its own participant with its executor (services, lifecycle).
struct PlantUnderTest {
  explicit PlantUnderTest(const NodeOptions& o) : ctx(isolatedOptions("plant")), node(makePlant(ctx, o)) {
    exec.add(*node);
    spin = std::make_unique<SpinThread>(exec);
  }
  ~PlantUnderTest() {
    if (node->currentState().id == LifecycleStateId::Active) node->deactivate();
    spin.reset();
    exec.remove(*node);
  }
  PlantNode& plant() { return static_cast<PlantNode&>(*node); }
  Context ctx;
  std::unique_ptr<LifecycleNode> node;
  Executor exec;
  std::unique_ptr<SpinThread> spin;
};

// Runs the plant (configured) against the observer until simulated time `until`.
void runUntil(PlantUnderTest& p, Observer& obs, double until) {
  ASSERT_TRUE(eventually([&] { return obs.matched(); })) << "observer did not match the plant's publishers";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_EQ(p.node->activate().final_state, LifecycleStateId::Active);
  ASSERT_TRUE(eventually([&] { return obs.now() >= until; }))
      << "simulated time stuck at " << obs.now() << " s; loop error: " << p.plant().loopError();
  ASSERT_EQ(p.node->deactivate().final_state, LifecycleStateId::Inactive);
}

std::string writeFastStartConfig() {
  YAML::Node cfg = YAML::LoadFile(sourceDir() + "/models/ironflight-mk3/plant.yaml");
  cfg["urdf_file"] = sourceDir() + "/models/ironflight-mk3/ironflight_mk3.urdf";
  cfg["jets"]["model_file"] = sourceDir() + "/models/ironflight-mk3/jets.yaml";
  cfg["jets"]["startup_time"] = 1.0;  // the real 6 s start-up would make the test long
  const std::string path = "/tmp/ironflight_plant_node_test_" + std::to_string(getpid()) + ".yaml";
  std::ofstream(path) << cfg;
  return path;
}

}  // namespace

TEST(PlantNode, LifecycleDrivesTheSimulationAndDeactivateFreezesTime) {
  Context tool_ctx(isolatedOptions("tool"));  // the client outlives the server
  Node tool(tool_ctx, "tool");
  std::atomic<std::int64_t> clock_ns{-1};
  auto clock_sub = tool.createSubscription<rosgraph_msgs::msg::ClockPubSubType>(
      "/clock", reliable(), [&](const rosgraph_msgs::msg::Clock& c) { clock_ns = toNanoseconds(c.clock()); });
  auto change_state = tool.createClient<lifecycle_msgs::srv::ChangeState_RequestPubSubType,
                                        lifecycle_msgs::srv::ChangeState_ResponsePubSubType>("/plant/change_state");
  Executor tool_exec;
  tool_exec.add(tool);
  SpinThread spin(tool_exec);
  PlantUnderTest p(plantOptions({}));  // no participant: /clock is published each tick, nobody waited for
  ASSERT_TRUE(change_state->waitForService(std::chrono::seconds(10)));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  // Over the standard lifecycle service, as the lifecycle manager and ros2 lifecycle drive it.
  struct Manager {
    decltype(change_state)& client;
    struct Result {
      bool ok = false;
      std::string message;
    };
    Result transition(const std::string&, const std::string& label) {
      lifecycle_msgs::srv::ChangeState_Request req;
      req.transition().label(label);
      auto r = client->call(req, std::chrono::seconds(20));
      return {r.has_value() && r->success(), r ? "" : "no reply"};
    }
  } manager{change_state};

  auto r = manager.transition("/plant", "configure");
  ASSERT_TRUE(r.ok) << r.message << " / " << p.node->lastError();
  EXPECT_EQ(p.node->currentState().id, LifecycleStateId::Inactive);
  EXPECT_EQ(p.plant().simulatedTimeNs(), 0);
  ASSERT_TRUE(manager.transition("/plant", "activate").ok);
  ASSERT_TRUE(eventually([&] { return clock_ns.load() >= 200000000; }, std::chrono::milliseconds(30000)));
  ASSERT_TRUE(manager.transition("/plant", "deactivate").ok);
  const std::int64_t frozen = p.plant().simulatedTimeNs();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(p.plant().simulatedTimeNs(), frozen) << "simulated time must freeze while inactive";
  EXPECT_EQ(frozen % 1000000, 0) << "time advances in whole 1 ms ticks";
  EXPECT_EQ(static_cast<std::int64_t>(p.plant().ticks()) * 1000000, frozen);
  ASSERT_TRUE(manager.transition("/plant", "activate").ok);
  ASSERT_TRUE(eventually([&] { return p.plant().simulatedTimeNs() > frozen + 50000000; }));
  ASSERT_TRUE(manager.transition("/plant", "deactivate").ok);
  ASSERT_TRUE(manager.transition("/plant", "cleanup").ok);
  EXPECT_EQ(p.node->currentState().id, LifecycleStateId::Unconfigured);
  // Configurable again after cleanup (parameters are declared only once).
  ASSERT_TRUE(manager.transition("/plant", "configure").ok) << p.node->lastError();
  EXPECT_EQ(p.plant().simulatedTimeNs(), 0);
  ASSERT_TRUE(manager.transition("/plant", "shutdown").ok);
}

TEST(PlantNode, SensorsArriveAtTheirRatesOnSimulatedTime) {
  Context obs_ctx(isolatedOptions("observer"));
  Observer obs(obs_ctx);
  PlantUnderTest p(plantOptions({"/observer"}));
  ASSERT_EQ(p.node->configure().final_state, LifecycleStateId::Inactive) << p.node->lastError();
  runUntil(p, obs, 1.05);
  obs.read([](Observer& o) {
    auto countUpTo = [](const std::vector<double>& stamps, double t) {
      return std::count_if(stamps.begin(), stamps.end(), [&](double s) { return s > 0.0 && s <= t + 1e-9; });
    };
    EXPECT_NEAR(static_cast<double>(countUpTo(o.imu_, 1.0)), 400.0, 1.0);
    EXPECT_NEAR(static_cast<double>(countUpTo(o.camera_, 1.0)), 200.0, 1.0);
    EXPECT_EQ(o.imu_frame_, "root_link_imu");
    for (std::size_t i = 1; i < o.imu_.size(); ++i) ASSERT_GT(o.imu_[i], o.imu_[i - 1]) << "IMU stamps out of order";
    // The camera is published when delivered: latency (10 ms) after capture,
    // seen by the observer one tick before the plant's clock moves on.
    ASSERT_FALSE(o.camera_.empty());
    for (std::size_t i = 0; i < o.camera_.size(); ++i) {
      const double delay = o.camera_received_at_[i] - o.camera_[i];
      ASSERT_GE(delay, 0.010 - 0.0021) << "camera sample " << i;
      ASSERT_LE(delay, 0.010 + 1e-6) << "camera sample " << i;
    }
  });
  EXPECT_NEAR(obs.ft_.load(), 200.0 * obs.now(), 3.0);
  EXPECT_NEAR(obs.joint_states_.load(), 1000.0 * obs.now(), 3.0);
}

TEST(PlantNode, JetStartAndThrottleRaiseGroundTruthThrustAfterSpoolUp) {
  NodeOptions o = plantOptions({"/observer"});
  setParameter(o, "plant_config", YAML::Node(writeFastStartConfig()));
  Context obs_ctx(isolatedOptions("observer"));
  Observer obs(obs_ctx, [](std::int64_t t, msgs::JetCommand& c) {
    for (int i = 0; i < 4; ++i) {
      c.throttle()[i] = 30.0;
      c.turbine_command()[i] =
          t < 50000000 ? msgs::JetCommand_Constants::TURBINE_START : msgs::JetCommand_Constants::TURBINE_NO_CHANGE;
    }
  });
  PlantUnderTest p(o);
  ASSERT_EQ(p.node->configure().final_state, LifecycleStateId::Inactive) << p.node->lastError();
  runUntil(p, obs, 3.0);
  obs.read([](Observer& o) {
    auto thrustAt = [&](double t, int jet) {
      for (const auto& [stamp, thrust] : o.thrust_)
        if (stamp >= t - 1e-9) return thrust[static_cast<std::size_t>(jet)];
      return std::nan("");
    };
    for (int j = 0; j < 4; ++j) {
      EXPECT_EQ(thrustAt(0.0, j), 0.0) << "jet " << j << " runs before its start command";
      EXPECT_GT(thrustAt(0.5, j), 0.0) << "jet " << j << " is not spooling up";
      const double idle = thrustAt(1.1, j);
      EXPECT_GT(thrustAt(3.0, j), idle + 5.0) << "jet " << j << ": 30 % throttle did not raise the thrust above idle";
    }
    auto saw = [&](std::uint8_t s) {
      return std::find(o.telemetry_states_.begin(), o.telemetry_states_.end(), s) != o.telemetry_states_.end();
    };
    EXPECT_TRUE(saw(msgs::JetTelemetry_Constants::STATE_STARTING));
    EXPECT_TRUE(saw(msgs::JetTelemetry_Constants::STATE_RUNNING));
    EXPECT_GT(o.last_rpm_, 10000.0);
  });
}

TEST(PlantNode, FaultInjectedOverTheServiceStopsImuAtItsStartTime) {
  Context obs_ctx(isolatedOptions("observer"));
  Observer obs(obs_ctx);
  PlantUnderTest p(plantOptions({"/observer"}));
  ASSERT_EQ(p.node->configure().final_state, LifecycleStateId::Inactive) << p.node->lastError();
  auto& client = obs.inject_;
  ASSERT_TRUE(client->waitForService(std::chrono::seconds(10)));
  // waitForService sees the client's side; give the server's reply writer time to match too.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ironflight_msgs::srv::InjectFault_Request req;
  req.fault().target("imu");
  req.fault().kind("off");
  req.fault().start_time(toTimeMsg(std::int64_t{500000000}));
  auto resp = client->call(req, std::chrono::seconds(10));
  ASSERT_TRUE(resp.has_value());
  EXPECT_TRUE(resp->accepted()) << resp->message();
  runUntil(p, obs, 1.0);
  obs.read([](Observer& o) {
    ASSERT_FALSE(o.imu_.empty());
    EXPECT_LE(o.imu_.back(), 0.5 + 1e-9) << "IMU samples after the fault started";
    EXPECT_NEAR(static_cast<double>(o.imu_.size()), 200.0, 2.0);
    EXPECT_GT(o.camera_.back(), 0.9) << "the camera must keep running";
  });
}

TEST(PlantNode, BadFaultRequestsAreRefusedWithAMessage) {
  Context tool_ctx(isolatedOptions("tool"));  // the client outlives the server
  Node tool(tool_ctx, "tool");
  // Entities first, then spin (the executor must not race with entity creation).
  auto client = tool.createClient<ironflight_msgs::srv::InjectFault_RequestPubSubType,
                                  ironflight_msgs::srv::InjectFault_ResponsePubSubType>("/plant/inject_fault");
  Executor tool_exec;
  tool_exec.add(tool);
  SpinThread spin(tool_exec);
  PlantUnderTest p(plantOptions({}));
  ASSERT_EQ(p.node->configure().final_state, LifecycleStateId::Inactive) << p.node->lastError();
  ASSERT_TRUE(client->waitForService(std::chrono::seconds(10)));
  // waitForService sees the client's side; give the server's reply writer time to match too.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  auto call = [&](const std::string& target, const std::string& kind, double magnitude = 0.0) {
    ironflight_msgs::srv::InjectFault_Request req;
    req.fault().target(target);
    req.fault().kind(kind);
    req.fault().magnitude(magnitude);
    auto r = client->call(req, std::chrono::seconds(10));
    EXPECT_TRUE(r.has_value());
    return r.value_or(ironflight_msgs::srv::InjectFault_Response{});
  };
  auto r = call("imu", "flameout");
  EXPECT_FALSE(r.accepted());
  EXPECT_NE(r.message().find("flameout"), std::string::npos) << r.message();
  r = call("jet/7", "flameout");
  EXPECT_FALSE(r.accepted());
  EXPECT_NE(r.message().find("jet_7"), std::string::npos) << r.message();
  r = call("imu", "explode");
  EXPECT_FALSE(r.accepted());
  EXPECT_NE(r.message().find("unknown fault kind 'explode'"), std::string::npos) << r.message();
  r = call("jet/2", "flameout");  // the message's documented form is accepted
  EXPECT_TRUE(r.accepted()) << r.message();
  r = call("camera", "bias", 0.1);
  EXPECT_TRUE(r.accepted()) << r.message();
}

TEST(PlantNode, BadUrdfPathFailsConfigureWithAClearMessage) {
  NodeOptions o = plantOptions({});
  setParameter(o, "model", YAML::Node("/nonexistent/robot.urdf"), "launch_configs/x.yaml", 9);
  PlantUnderTest p(o);
  const auto outcome = p.node->configure();
  EXPECT_EQ(outcome.final_state, LifecycleStateId::Unconfigured);
  EXPECT_NE(p.node->lastError().find("/nonexistent/robot.urdf"), std::string::npos) << p.node->lastError();
  EXPECT_NE(p.node->lastError().find("model"), std::string::npos) << p.node->lastError();
}

TEST(PlantNode, MalformedUrdfFailsConfigureNamingTheFile) {
  const std::string path = "/tmp/ironflight_plant_node_bad_" + std::to_string(getpid()) + ".urdf";
  std::ofstream(path) << "<robot name='broken'><link name='a'>";
  NodeOptions o = plantOptions({});
  setParameter(o, "model", YAML::Node(path));
  PlantUnderTest p(o);
  EXPECT_EQ(p.node->configure().final_state, LifecycleStateId::Unconfigured);
  EXPECT_NE(p.node->lastError().find(path), std::string::npos) << p.node->lastError();
}

TEST(PlantNode, BadFaultParameterNamesFileAndLine) {
  // Parameters read as the launcher reads them, so each entry keeps its line.
  auto overridesFrom = [](const std::string& third_entry) {
    const std::string path = "/tmp/ironflight_plant_node_faults_" + std::to_string(getpid()) + ".yaml";
    std::ofstream(path) << "parameters:\n"              // 1
                           "  real_time_factor: 0.0\n"  // 2
                           "  faults:\n"                // 3
                           "    - \"imu:off:0.5\"\n"    // 4
                           "    - "
                        << third_entry << "\n";  // 5
    NodeOptions o;
    o.parameter_overrides = parameterOverridesFromYaml(YAML::LoadFile(path)["parameters"], path);
    return std::make_pair(o, path);
  };
  {
    auto [o, path] = overridesFrom("\"imu:flameout:1.0\"");  // flameout does not apply to a sensor
    PlantUnderTest p(o);
    EXPECT_EQ(p.node->configure().final_state, LifecycleStateId::Unconfigured);
    EXPECT_NE(p.node->lastError().find(path + ":5"), std::string::npos) << p.node->lastError();
    EXPECT_NE(p.node->lastError().find("flameout"), std::string::npos) << p.node->lastError();
  }
  {
    auto [o, path] = overridesFrom("{target: imu, kind: off}");  // no start
    PlantUnderTest p(o);
    EXPECT_EQ(p.node->configure().final_state, LifecycleStateId::Unconfigured);
    EXPECT_NE(p.node->lastError().find(path + ":5"), std::string::npos) << p.node->lastError();
    EXPECT_NE(p.node->lastError().find("missing field 'start'"), std::string::npos) << p.node->lastError();
  }
  {
    auto [o, path] = overridesFrom("imu:off");
    PlantUnderTest p(o);
    EXPECT_EQ(p.node->configure().final_state, LifecycleStateId::Unconfigured);
    EXPECT_NE(p.node->lastError().find("target:kind:start"), std::string::npos) << p.node->lastError();
  }
}

TEST(PlantNode, FaultsParameterSchedulesFaults) {
  NodeOptions o = plantOptions({"/observer"});
  setParameter(o, "faults", YAML::Load("- {target: imu, kind: off, start: 0.2, duration: 0.3}\n"));
  Context obs_ctx(isolatedOptions("observer"));
  Observer obs(obs_ctx);
  PlantUnderTest p(o);
  ASSERT_EQ(p.node->configure().final_state, LifecycleStateId::Inactive) << p.node->lastError();
  runUntil(p, obs, 0.8);
  obs.read([](Observer& o) {
    const auto inWindow = std::count_if(o.imu_.begin(), o.imu_.end(), [](double s) { return s >= 0.2 && s < 0.5; });
    EXPECT_EQ(inWindow, 0) << "IMU samples inside the scheduled off window";
    const auto after = std::count_if(o.imu_.begin(), o.imu_.end(), [](double s) { return s >= 0.5 && s <= 0.75; });
    EXPECT_NEAR(static_cast<double>(after), 100.0, 2.0) << "IMU did not come back after the window";
  });
}
