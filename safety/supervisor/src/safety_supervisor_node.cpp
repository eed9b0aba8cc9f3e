#include "ironflight/safety_supervisor/safety_supervisor_node.hpp"

#include <ironflight_msgs/msg/ControllerStatusPubSubTypes.h>
#include <ironflight_msgs/msg/EstimatorHealthPubSubTypes.h>
#include <ironflight_msgs/msg/FlightReferencePubSubTypes.h>
#include <ironflight_msgs/msg/HeartbeatPubSubTypes.h>
#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyCommandPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyEventPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyStatusPubSubTypes.h>
#include <ironflight_msgs/msg/JetCommandPubSubTypes.h>
#include <ironflight_msgs/msg/TetherStatePubSubTypes.h>
#include <ironflight_msgs/msg/ThrustEstimatePubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <sensor_msgs/msg/ImuPubSubTypes.h>

#include <iomanip>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>

#include "ironflight/framework/data_path.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/input_checks.hpp"
#include "ironflight/framework/msg_conversions.hpp"
#include "ironflight/framework/names.hpp"
#include "ironflight/jet_model/jet_model.hpp"
#include "ironflight/jet_model/turbine_state.hpp"
#include "ironflight/safety/safety_rules.hpp"

namespace ironflight::safety_supervisor {

using namespace framework;
namespace msg = ironflight_msgs::msg;

namespace {

// The rules library's Action is the wire value of SafetyStatus.action / SafetyEvent.action.
static_assert(static_cast<std::uint8_t>(safety::Action::None) == msg::SafetyStatus_Constants::ACTION_NONE);
static_assert(static_cast<std::uint8_t>(safety::Action::Warn) == msg::SafetyStatus_Constants::ACTION_WARN);
static_assert(static_cast<std::uint8_t>(safety::Action::Hold) == msg::SafetyStatus_Constants::ACTION_HOLD);
static_assert(static_cast<std::uint8_t>(safety::Action::Land) == msg::SafetyStatus_Constants::ACTION_LAND);
static_assert(static_cast<std::uint8_t>(safety::Action::JetsShutdown) ==
              msg::SafetyStatus_Constants::ACTION_JETS_SHUTDOWN);

// The telemetry's state byte is jet_model::TurbineState's value (turbineStateFromTelemetry).
static_assert(jet_model::matchesTelemetryStates(
    msg::JetTelemetry_Constants::STATE_OFF, msg::JetTelemetry_Constants::STATE_STARTING,
    msg::JetTelemetry_Constants::STATE_IDLE, msg::JetTelemetry_Constants::STATE_RUNNING,
    msg::JetTelemetry_Constants::STATE_STOPPING, msg::JetTelemetry_Constants::STATE_FAULT));

// A degraded estimator (e.g. camera dropout, running on the IMU) still flies
// the robot for a while (the rules bound how long: estimator_degraded_timeout);
// initializing, diverged and failed do not.
bool isHealthy(std::uint8_t status) {
  return status == msg::EstimatorHealth_Constants::STATUS_OK ||
         status == msg::EstimatorHealth_Constants::STATUS_DEGRADED;
}

class SafetySupervisorNode : public LifecycleNode {
 public:
  using LifecycleNode::LifecycleNode;

  std::vector<RuleApproach> closestApproaches() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<RuleApproach> out;
    for (const auto& r : monitor_.rules())
      out.push_back({r.name, r.peak, r.peak_time, r.threshold, r.hard_limit, r.fired});
    return out;
  }

 protected:
  CallbackResult on_configure(LifecycleStateId) override {
    auto& P = parameters();
    const auto rules_file = P.declare<std::string>("rules", "safety/rules/config/safety_defaults.yaml",
                                                   "safety parameters YAML (docs/safety.md)");
    auto critical = P.declare<std::vector<std::string>>(
        "critical_nodes", {}, "fully qualified names of the critical nodes; empty: the rules file's critical_nodes");
    const double rate =
        P.declare<double>("rate_hz", 200.0, "evaluation rate on the node clock", ParameterRange{1.0, 1000.0});
    auto_arm_ = P.declare<bool>("auto_arm", false, "arm on activation without an ARM command");
    const auto jet_file = P.declare<std::string>("jet_model", "models/ironflight-mk3/jets.yaml",
                                                 "turbine model YAML (thrust mismatch rule)");
    safety::SafetyParameters p;
    try {
      try {
        p = safety::loadSafetyParameters(resolveDataPath(rules_file));
      } catch (const std::exception& e) {
        throw std::runtime_error("cannot load the safety rules (parameter 'rules' = '" + rules_file +
                                 "'): " + e.what());
      }
      if (critical.empty()) critical = p.critical_nodes;
      p.critical_nodes.clear();
      for (const auto& n : critical)  // relative names live in the supervisor's namespace
        p.critical_nodes.push_back(!n.empty() && n[0] == '/' ? n : fullyQualifiedNodeName(nameSpace(), n));
      try {
        p.jet_model = jet_model::loadJetModelParameters(resolveDataPath(jet_file));
      } catch (const std::exception& e) {
        throw std::runtime_error("cannot load the jet model (parameter 'jet_model' = '" + jet_file + "'): " + e.what());
      }
      std::lock_guard<std::mutex> lock(mutex_);
      monitor_.initialize(p);
      snapshot_ = safety::SafetySnapshot{};
      critical_.clear();
      critical_.insert(p.critical_nodes.begin(), p.critical_nodes.end());
      operators_.clear();
      for (const auto& n : p.operator_nodes)
        operators_.insert(!n.empty() && n[0] == '/' ? n : fullyQualifiedNodeName(nameSpace(), n));
      monitor_ran_ = false;
      reset_pending_ = false;
      evaluation_error_.clear();
      arm_requested_ = false;
      note_.clear();
    } catch (const std::exception& e) {
      setError(e.what());
      IRONFLIGHT_ERROR(*this) << "configure failed: " << e.what();
      return CallbackResult::Failure;
    }
    if (!status_pub_) createPublishers();
    createSubscriptions();
    // Kept by the node, which releases it with the configuration (as the subscriptions).
    createTimer(std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate)), [this] { step(); });
    std::ostringstream nodes;
    for (const auto& n : p.critical_nodes) nodes << " " << n;
    std::ostringstream hz;
    hz << rate;
    log("configured: rules " + rules_file + ", " + hz.str() + " Hz, critical nodes:" + nodes.str() +
        (auto_arm_ ? ", auto_arm" : ""));
    return CallbackResult::Success;
  }

  CallbackResult on_activate(LifecycleStateId) override {
    std::lock_guard<std::mutex> lock(mutex_);
    const double now = clock().nowSeconds();
    // The operator reset: the transition deactivate -> activate un-latches.
    if (monitor_ran_) {
      monitor_.reset(now);
      reset_pending_ = true;  // decision() is the pre-reset one until the next evaluate()
    }
    if (snapshot_.emergency_stop) snapshot_.setEmergencyStop(false, now);  // released by the reset
    evaluation_error_.clear();  // the supervisor's own fault too; it comes back at once if it persists
    arm_requested_ = auto_arm_;
    note_.clear();
    log(std::string("activated") + (monitor_ran_ ? ": operator reset, latched actions cleared" : "") +
        (auto_arm_ ? ", armed (auto_arm)" : ", disarmed until ARM"));
    return CallbackResult::Success;
  }

  CallbackResult on_deactivate(LifecycleStateId) override {
    std::lock_guard<std::mutex> lock(mutex_);
    arm_requested_ = false;
    log("deactivated: disarmed; activate again to reset latched actions");
    return CallbackResult::Success;
  }

  // Every parameter sets a threshold or what is watched (the rules and jet model files, the critical nodes, the
  // rate): none changes while armed; while active and disarmed, LifecycleNode's rule (read on configure) applies.
  ParameterSetResult onSetParameter(const std::string& name, const YAML::Node& value) override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (arm_requested_)
        return {false,
                "armed: the supervisor's thresholds do not change while armed; disarm, deactivate and clean "
                "up, then set it"};
    }
    return LifecycleNode::onSetParameter(name, value);
  }

 private:
  // The publishers, once (kept across cleanup).
  void createPublishers() {
    const auto reliable = QosProfile{}.reliable().keepLast(10);
    status_pub_ = createPublisher<msg::SafetyStatusPubSubType>("/safety/status", reliable);
    event_pub_ = createPublisher<msg::SafetyEventPubSubType>("/safety/events", QosProfile{}.reliable().keepLast(100));
  }
  // The subscriptions, on every configure: kept by the node, which releases them with the configuration.
  void createSubscriptions() {
    const auto reliable = QosProfile{}.reliable().keepLast(10);
    createSubscription<sensor_msgs::msg::ImuPubSubType>("/imu", reliable, [this](const sensor_msgs::msg::Imu& m) {
      std::lock_guard<std::mutex> lock(mutex_);
      checkStamp(imu_stamps_, m.header().stamp());
      snapshot_.setImu(toEigen(m.orientation()), toEigen(m.angular_velocity()), toSeconds(m.header().stamp()));
    });
    createSubscription<nav_msgs::msg::OdometryPubSubType>(
        "/estimation/base", reliable, [this](const nav_msgs::msg::Odometry& m) {
          const Eigen::Quaterniond q = toEigen(m.pose().pose().orientation());
          // ROS convention: the twist is in child_frame_id (the base); the rules want world.
          const Eigen::Vector3d v_world = q * toEigen(m.twist().twist().linear());
          std::lock_guard<std::mutex> lock(mutex_);
          checkStamp(estimate_stamps_, m.header().stamp());
          snapshot_.setEstimate(toEigen(m.pose().pose().position()), q, v_world, snapshot_.estimate.healthy,
                                toSeconds(m.header().stamp()));
        });
    createSubscription<msg::EstimatorHealthPubSubType>(
        "/estimation/base/health", reliable, [this](const msg::EstimatorHealth& m) {
          requireEnumAtMost(m.status(), msg::EstimatorHealth_Constants::STATUS_FAILED, "estimator status");
          std::lock_guard<std::mutex> lock(mutex_);
          // DEGRADED counts as healthy for estimator_degraded_timeout only (the rules time it).
          snapshot_.setEstimatorHealth(isHealthy(m.status()),
                                       m.status() == msg::EstimatorHealth_Constants::STATUS_DEGRADED);
        });
    createSubscription<msg::JetTelemetryPubSubType>("/jets/telemetry", reliable, [this](const msg::JetTelemetry& m) {
      for (auto st : m.state()) requireEnumAtMost(st, msg::JetTelemetry_Constants::STATE_FAULT, "turbine state");
      std::lock_guard<std::mutex> lock(mutex_);
      checkStamp(telemetry_stamps_, m.header().stamp());
      const double t = toSeconds(m.header().stamp());
      for (std::size_t i = 0; i < safety::kJetCount; ++i)
        snapshot_.setJetTelemetry(i, m.throttle()[i], m.rpm()[i] / 1000.0,
                                  jet_model::turbineStateFromTelemetry(m.state()[i]), t);
    });
    // Jet control's own command: a lit turbine it stops without our shutdown is its fault verdict.
    createSubscription<msg::JetCommandPubSubType>("/jets/command", reliable, [this](const msg::JetCommand& m) {
      for (auto c : m.turbine_command())
        requireEnumAtMost(c, msg::JetCommand_Constants::TURBINE_STOP, "turbine_command");
      std::lock_guard<std::mutex> lock(mutex_);
      checkStamp(jet_command_stamps_, m.header().stamp());
      const double t = toSeconds(m.header().stamp());
      for (std::size_t i = 0; i < safety::kJetCount; ++i)
        snapshot_.setJetCommand(i, m.turbine_command()[i] == msg::JetCommand_Constants::TURBINE_STOP, t);
    });
    createSubscription<msg::ThrustEstimatePubSubType>(
        "/estimation/thrust", reliable, [this](const msg::ThrustEstimate& m) {
          std::lock_guard<std::mutex> lock(mutex_);
          checkStamp(thrust_stamps_, m.header().stamp());
          const double t = toSeconds(m.header().stamp());
          for (std::size_t i = 0; i < safety::kJetCount; ++i)
            snapshot_.setThrustEstimate(i, m.thrust()[i], m.thrust_variance()[i], m.efficiency()[i], t);
        });
    createSubscription<msg::FlightReferencePubSubType>(
        "/flight/reference", reliable, [this](const msg::FlightReference& m) {
          std::lock_guard<std::mutex> lock(mutex_);
          checkStamp(reference_stamps_, m.header().stamp());
          snapshot_.setReference(toEigen(m.com_position()), toEigen(m.base_orientation()),
                                 toSeconds(m.header().stamp()));
        });
    createSubscription<msg::ControllerStatusPubSubType>(
        "/controller/status", reliable, [this](const msg::ControllerStatus& m) {
          std::lock_guard<std::mutex> lock(mutex_);
          checkStamp(controller_stamps_, m.header().stamp());
          snapshot_.setControllerTiming(m.deadline_miss_ratio(), toSeconds(m.header().stamp()));
        });
    createSubscription<msg::TetherStatePubSubType>("/tether", reliable, [this](const msg::TetherState& m) {
      std::lock_guard<std::mutex> lock(mutex_);
      checkStamp(tether_stamps_, m.header().stamp());
      snapshot_.setRopeTension(m.tension(), toSeconds(m.header().stamp()));
    });
    // Heartbeats are wall-clock messages: their age is measured on arrival, on
    // the node clock the rules run on.
    createSubscription<msg::HeartbeatPubSubType>(
        "/heartbeat", QosProfile::defaults().bestEffort(), [this](const msg::Heartbeat& h) {
          std::lock_guard<std::mutex> lock(mutex_);
          if (operators_.count(h.node_name())) {
            snapshot_.setOperatorHeartbeat(clock().nowSeconds());
            return;
          }
          if (!critical_.count(h.node_name())) return;
          requireEnumAtMost(h.lifecycle_state_id(), static_cast<unsigned>(LifecycleStateId::ErrorProcessing),
                            "lifecycle_state_id");
          snapshot_.setNodeState(h.node_name(), static_cast<safety::NodeLifecycleState>(h.lifecycle_state_id()));
          snapshot_.setNodeHeartbeat(h.node_name(), clock().nowSeconds());
        });
    createSubscription<msg::SafetyCommandPubSubType>("/safety/command", reliable, [this](const msg::SafetyCommand& c) {
      onCommand(c);  // an unknown command is answered there ("rejected: unknown") and counted here
      requireInput(
          c.command() >= msg::SafetyCommand_Constants::ARM && c.command() <= msg::SafetyCommand_Constants::RESET,
          "unknown safety command");
    });
  }

  // Out-of-order or far-future stamps are refused: a future stamp would keep
  // an input fresh for the staleness rules for ever.
  void checkStamp(StampGate& gate, const builtin_interfaces::msg::Time& stamp) {
    gate.check(toSeconds(stamp), clock().nowSeconds());
  }

  void onCommand(const msg::SafetyCommand& c) {
    std::lock_guard<std::mutex> lock(mutex_);
    const double now = clock().nowSeconds();
    const bool active = currentState().id == LifecycleStateId::Active;
    const std::string why = c.reason().empty() ? "" : " (" + c.reason() + ")";
    std::string outcome;
    switch (c.command()) {
      case msg::SafetyCommand_Constants::ARM:
        if (!active) {
          outcome = "ARM rejected: the supervisor is not active";
        } else if (!evaluation_error_.empty()) {
          outcome = "ARM rejected: jets_shutdown latched by the supervisor's own fault (" + evaluation_error_ +
                    "); reset by deactivate + activate";
        } else if (!reset_pending_ && monitor_.decision().action >= safety::Action::JetsShutdown) {
          outcome =
              "ARM rejected: jets_shutdown latched by " + monitor_.decision().rule + "; reset by deactivate + activate";
        } else {
          arm_requested_ = true;
          outcome = "ARM accepted";
        }
        break;
      case msg::SafetyCommand_Constants::DISARM:
        arm_requested_ = false;
        outcome = "DISARM accepted";
        break;
      case msg::SafetyCommand_Constants::EMERGENCY_STOP:
        snapshot_.setEmergencyStop(true, now);
        arm_requested_ = false;
        outcome = "EMERGENCY_STOP accepted";
        break;
      case msg::SafetyCommand_Constants::RESET:
        outcome =
            "RESET rejected: latched actions are reset only by the lifecycle transition deactivate -> "
            "activate";
        break;
      default: outcome = "command " + std::to_string(static_cast<int>(c.command())) + " rejected: unknown";
    }
    note_ = outcome + why;
    log("t=" + formatTime(now) + " " + note_);
  }

  void step() {
    if (currentState().id != LifecycleStateId::Active) return;
    const double now = clock().nowSeconds();
    msg::SafetyStatus status;
    std::vector<safety::SafetyRecord> records;
    std::string disarmed_by;
    std::string evaluation_failed;  // the first failed evaluation since the reset: logged once
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const safety::SafetyDecision& d = monitor_.evaluate(snapshot_, now);
      if (d.status == safety::EvaluationStatus::Ok) {
        monitor_ran_ = true;
        reset_pending_ = false;
      } else if (evaluation_error_.empty()) {
        evaluation_error_ = std::string("evaluation failed (") + safety::toString(d.status) + "): " + d.status_message;
        evaluation_failed = evaluation_error_;
      }
      records = monitor_.takeRecords();
      // A supervisor that cannot evaluate its rules guards nothing: its own fault, which shuts the
      // jets down and stays latched until the operator reset, as a jets_shutdown rule would.
      const bool self_fault = !evaluation_error_.empty();
      const safety::Action action = self_fault ? safety::Action::JetsShutdown : d.action;
      if (action >= safety::Action::JetsShutdown && arm_requested_) {
        arm_requested_ = false;  // after the reset the operator arms again
        disarmed_by = self_fault ? "the supervisor's own fault" : d.rule;
      }
      status.header().stamp(toTimeMsg(clock().nowNs()));
      status.armed(arm_requested_ && action < safety::Action::JetsShutdown);
      status.action(static_cast<std::uint8_t>(action));
      status.latched(safety::isLatched(action));
      status.fired_rules(d.fired_rules);
      std::ostringstream text;
      if (self_fault) {
        text << "jets_shutdown by the supervisor's own fault: " << evaluation_error_
             << " (latched: deactivate + activate to reset)";
      } else if (d.action == safety::Action::None) {
        text << "nominal";
      } else {
        text << safety::toString(d.action) << " by " << d.rule << " since t=" << formatTime(d.since);
        if (safety::isLatched(d.action)) text << " (latched: deactivate + activate to reset)";
      }
      if (!note_.empty()) text << "; " << note_;
      status.message(text.str());
    }
    if (!evaluation_failed.empty())
      log("t=" + formatTime(now) + " the supervisor's own fault: " + evaluation_failed + " -> decision jets_shutdown");
    for (const auto& r : records) {
      msg::SafetyEvent e;
      e.header().stamp(toTimeMsg(r.time));
      e.header().frame_id(safety::toString(r.kind));  // fired | cleared | reset
      e.rule(r.rule);
      e.value(r.measured);
      e.threshold(r.threshold);
      e.action(static_cast<std::uint8_t>(r.action));
      event_pub_->publish(e);
      std::ostringstream line;
      line << "t=" << formatTime(r.time) << " " << safety::toString(r.kind) << " " << r.rule
           << " measured=" << r.measured << " threshold=" << r.threshold << " action=" << safety::toString(r.action)
           << " -> decision " << safety::toString(r.decision);
      if (!r.detail.empty()) line << " (" << r.detail << ")";
      log(line.str());
    }
    if (!disarmed_by.empty()) log("t=" + formatTime(now) + " disarmed: jets_shutdown by " + disarmed_by);
    status_pub_->publish(status);
  }

  static std::string formatTime(double t) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(3) << t;
    return s.str();
  }
  void log(const std::string& text) const { IRONFLIGHT_INFO(*this) << text; }

  std::mutex mutex_;
  StampGate imu_stamps_, estimate_stamps_, telemetry_stamps_, jet_command_stamps_, thrust_stamps_, reference_stamps_,
      controller_stamps_, tether_stamps_;
  safety::SafetyMonitor monitor_;
  safety::SafetySnapshot snapshot_;
  std::set<std::string> critical_;
  std::set<std::string> operators_;  // operator_nodes, fully qualified
  bool monitor_ran_ = false;         // evaluated since configure: an activation then is a reset
  bool reset_pending_ = false;       // reset at activation, not evaluated since
  // Why an evaluation failed (empty: none since the reset): the supervisor's own fault,
  // jets_shutdown latched until the operator reset.
  std::string evaluation_error_;
  bool auto_arm_ = false;
  bool arm_requested_ = false;  // ARM (or auto_arm) and no DISARM / e-stop / jets_shutdown since
  std::string note_;            // outcome of the last operator command, shown in the status message

  std::shared_ptr<Publisher<msg::SafetyStatusPubSubType>> status_pub_;
  std::shared_ptr<Publisher<msg::SafetyEventPubSubType>> event_pub_;
};

}  // namespace

std::vector<RuleApproach> closestApproaches(framework::LifecycleNode& node) {
  auto* supervisor = dynamic_cast<SafetySupervisorNode*>(&node);
  return supervisor ? supervisor->closestApproaches() : std::vector<RuleApproach>{};
}

void registerComponents() {
  ComponentRegistry::instance().add<SafetySupervisorNode>(
      "ironflight/SafetySupervisor",
      "independent safety guard: failsafe rules on raw sensors, estimates and node heartbeats; arming");
}

}  // namespace ironflight::safety_supervisor
