#include "ironflight/jet_control_node/jet_control_node.hpp"

#include <ironflight_msgs/msg/HeartbeatPubSubTypes.h>
#include <ironflight_msgs/msg/JetCommandPubSubTypes.h>
#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyStatusPubSubTypes.h>

#include <iostream>
#include <mutex>

#include "ironflight/framework/data_path.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/input_checks.hpp"
#include "ironflight/framework/msg_conversions.hpp"
#include "ironflight/jet_control/jet_control.hpp"
#include "ironflight/jet_model/turbine_state.hpp"

namespace ironflight::jet_control_node {

using namespace framework;
namespace msg = ironflight_msgs::msg;
namespace jc = ironflight::jet_control;

namespace {

// The telemetry's state byte is jet_model::TurbineState's value (turbineStateFromTelemetry).
static_assert(jet_model::matchesTelemetryStates(
    msg::JetTelemetry_Constants::STATE_OFF, msg::JetTelemetry_Constants::STATE_STARTING,
    msg::JetTelemetry_Constants::STATE_IDLE, msg::JetTelemetry_Constants::STATE_RUNNING,
    msg::JetTelemetry_Constants::STATE_STOPPING, msg::JetTelemetry_Constants::STATE_FAULT));

class JetControlNode : public LifecycleNode {
 public:
  using LifecycleNode::LifecycleNode;

 protected:
  CallbackResult on_configure(LifecycleStateId) override {
    const double rate = parameters().declare<double>("rate_hz", 10.0, "control rate", ParameterRange{1.0, 100.0});
    supervisor_ = parameters().declare<std::string>("supervisor_node", "/safety_supervisor",
                                                    "fully qualified name of the safety supervisor");
    const auto jet_file =
        parameters().declare<std::string>("jet_model", "models/ironflight-mk3/jets.yaml", "turbine model YAML");
    const auto params_file = parameters().declare<std::string>("jet_control", "", "JetControlParameters YAML");
    try {
      const auto turbine = jet_model::loadJetModelParameters(resolveDataPath(jet_file));
      jc::JetControlParameters p;
      if (params_file.empty()) {
        p.turbine = turbine;
        p.period = 1.0 / rate;
      } else {
        p = jc::loadJetControlParameters(resolveDataPath(params_file), turbine);
      }
      controller_.initialize(p);
    } catch (const std::exception& e) {
      setError(e.what());
      IRONFLIGHT_ERROR(*this) << "configure failed: " << e.what();
      return CallbackResult::Failure;
    }
    command_pub_ = createPublisher<msg::JetCommandPubSubType>("/jets/command", QosProfile{}.reliable().keepLast(10));
    // The subscriptions and the timer are kept by the node, which releases them with the configuration.
    createSubscription<msg::JetCommandPubSubType>(
        "/jets/setpoint", QosProfile{}.reliable().keepLast(10), [this](const msg::JetCommand& m) {
          requireFinite(m.throttle().begin(), m.throttle().end(), "throttle");  // the last good setpoint stays
          std::lock_guard<std::mutex> lock(mutex_);
          setpoint_stamps_.check(toSeconds(m.header().stamp()), clock().nowSeconds());
          for (std::size_t i = 0; i < jc::kJetCount; ++i) input_.throttle_setpoint[i] = m.throttle()[i];
          input_.setpoint_stamp = toSeconds(m.header().stamp());
        });
    createSubscription<msg::SafetyStatusPubSubType>(
        "/safety/status", QosProfile{}.reliable().keepLast(10), [this](const msg::SafetyStatus& s) {
          requireEnumAtMost(s.action(), msg::SafetyStatus_Constants::ACTION_JETS_SHUTDOWN, "action");
          std::lock_guard<std::mutex> lock(mutex_);
          status_stamps_.check(toSeconds(s.header().stamp()), clock().nowSeconds());
          input_.supervisor.jets_armed = s.armed();
          input_.supervisor.shutdown_requested = s.action() >= msg::SafetyStatus_Constants::ACTION_JETS_SHUTDOWN;
          input_.supervisor_heartbeat = toSeconds(s.header().stamp());
        });
    createSubscription<msg::HeartbeatPubSubType>(
        "/heartbeat", QosProfile::defaults().bestEffort(), [this](const msg::Heartbeat& h) {
          if (h.node_name() != supervisor_) return;
          requireEnumAtMost(h.lifecycle_state_id(), static_cast<unsigned>(LifecycleStateId::ErrorProcessing),
                            "lifecycle_state_id");
          std::lock_guard<std::mutex> lock(mutex_);
          input_.supervisor.active = h.lifecycle_state_id() == static_cast<std::uint8_t>(LifecycleStateId::Active);
        });
    createSubscription<msg::JetTelemetryPubSubType>(
        "/jets/telemetry", QosProfile{}.reliable().keepLast(10), [this](const msg::JetTelemetry& t) {
          for (auto st : t.state()) requireEnumAtMost(st, msg::JetTelemetry_Constants::STATE_FAULT, "turbine state");
          std::lock_guard<std::mutex> lock(mutex_);
          const double now = clock().nowSeconds();
          for (std::size_t i = 0; i < jc::kJetCount; ++i) {
            input_.telemetry[i].krpm = t.rpm()[i] / 1000.0;
            input_.telemetry[i].thrust = t.thrust_measured()[i];
            input_.telemetry[i].status = jet_model::turbineStateFromTelemetry(t.state()[i]);
            input_.telemetry[i].throttle = t.throttle()[i];  // what the ECU applies (stuck-throttle check)
            input_.telemetry[i].stamp = now;
          }
        });
    // Aligned to the multiples of the period: the flight controller plans its
    // throttle segments on that absolute 10 Hz grid (docs/flight_controller.md).
    createTimer(
        std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate)), [this] { step(); },
        TimerPhase::AlignedToPeriod);
    return CallbackResult::Success;
  }

 private:
  void step() {
    if (currentState().id != LifecycleStateId::Active) return;
    jc::JetControlOutput out;
    double now = 0.0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      input_.now = now = clock().nowSeconds();
      out = controller_.step(input_);
    }
    if (out.status != jc::StepStatus::Ok) {
      // Misuse of the controller, not a turbine fault: command nothing new. The ECUs keep the
      // last command and fall back to their own command-loss failsafe, as when jet control is lost.
      if (!step_refused_)
        IRONFLIGHT_WARN(*this) << "t=" << now << " step refused (" << jc::toString(out.status)
                               << "): " << out.status_message << "; no jet command until it runs" << std::endl;
      step_refused_ = true;
      return;
    }
    if (step_refused_) IRONFLIGHT_WARN(*this) << "t=" << now << " steps again";
    step_refused_ = false;
    msg::JetCommand cmd;
    cmd.header().stamp(toTimeMsg(clock().nowNs()));
    for (std::size_t i = 0; i < jc::kJetCount; ++i) {
      cmd.throttle()[i] = out.jets[i].throttle;
      cmd.turbine_command()[i] =
          out.jets[i].command == jc::TurbineCommand::Start  ? msg::JetCommand_Constants::TURBINE_START
          : out.jets[i].command == jc::TurbineCommand::Stop ? msg::JetCommand_Constants::TURBINE_STOP
                                                            : msg::JetCommand_Constants::TURBINE_NO_CHANGE;
    }
    command_pub_->publish(cmd);
    for (const auto& e : controller_.takeEvents())
      IRONFLIGHT_INFO(*this) << "t=" << e.time << " jet " << e.jet << " " << e.what << ": " << e.reason;
  }

  std::string supervisor_;
  jc::JetController controller_;
  bool step_refused_ = false;  // the last step was refused (logged once per stretch)
  std::mutex mutex_;
  StampGate setpoint_stamps_, status_stamps_;  // rejects out-of-order and far-future stamps
  jc::JetControlInput input_;
  std::shared_ptr<Publisher<msg::JetCommandPubSubType>> command_pub_;
};

}  // namespace

void registerComponents() {
  ComponentRegistry::instance().add<JetControlNode>(
      "ironflight/JetControl", "10 Hz turbine throttle and start/stop with the supervisor's interlocks");
}

}  // namespace ironflight::jet_control_node
