// The SafetySupervisor component on DDS. The test is every other node: it
// publishes synthetic inputs (raw IMU, base estimate + health, reference,
// jets, thrust estimate, rope tension, heartbeats of the critical nodes) and
// steps simulated time by publishing /clock, one 5 ms tick (the supervisor's
// 200 Hz) at a time, waiting for the status of that tick. Nothing depends on
// wall-clock timing except the delivery of in-process messages.
#include <gtest/gtest.h>
#include <unistd.h>

#include <ironflight_msgs/msg/EstimatorHealthPubSubTypes.h>
#include <ironflight_msgs/msg/FlightReferencePubSubTypes.h>
#include <ironflight_msgs/msg/HeartbeatPubSubTypes.h>
#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyCommandPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyEventPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyStatusPubSubTypes.h>
#include <ironflight_msgs/msg/TetherStatePubSubTypes.h>
#include <ironflight_msgs/msg/ThrustEstimatePubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <rosgraph_msgs/msg/ClockPubSubTypes.h>
#include <sensor_msgs/msg/ImuPubSubTypes.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <set>

#include "ironflight/testing/dds_test_support.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/msg_conversions.hpp"
#include "ironflight/jet_model/jet_model.hpp"
#include "ironflight/safety_supervisor/safety_supervisor_node.hpp"

using namespace ironflight::framework;
namespace msg = ironflight_msgs::msg;
namespace SC = msg::SafetyCommand_Constants;
namespace SS = msg::SafetyStatus_Constants;

namespace {

constexpr double kTick = 0.005;  // the supervisor's default 200 Hz

// What the synthetic robot shows the supervisor in one tick: hovering on the
// tether, estimate and IMU agreeing with the reference, jets at 50 % giving the
// thrust the jet model implies, critical nodes active and beating.
struct Scene {
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  // IMU and estimate
  Eigen::Quaterniond reference = Eigen::Quaterniond::Identity();
  Eigen::Vector3d position{0.1, -0.1, 1.0};
  std::uint8_t health = msg::EstimatorHealth_Constants::STATUS_OK;
  double rope_tension = 60.0;  // [N] slack-ish rope while the jets carry the robot
  std::set<std::string> beating{"/base_estimator", "/flight_controller"};
};

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

class Harness {
 public:
  explicit Harness(const std::string& rules = "", bool auto_arm = false) {
    ironflight::safety_supervisor::registerComponents();
    NodeOptions o;
    o.use_sim_time = true;
    if (!rules.empty()) o.parameter_overrides["rules"] = {YAML::Node(rules), "", 0};
    if (auto_arm) o.parameter_overrides["auto_arm"] = {YAML::Node(true), "", 0};
    // One absolute and one relative name (resolved in the supervisor's namespace "/").
    YAML::Node critical;
    critical.push_back("/base_estimator");
    critical.push_back("flight_controller");
    o.parameter_overrides["critical_nodes"] = {critical, "", 0};
    node = ComponentRegistry::instance().create("ironflight/SafetySupervisor", ctx, "safety_supervisor", o);
    const auto q = QosProfile{}.reliable();
    clock = test.createPublisher<rosgraph_msgs::msg::ClockPubSubType>("/clock", q);
    imu = test.createPublisher<sensor_msgs::msg::ImuPubSubType>("/imu", q);
    estimate = test.createPublisher<nav_msgs::msg::OdometryPubSubType>("/estimation/base", q);
    health = test.createPublisher<msg::EstimatorHealthPubSubType>("/estimation/base/health", q);
    telemetry = test.createPublisher<msg::JetTelemetryPubSubType>("/jets/telemetry", q);
    thrust = test.createPublisher<msg::ThrustEstimatePubSubType>("/estimation/thrust", q);
    reference = test.createPublisher<msg::FlightReferencePubSubType>("/flight/reference", q);
    tether = test.createPublisher<msg::TetherStatePubSubType>("/tether", q);
    heartbeat = test.createPublisher<msg::HeartbeatPubSubType>("/heartbeat", QosProfile{}.bestEffort());
    command = test.createPublisher<msg::SafetyCommandPubSubType>("/safety/command", q);
    status_sub = test.createSubscription<msg::SafetyStatusPubSubType>(
        "/safety/status", QosProfile{}.reliable().keepLast(100), [this](const msg::SafetyStatus& s) {
          std::lock_guard<std::mutex> lock(mutex);
          statuses.push_back(s);
        });
    event_sub = test.createSubscription<msg::SafetyEventPubSubType>(
        "/safety/events", QosProfile{}.reliable().keepLast(100), [this](const msg::SafetyEvent& e) {
          std::lock_guard<std::mutex> lock(mutex);
          events.push_back(e);
        });
    jets = ironflight::jet_model::loadJetModelParameters("models/ironflight-mk3/jets.yaml");
    exec.add(*node);
    exec.add(test);
  }

  // Configures, activates and waits for discovery.
  void start() {
    ASSERT_TRUE(node->configure().accepted);
    ASSERT_EQ(node->currentState().id, LifecycleStateId::Inactive) << node->lastError();
    ASSERT_TRUE(node->activate().accepted);
    ASSERT_EQ(node->currentState().id, LifecycleStateId::Active);
    exec.spinUntil(
        [&] {
          return status_sub->matchedPublishers() == 1 && event_sub->matchedPublishers() == 1 &&
                 clock->matchedSubscriptions() >= 1 && imu->matchedSubscriptions() == 1 &&
                 tether->matchedSubscriptions() == 1 && command->matchedSubscriptions() == 1 &&
                 heartbeat->matchedSubscriptions() >= 1;
        },
        std::chrono::seconds(10));
    exec.spinUntil([] { return false; }, std::chrono::milliseconds(200));
    // The first /clock only arms the node's timer (first run one period later, as rclcpp).
    ++tick_index;
    t = static_cast<double>(tick_index) * kTick;
    rosgraph_msgs::msg::Clock c;
    c.clock(toTimeMsg(t));
    clock->publish(c);
    exec.spinUntil([] { return false; }, std::chrono::milliseconds(50));
  }

  // Publishes the scene stamped t + kTick, then steps /clock to it and waits
  // for the status of that evaluation.
  msg::SafetyStatus tick(const Scene& s) {
    ++tick_index;
    t = static_cast<double>(tick_index) * kTick;
    publishScene(s);
    exec.spinUntil([] { return false; }, std::chrono::milliseconds(8));  // inputs first
    rosgraph_msgs::msg::Clock c;
    c.clock(toTimeMsg(t));
    clock->publish(c);
    const auto want = toNanoseconds(toTimeMsg(t));
    msg::SafetyStatus out;
    const bool got = exec.spinUntil(
        [&] {
          std::lock_guard<std::mutex> lock(mutex);
          for (auto it = statuses.rbegin(); it != statuses.rend(); ++it)
            if (toNanoseconds(it->header().stamp()) == want) {
              out = *it;
              return true;
            }
          return false;
        },
        std::chrono::seconds(2));
    EXPECT_TRUE(got) << "no status for t=" << t;
    return out;
  }
  msg::SafetyStatus run(const Scene& s, double duration) {
    msg::SafetyStatus last;
    const int n = static_cast<int>(std::lround(duration / kTick));
    for (int k = 0; k < n; ++k) last = tick(s);
    return last;
  }

  void send(std::uint8_t cmd) {
    msg::SafetyCommand c;
    c.header().stamp(toTimeMsg(t));
    c.command(cmd);
    c.reason("test");
    command->publish(c);
    exec.spinUntil([] { return false; }, std::chrono::milliseconds(20));
  }

  std::vector<msg::SafetyEvent> takeEvents() {
    std::lock_guard<std::mutex> lock(mutex);
    auto e = events;
    events.clear();
    return e;
  }

  // Optional poison for the NaN test.
  double nan_position_x = 0.0;
  bool poison = false;

  Context ctx{ironflight::testing::isolatedOptions()};
  std::unique_ptr<LifecycleNode> node;
  Node test{ctx, "test_driver"};
  Executor exec;
  double t = 0.0;  // simulated time of the last /clock [s]
  long tick_index = 0;
  ironflight::jet_model::JetModelParameters jets;

 private:
  void publishScene(const Scene& s) {
    const auto stamp = toTimeMsg(t);
    sensor_msgs::msg::Imu m;
    m.header().stamp(stamp);
    m.orientation(toQuaternionMsg(s.attitude));
    imu->publish(m);

    nav_msgs::msg::Odometry o;
    o.header().stamp(stamp);
    Eigen::Vector3d p = s.position;
    if (poison) p.x() = std::numeric_limits<double>::quiet_NaN();
    o.pose().pose().position(toPointMsg(p));
    o.pose().pose().orientation(toQuaternionMsg(s.attitude));
    estimate->publish(o);

    msg::EstimatorHealth h;
    h.header().stamp(stamp);
    h.estimator("base");
    h.status(s.health);
    health->publish(h);

    msg::FlightReference r;
    r.header().stamp(stamp);
    r.com_position(toPointMsg(s.position));
    r.base_orientation(toQuaternionMsg(s.reference));
    r.phase(msg::FlightReference_Constants::PHASE_HOVER);
    reference->publish(r);

    const double throttle = 50.0;
    const double thrust_n = ironflight::jet_model::steadyStateThrust(jets, throttle);
    msg::JetTelemetry tm;
    tm.header().stamp(stamp);
    msg::ThrustEstimate te;
    te.header().stamp(stamp);
    for (int i = 0; i < 4; ++i) {
      tm.state()[i] = msg::JetTelemetry_Constants::STATE_RUNNING;
      tm.throttle()[i] = throttle;
      tm.rpm()[i] = 1000.0 * ironflight::jet_model::krpmFromThrust(jets, thrust_n);
      te.thrust()[i] = thrust_n;
      te.thrust_variance()[i] = 4.0;
      te.efficiency()[i] = 1.0;  // healthy jets (0, the message default, is a 100 % loss)
    }
    telemetry->publish(tm);
    thrust->publish(te);

    msg::TetherState ts;
    ts.header().stamp(stamp);
    ts.tension(s.rope_tension);
    ts.taut(true);
    tether->publish(ts);

    for (const auto& name : s.beating) {
      msg::Heartbeat hb;
      hb.header().stamp(stamp);
      hb.node_name(name);
      hb.lifecycle_state_id(static_cast<std::uint8_t>(LifecycleStateId::Active));
      heartbeat->publish(hb);
    }
  }

  std::shared_ptr<Publisher<rosgraph_msgs::msg::ClockPubSubType>> clock;
  std::shared_ptr<Publisher<sensor_msgs::msg::ImuPubSubType>> imu;
  std::shared_ptr<Publisher<nav_msgs::msg::OdometryPubSubType>> estimate;
  std::shared_ptr<Publisher<msg::EstimatorHealthPubSubType>> health;
  std::shared_ptr<Publisher<msg::JetTelemetryPubSubType>> telemetry;
  std::shared_ptr<Publisher<msg::ThrustEstimatePubSubType>> thrust;
  std::shared_ptr<Publisher<msg::FlightReferencePubSubType>> reference;
  std::shared_ptr<Publisher<msg::TetherStatePubSubType>> tether;
  std::shared_ptr<Publisher<msg::HeartbeatPubSubType>> heartbeat;
  std::shared_ptr<Publisher<msg::SafetyCommandPubSubType>> command;
  std::shared_ptr<Subscription<msg::SafetyStatusPubSubType>> status_sub;
  std::shared_ptr<Subscription<msg::SafetyEventPubSubType>> event_sub;
  std::mutex mutex;
  std::vector<msg::SafetyStatus> statuses;
  std::vector<msg::SafetyEvent> events;
};

}  // namespace

// (1) Nominal inputs fire nothing; jets are armed only after ARM, DISARM
// disarms, and RESET is rejected (with a message) while active.
TEST(SafetySupervisorNode, NominalInputsActionNoneArmedOnlyAfterArm) {
  Harness h;
  h.start();
  const Scene nominal;
  auto s = h.run(nominal, 0.5);
  EXPECT_EQ(s.action(), SS::ACTION_NONE) << s.message();
  EXPECT_TRUE(s.fired_rules().empty()) << s.message();
  EXPECT_FALSE(s.armed()) << "armed without an ARM command";
  EXPECT_FALSE(s.latched());

  h.send(SC::ARM);
  s = h.run(nominal, 1.0);
  EXPECT_EQ(s.action(), SS::ACTION_NONE) << s.message();
  EXPECT_TRUE(s.armed()) << s.message();
  EXPECT_NE(s.message().find("ARM accepted"), std::string::npos) << s.message();

  h.send(SC::RESET);
  s = h.tick(nominal);
  EXPECT_TRUE(s.armed());
  EXPECT_NE(s.message().find("RESET rejected"), std::string::npos) << s.message();

  h.send(SC::DISARM);
  s = h.tick(nominal);
  EXPECT_FALSE(s.armed());
  EXPECT_EQ(s.action(), SS::ACTION_NONE);
  EXPECT_TRUE(h.takeEvents().empty()) << "a rule fired on nominal inputs";
}

// (2) The measured attitude (IMU and estimate alike) tilts 0.8 rad away from
// the reference: after the 0.3 s debounce, jets_shutdown by orientation_error
// (the test's rules file gives that rule jets_shutdown; the default is land),
// with an event carrying the measured angle. It stays latched when the
// attitude recovers and an ARM is refused; deactivate + activate resets it.
TEST(SafetySupervisorNode, OrientationErrorShutsDownLatchesAndResetsOnReactivation) {
  Harness h("safety/supervisor/test/config/orientation_shutdown.yaml");
  h.start();
  Scene scene;
  h.run(scene, 0.2);
  h.send(SC::ARM);
  ASSERT_TRUE(h.tick(scene).armed());

  const double tilt = 0.8;
  scene.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()));
  const double t_tilt = h.t + kTick;  // first tick with the tilted attitude
  double t_fired = -1.0;
  msg::SafetyStatus s;
  for (int k = 0; k < 200 && t_fired < 0.0; ++k) {
    s = h.tick(scene);
    if (s.action() == SS::ACTION_JETS_SHUTDOWN) t_fired = h.t;
    else EXPECT_TRUE(s.armed());
  }
  ASSERT_GT(t_fired, 0.0) << "orientation error never fired";
  EXPECT_GE(t_fired - t_tilt, 0.3 - 1e-6) << "fired before the debounce";
  EXPECT_LE(t_fired - t_tilt, 0.3 + 2 * kTick + 1e-6) << "fired late";
  EXPECT_TRUE(contains(s.fired_rules(), "orientation_error")) << s.message();
  EXPECT_FALSE(contains(s.fired_rules(), "imu_estimate_disagreement")) << "IMU and estimate agree";
  EXPECT_FALSE(s.armed());
  EXPECT_TRUE(s.latched());
  h.exec.spinUntil([] { return false; }, std::chrono::milliseconds(20));
  auto events = h.takeEvents();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].rule(), "orientation_error");
  EXPECT_EQ(events[0].header().frame_id(), "fired");
  EXPECT_NEAR(events[0].value(), tilt, 1e-6);
  EXPECT_DOUBLE_EQ(events[0].threshold(), 0.61);
  EXPECT_EQ(events[0].action(), SS::ACTION_JETS_SHUTDOWN);
  EXPECT_NEAR(toSeconds(events[0].header().stamp()), t_fired, 1e-9);

  scene.attitude = Eigen::Quaterniond::Identity();  // recovered
  s = h.run(scene, 0.5);
  EXPECT_EQ(s.action(), SS::ACTION_JETS_SHUTDOWN) << "not latched";
  EXPECT_TRUE(s.latched());
  h.send(SC::ARM);
  s = h.tick(scene);
  EXPECT_FALSE(s.armed()) << "armed while jets_shutdown is latched";
  EXPECT_NE(s.message().find("ARM rejected"), std::string::npos) << s.message();
  h.send(SC::RESET);
  s = h.tick(scene);
  EXPECT_EQ(s.action(), SS::ACTION_JETS_SHUTDOWN) << "a RESET command must not un-latch";

  ASSERT_EQ(h.node->deactivate().final_state, LifecycleStateId::Inactive);
  ASSERT_EQ(h.node->activate().final_state, LifecycleStateId::Active);
  s = h.tick(scene);
  EXPECT_EQ(s.action(), SS::ACTION_NONE) << s.message();
  EXPECT_FALSE(s.latched());
  EXPECT_FALSE(s.armed()) << "re-armed without an ARM after the reset";
  h.exec.spinUntil([] { return false; }, std::chrono::milliseconds(20));
  events = h.takeEvents();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].rule(), "operator_reset");
  EXPECT_EQ(events[0].header().frame_id(), "reset");
  h.send(SC::ARM);
  s = h.run(scene, 0.4);
  EXPECT_TRUE(s.armed());
  EXPECT_EQ(s.action(), SS::ACTION_NONE);
}

// (3) A critical node's heartbeat stops while simulated time goes on: the
// node_heartbeat rule fires once its last beat is older than 0.5 s.
TEST(SafetySupervisorNode, CriticalNodeHeartbeatLossFires) {
  Harness h;
  h.start();
  Scene scene;
  auto s = h.run(scene, 0.3);
  ASSERT_EQ(s.action(), SS::ACTION_NONE) << s.message();
  // Its last beat arrived before the /clock of the last tick: stamped on the
  // node clock one tick earlier.
  scene.beating = {"/base_estimator"};
  const double t_last_beat = h.t - kTick;
  double t_fired = -1.0;
  for (int k = 0; k < 300 && t_fired < 0.0; ++k) {
    s = h.tick(scene);
    if (s.action() == SS::ACTION_JETS_SHUTDOWN) t_fired = h.t;
  }
  ASSERT_GT(t_fired, 0.0) << "heartbeat loss never fired";
  EXPECT_GT(t_fired - t_last_beat, 0.5 - 1e-6);
  EXPECT_LE(t_fired - t_last_beat, 0.5 + 2 * kTick + 1e-6);
  EXPECT_TRUE(contains(s.fired_rules(), "node_heartbeat[/flight_controller]")) << s.message();
  EXPECT_FALSE(contains(s.fired_rules(), "node_heartbeat[/base_estimator]")) << s.message();
  h.exec.spinUntil([] { return false; }, std::chrono::milliseconds(20));
  const auto events = h.takeEvents();
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events[0].rule(), "node_heartbeat[/flight_controller]");
  EXPECT_GT(events[0].value(), 0.5);
}

// (4) A NaN in the base estimate fires non_finite_input at once, and only it:
// the NaN is not mistaken for a huge altitude or crane distance.
TEST(SafetySupervisorNode, NonFiniteInputFires) {
  Harness h;
  h.start();
  Scene scene;
  auto s = h.run(scene, 0.3);
  ASSERT_EQ(s.action(), SS::ACTION_NONE) << s.message();
  h.poison = true;
  s = h.tick(scene);
  EXPECT_EQ(s.action(), SS::ACTION_JETS_SHUTDOWN) << s.message();
  EXPECT_EQ(s.fired_rules(), std::vector<std::string>{"non_finite_input"}) << s.message();
  h.exec.spinUntil([] { return false; }, std::chrono::milliseconds(20));
  const auto events = h.takeEvents();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].rule(), "non_finite_input");
  EXPECT_GE(events[0].value(), 1.0);  // number of non-finite fields
}

// (5) EMERGENCY_STOP: jets_shutdown at the next evaluation, disarmed; the
// reactivation (operator reset) releases it, and an ARM sent right after the
// activation (before the first evaluation after the reset) is accepted.
TEST(SafetySupervisorNode, EmergencyStopShutsDownUntilReactivation) {
  Harness h;
  h.start();
  Scene scene;
  h.run(scene, 0.2);
  h.send(SC::ARM);
  ASSERT_TRUE(h.tick(scene).armed());
  h.send(SC::EMERGENCY_STOP);
  auto s = h.tick(scene);
  EXPECT_EQ(s.action(), SS::ACTION_JETS_SHUTDOWN) << s.message();
  EXPECT_TRUE(contains(s.fired_rules(), "emergency_stop")) << s.message();
  EXPECT_FALSE(s.armed());
  s = h.run(scene, 0.2);
  EXPECT_EQ(s.action(), SS::ACTION_JETS_SHUTDOWN);
  ASSERT_EQ(h.node->deactivate().final_state, LifecycleStateId::Inactive);
  ASSERT_EQ(h.node->activate().final_state, LifecycleStateId::Active);
  h.send(SC::ARM);  // right after the reset, before its first evaluation
  s = h.run(scene, 0.1);
  EXPECT_EQ(s.action(), SS::ACTION_NONE) << s.message();
  EXPECT_TRUE(s.armed()) << s.message();
}

// auto_arm (the automated mission): armed at activation without ARM; an
// e-stop disarms; the reactivation (reset) arms again.
TEST(SafetySupervisorNode, AutoArmArmsAtActivationAndAgainAfterTheReset) {
  Harness h("", true);
  h.start();
  Scene scene;
  auto s = h.run(scene, 0.2);
  EXPECT_TRUE(s.armed()) << s.message();
  EXPECT_EQ(s.action(), SS::ACTION_NONE) << s.message();
  h.send(SC::EMERGENCY_STOP);
  s = h.tick(scene);
  EXPECT_FALSE(s.armed());
  EXPECT_EQ(s.action(), SS::ACTION_JETS_SHUTDOWN);
  ASSERT_EQ(h.node->deactivate().final_state, LifecycleStateId::Inactive);
  ASSERT_EQ(h.node->activate().final_state, LifecycleStateId::Active);
  s = h.run(scene, 0.1);
  EXPECT_TRUE(s.armed()) << s.message();
  EXPECT_EQ(s.action(), SS::ACTION_NONE) << s.message();
}

// Parameter sets (ros2 param set): refused while armed with the supervisor's
// reason, while active and disarmed with LifecycleNode's, accepted once
// cleaned up; the next configure reads the value.
TEST(SafetySupervisorNode, RefusesParameterChangesWhileArmedOrActiveAndTheNextConfigureReadsThem) {
  Harness h("", true);
  h.start();
  Scene scene;
  auto s = h.run(scene, 0.1);
  ASSERT_TRUE(s.armed()) << s.message();
  const ParameterAssignment rate{"rate_hz", "double", YAML::Node(100.0)};
  auto r = h.node->setParametersAtomically({rate});
  EXPECT_FALSE(r.successful);
  EXPECT_EQ(r.reason.rfind("armed: the supervisor's thresholds do not change while armed", 0), 0u) << r.reason;
  h.send(SC::DISARM);
  s = h.tick(scene);
  ASSERT_FALSE(s.armed());
  r = h.node->setParametersAtomically({rate});
  EXPECT_FALSE(r.successful);
  EXPECT_EQ(r.reason, "read on configure: deactivate and clean up, or set it before configure");
  ASSERT_EQ(h.node->deactivate().final_state, LifecycleStateId::Inactive);
  ASSERT_EQ(h.node->cleanup().final_state, LifecycleStateId::Unconfigured);
  r = h.node->setParametersAtomically({rate});
  EXPECT_TRUE(r.successful) << r.reason;
  ASSERT_EQ(h.node->configure().final_state, LifecycleStateId::Inactive) << h.node->lastError();
  EXPECT_EQ(h.node->parameters().get<double>("rate_hz"), 100.0);
}

// (6) A rules file that cannot be read, or holds an invalid field: configure
// fails and lastError() says which parameter, file and field.
TEST(SafetySupervisorNode, BadRulesFileFailsConfigureWithClearError) {
  {
    Harness h("safety/supervisor/test/config/no_such_file.yaml");
    const auto out = h.node->configure();
    EXPECT_EQ(out.final_state, LifecycleStateId::Unconfigured);
    const std::string err = h.node->lastError();
    EXPECT_NE(err.find("'rules'"), std::string::npos) << err;
    EXPECT_NE(err.find("no_such_file.yaml"), std::string::npos) << err;
  }
  {
    Harness h("safety/supervisor/test/config/bad_rules.yaml");
    const auto out = h.node->configure();
    EXPECT_EQ(out.final_state, LifecycleStateId::Unconfigured);
    const std::string err = h.node->lastError();
    EXPECT_NE(err.find("rope_tension.clear_threshold"), std::string::npos) << err;
  }
}
