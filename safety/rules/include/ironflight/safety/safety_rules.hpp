// Safety supervisor rules: decides, from a snapshot of everything the
// supervisor listens to, which failsafe action the robot must take.
// Plain C++, no DDS: the supervisor node fills the snapshot from its
// subscriptions and calls evaluate() every cycle.
//
// Inputs (SafetySnapshot, each input carries its stamp on the rules' clock: a
// message's header stamp, a heartbeat's arrival time; an
// input never received has stamp kNever and its rules stay quiet, except the
// staleness/heartbeat rules which count from the start of monitoring):
//   - raw IMU attitude and angular rate;
//   - estimated base state (position, attitude, velocity) and estimator health;
//   - flight reference (position, attitude);
//   - per jet: commanded throttle, RPM, turbine state; thrust estimate + variance;
//   - rope tension;
//   - lifecycle state and last heartbeat of every node (name -> status);
//   - the flight controller's deadline-miss ratio (its /controller/status);
//   - operator emergency stop;
//   and the current time, passed to evaluate().
// Output (SafetyDecision): the action, max over fired rules, in PX4 failsafe
// precedence none < warn < hold < land < jets_shutdown; plus a record for
// every rule firing/clearing and every reset (log()).
//
// Each rule compares a measured value with a threshold. The condition is
// hysteretic (set above `threshold`, cleared only below `clear_threshold`) and
// must hold for `debounce` seconds before the rule fires. Rules whose action is
// hold or above are latched until reset(); warn-level rules clear by
// themselves once the condition clears. reset() forgets all rule state: a
// condition that still holds fires again after its debounce.
// evaluate() never throws: misuse (a call before initialize()) is the
// decision's status, and the evaluation then changes nothing.
// See docs/safety.md for every rule, its parameters and defaults.
#pragma once

#include "ironflight/jet_model/jet_model.hpp"
#include "ironflight/jet_model/jets.hpp"
#include "ironflight/jet_model/turbine_state.hpp"

#include <Eigen/Geometry>

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace ironflight::safety {

using jet_model::kJetCount;  // the robot's jets (jet_model/jets.hpp)
// Stamp of an input that was never received.
constexpr double kNever = -std::numeric_limits<double>::infinity();

// Failsafe actions in order of precedence (PX4 failsafe framework order).
enum class Action : std::uint8_t { None = 0, Warn = 1, Hold = 2, Land = 3, JetsShutdown = 4 };
// The action's YAML name: "none", "warn", "hold", "land", "jets_shutdown".
const char* toString(Action a);
Action parseAction(const std::string& name);  // throws std::invalid_argument
// The action of higher precedence of the two.
inline Action maxAction(Action a, Action b) { return a < b ? b : a; }
// Actions at or above hold are latched until reset().
inline bool isLatched(Action a) { return a >= Action::Hold; }

// The turbine's state as its ECU reports it (libs/jet_model; jet control uses the same type).
using jet_model::TurbineState;

// Same ids as lifecycle_msgs/msg/State and framework::LifecycleStateId, so a
// static_cast converts.
enum class NodeLifecycleState : std::uint8_t {
  Unknown = 0,
  Unconfigured = 1,
  Inactive = 2,
  Active = 3,
  Finalized = 4,
  Configuring = 10,
  CleaningUp = 11,
  ShuttingDown = 12,
  Activating = 13,
  Deactivating = 14,
  ErrorProcessing = 15
};

struct ImuInput {
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  // IMU frame in world
  Eigen::Vector3d angular_rate = Eigen::Vector3d::Zero();        // [rad/s], IMU frame
  double stamp = kNever;
};

struct BaseEstimateInput {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();            // [m], world
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  // base frame in world
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();     // [m/s], world
  bool healthy = false;                                          // estimator's own health flag
  // The estimator runs without position aiding (DEGRADED: e.g. the camera is
  // lost and it integrates the IMU alone). Healthy for a while only: see
  // SafetyParameters::estimator_degraded_timeout.
  bool degraded = false;
  double stamp = kNever;
};

struct FlightReferenceInput {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();
  double stamp = kNever;
};

struct JetInput {
  // From jet control telemetry.
  double commanded_throttle = 0.0;  // [%]
  double krpm = 0.0;                // [kRPM]
  TurbineState state = TurbineState::Off;
  double telemetry_stamp = kNever;
  // From the thrust estimator.
  double thrust_estimate = 0.0;    // [N]
  double thrust_variance = 0.0;    // [N^2]
  double thrust_efficiency = 1.0;  // [-] delivered / core thrust (the estimator's; 1 healthy)
  double estimate_stamp = kNever;
  // From jet control's command (/jets/command): it commands this turbine to stop.
  bool stop_commanded = false;
  double command_stamp = kNever;
};

// The flight controller's loop timing (ControllerStatus.deadline_miss_ratio).
struct ControllerTimingInput {
  double deadline_miss_ratio = 0.0;  // [-] cycles that ended after the next was due, last second
  double stamp = kNever;
};

struct NodeInput {
  NodeLifecycleState state = NodeLifecycleState::Unknown;
  double last_heartbeat = kNever;
};

// Everything the rules look at. The node updates one part per incoming
// message (the setters stamp it) and evaluates the whole.
struct SafetySnapshot {
  ImuInput imu;
  BaseEstimateInput estimate;
  FlightReferenceInput reference;
  std::array<JetInput, kJetCount> jets{};
  double rope_tension = 0.0;  // [N]
  double rope_tension_stamp = kNever;
  std::map<std::string, NodeInput> nodes;
  ControllerTimingInput controller;
  double operator_heartbeat = kNever;  // the newest heartbeat of an operator node (received on the rules' clock)
  bool emergency_stop = false;
  double emergency_stop_stamp = kNever;

  // Each setter replaces one input; stamp [s] is its time on the clock evaluate() is given.
  // Raw IMU: attitude (IMU frame in world) and angular rate [rad/s] in the IMU frame.
  void setImu(const Eigen::Quaterniond& attitude, const Eigen::Vector3d& angular_rate, double stamp);
  // Base estimate; keeps `degraded`, which only setEstimatorHealth sets.
  void setEstimate(const Eigen::Vector3d& position, const Eigen::Quaterniond& attitude,
                   const Eigen::Vector3d& linear_velocity, bool healthy, double stamp);
  // The flight controller's reference pose.
  void setReference(const Eigen::Vector3d& position, const Eigen::Quaterniond& attitude, double stamp);
  // Jet control telemetry: throttle [%], speed [kRPM], turbine state. The jet setters throw
  // std::out_of_range for jet >= kJetCount.
  void setJetTelemetry(std::size_t jet, double commanded_throttle, double krpm, TurbineState state, double stamp);
  // Thrust estimate [N], its variance [N^2] and efficiency [-] (delivered / core thrust).
  void setThrustEstimate(std::size_t jet, double thrust, double variance, double efficiency, double stamp);
  // Whether jet control's command (/jets/command) stops this turbine.
  void setJetCommand(std::size_t jet, bool stop_commanded, double stamp);
  // Estimator health from its health topic: healthy (OK or DEGRADED) and degraded (DEGRADED).
  void setEstimatorHealth(bool healthy, bool degraded);
  // Rope tension [N].
  void setRopeTension(double tension, double stamp);
  // A node's lifecycle state and its last heartbeat [s]; a node not seen before is added.
  void setNodeState(const std::string& name, NodeLifecycleState state);
  void setNodeHeartbeat(const std::string& name, double stamp);
  // The flight controller's deadline-miss ratio [-] over its last second of cycles.
  void setControllerTiming(double deadline_miss_ratio, double stamp);
  // Time [s] of the newest heartbeat from any operator node.
  void setOperatorHeartbeat(double stamp);
  // Operator emergency stop: pressed (true) or released.
  void setEmergencyStop(bool pressed, double stamp);
};

struct ThresholdRuleParameters {
  bool enabled = true;
  double threshold = 0.0;        // fires when the measured value exceeds this...
  double clear_threshold = 0.0;  // ...and its condition clears only below this (<= threshold)
  double debounce = 0.0;         // [s] the condition must hold this long before firing
  Action action = Action::Land;
  // Above this the rule fires at once, without debounce (a value no bounce can
  // excuse); +inf: none. Must be >= threshold.
  double hard_limit = std::numeric_limits<double>::infinity();
};

// Rules on a yes/no condition (measured value 1 or 0, threshold 0.5).
struct EventRuleParameters {
  bool enabled = true;
  double debounce = 0.0;  // [s]
  Action action = Action::Land;
};

struct SafetyParameters {
  // Geodesic angle on SO(3) between reference and estimated attitude [rad],
  // staged as the hazard grows (docs/safety.md, "Orientation error"):
  //   warn      20 deg for 0.2 s: the operator learns the margin is going;
  //   land      35 deg for 0.3 s (orientation_error): still controllable, come down;
  //   shutdown  60 deg for 0.3 s (orientation_error_growing): PX4's attitude
  //             failure detector (FD_FAIL_R/P 60 deg, FD_FAIL_R/P_TTRI 0.3 s)
  //             terminates the flight there; past it the jets push sideways or
  //             down and the tether is the only safe place for the robot;
  //   shutdown  30 deg for 2 s (orientation_error_persistent): ArduCopter's
  //             crash check (30 deg from the target for 2 s disarms): a landing
  //             that does not recover the attitude is a crash in slow motion.
  ThresholdRuleParameters orientation_error_warn{true, 0.35, 0.26, 0.2, Action::Warn};
  ThresholdRuleParameters orientation_error{true, 0.61, 0.44, 0.3, Action::Land, 0.79};
  ThresholdRuleParameters orientation_error_growing{true, 1.05, 0.87, 0.3, Action::JetsShutdown, 1.31};
  ThresholdRuleParameters orientation_error_persistent{true, 0.52, 0.44, 2.0, Action::JetsShutdown};
  // Tether: the crane hook hangs above crane_axis_xy (world x, y).
  Eigen::Vector2d crane_axis_xy = Eigen::Vector2d::Zero();                      // [m]
  ThresholdRuleParameters altitude_ceiling{true, 2.0, 1.9, 0.2, Action::Land};  // base z [m]
  ThresholdRuleParameters crane_distance{true, 1.0, 0.9, 0.2, Action::Land};    // horizontal [m]
  // Rope tension [N]. A snagged rope bounces the robot: the tension crosses
  // 450 N and falls below 400 N within 0.05-0.18 s, shorter than the debounce,
  // so above hard_limit the rule fires at once.
  ThresholdRuleParameters rope_tension{true, 450.0, 400.0, 0.2, Action::Land, 900.0};  // [N]
  // Estimator: age of the last estimate [s], and its health flag.
  ThresholdRuleParameters estimator_stale{true, 0.1, 0.05, 0.0, Action::JetsShutdown};
  // Unhealthy = not OK/DEGRADED, or DEGRADED (no position aiding) for longer
  // than estimator_degraded_timeout [s] (PX4 fails safe ~1 s after losing
  // position aiding): an IMU-only estimate drifts quadratically.
  EventRuleParameters estimator_unhealthy{true, 0.1, Action::JetsShutdown};
  double estimator_degraded_timeout = 1.0;  // [s]
  // Angle between the raw IMU attitude (mapped to the base) and the estimate [rad].
  ThresholdRuleParameters imu_estimate_disagreement{true, 0.17, 0.12, 0.2, Action::Land};
  Eigen::Quaterniond imu_to_base = Eigen::Quaterniond::Identity();  // base frame in the IMU frame
  // Compare only the tilt (gravity direction): the IMU's own yaw drifts.
  bool imu_disagreement_tilt_only = true;
  // Per jet, relative thrust deficit (expected - (estimate + k sigma)) / expected
  // while the turbine is lit (idle/running), with expected =
  // steadyStateThrust(lowest command over the last thrust_settle_time): a
  // turbine takes ~2 s to follow a throttle step up, so only a command held
  // that long has a steady state to compare with (and commands going down
  // never raise the expectation).
  ThresholdRuleParameters thrust_mismatch{true, 0.6, 0.4, 0.5, Action::JetsShutdown};
  double thrust_mismatch_sigma = 2.0;  // k: the estimate's variance gives it the benefit of the doubt
  double thrust_settle_time = 2.5;     // [s]
  // Per jet, efficiency loss 1 - e (e = delivered / core thrust, from the
  // thrust estimator) while the jet is lit and delivers at least
  // thrust_efficiency_min_thrust. The flight controller flies a partial loss
  // around (it gives that jet a smaller share), so this only warns: the
  // operator learns the jet is damaged and the margin smaller. A jet that
  // cannot carry its share shows up in the tracking rules.
  ThresholdRuleParameters thrust_efficiency_loss{true, 0.15, 0.10, 0.5, Action::Warn};
  double thrust_efficiency_min_thrust = 40.0;  // [N] below, e says little (as the estimator's reset)
  jet_model::JetModelParameters jet_model;     // loaded from models/<robot>/jets.yaml by the node
  // Per jet: the ECU reports the turbine in fault, or jet control commands a
  // lit turbine to stop while the supervisor has not decided jets_shutdown.
  // Jet control cuts a jet's fuel itself on its own faults (flameout, failed
  // start, telemetry loss, ECU fault, a throttle the ECU does not follow), so
  // thrust_mismatch no longer sees it lit: this rule does.
  EventRuleParameters jet_fault{true, 0.0, Action::JetsShutdown};
  // Critical nodes: leaving the active state, or heartbeat older than the threshold [s].
  std::vector<std::string> critical_nodes{"base_estimator", "thrust_estimator", "flight_controller", "jet_control"};
  EventRuleParameters node_inactive{true, 0.2, Action::JetsShutdown};
  ThresholdRuleParameters node_heartbeat{true, 0.5, 0.25, 0.0, Action::JetsShutdown};
  // The flight controller's deadline-miss ratio over its last second of
  // cycles [-]. Sporadic misses (a page fault, a log flush) cost one late
  // command; a controller late on a fifth of its cycles for a second flies
  // on stale estimates at a rate its gains were not tuned for: come down
  // while it still can (PX4 reports such overruns as "control loop
  // overrun" and its failure detector lands on the attitude that follows).
  ThresholdRuleParameters controller_deadline{true, 0.2, 0.1, 1.0, Action::Land};
  // The operator's link: age of the newest heartbeat from any of
  // operator_nodes (the launcher's lifecycle manager publishes one every
  // 100 ms) [s], watched once one was heard (as PX4's data-link loss: no link,
  // nothing lost). ArduCopter's FS_GCS_TIMEOUT is 5 s and PX4's COM_DL_LOSS_T
  // 10 s for vehicles far away; a tethered flight a few metres from its
  // operator loses the e-stop when it loses the link, so 2 s, then land: the
  // onboard supervisor decides alone.
  std::vector<std::string> operator_nodes{"/_lifecycle_manager"};
  ThresholdRuleParameters operator_heartbeat{true, 2.0, 1.0, 0.0, Action::Land};
  EventRuleParameters non_finite_input{true, 0.0, Action::JetsShutdown};
  EventRuleParameters emergency_stop{true, 0.0, Action::JetsShutdown};
  std::size_t log_capacity = 10000;
};

// Throws std::invalid_argument naming the first bad field. check_jet_model =
// false skips jet_model (for a file read before the jet model is loaded).
void validate(const SafetyParameters& p, bool check_jet_model = true);

// YAML (all keys optional, defaults above; unknown keys are errors):
//   crane_axis_xy: [x, y]
//   imu_to_base: [w, x, y, z]
//   imu_disagreement_tilt_only: true
//   thrust_mismatch_sigma: 2.0
//   thrust_settle_time: 2.5
//   thrust_efficiency_min_thrust: 40.0
//   estimator_degraded_timeout: 1.0
//   critical_nodes: [base_estimator, ...]
//   operator_nodes: [/_lifecycle_manager]
//   log_capacity: 10000
//   rules:
//     orientation_error_warn: {threshold: 0.35, clear_threshold: 0.26, debounce: 0.2, action: warn}
//     orientation_error: {enabled: true, threshold: 0.61, clear_threshold: 0.44, debounce: 0.3, action: land}
//     orientation_error_growing: {threshold: 1.05, clear_threshold: 0.87, debounce: 0.3, action: jets_shutdown}
//     orientation_error_persistent: {threshold: 0.52, clear_threshold: 0.44, debounce: 2.0, action: jets_shutdown}
//     rope_tension: {threshold: 450.0, clear_threshold: 400.0, debounce: 0.2, hard_limit: 900.0}  # hard_limit: optional
//     estimator_unhealthy: {enabled: true, debounce: 0.1, action: jets_shutdown}
//     controller_deadline: {threshold: 0.2, clear_threshold: 0.1, debounce: 1.0, action: land}
//     ...
// The jet model is not in this file (the node loads jets.yaml into jet_model).
// YAML errors name the source, line and field, validation errors the source and
// field; the result is validated except for
// jet_model.
SafetyParameters safetyParametersFromYaml(const YAML::Node& root, const std::string& source = "<yaml>");
// safetyParametersFromYaml on the file's contents; throws std::runtime_error naming the file.
SafetyParameters loadSafetyParameters(const std::string& yaml_file);

enum class RecordKind : std::uint8_t { Fired, Cleared, Reset };
// "fired", "cleared" or "reset".
const char* toString(RecordKind k);

// Whether evaluate() ran; misuse of the monitor is reported here, not thrown.
enum class EvaluationStatus : std::uint8_t { Ok, NotInitialized };
// "ok" or "not initialized".
const char* toString(EvaluationStatus s);

struct SafetyRecord {
  double time = 0.0;
  RecordKind kind = RecordKind::Fired;
  std::string rule;                // e.g. "orientation_error", "thrust_mismatch[2]", "node_heartbeat[jet_control]"
  double measured = 0.0;           // value when it fired / cleared
  double threshold = 0.0;          // fire threshold (clear threshold for a clearing)
  Action action = Action::None;    // the rule's action
  Action decision = Action::None;  // the supervisor's decision after this record
  std::string detail;              // e.g. the non-finite field's name
};

struct SafetyDecision {
  Action action = Action::None;
  std::string rule;    // the fired rule with the highest action (first in rule order on ties)
  double since = 0.0;  // time the action was last changed
  std::vector<std::string> fired_rules;
  // Ok: evaluate() judged the rules. Otherwise it did not run (misuse of the
  // monitor): the fields above are as before the call, status_message says why.
  EvaluationStatus status = EvaluationStatus::Ok;
  std::string status_message;
};

// State of one rule instance, for diagnostics.
struct RuleStatus {
  std::string name;
  bool available = false;  // its inputs were there at the last evaluation
  bool condition = false;  // hysteretic condition (before debounce)
  bool fired = false;
  double measured = 0.0;
  double threshold = 0.0;
  double clear_threshold = 0.0;
  double debounce = 0.0;
  double hard_limit = std::numeric_limits<double>::infinity();
  Action action = Action::None;
  // Closest approach to the threshold: the largest measured value since
  // initialize() (kept over reset()) and when it was seen; -inf / kNever
  // while the rule was never available.
  double peak = -std::numeric_limits<double>::infinity();
  double peak_time = kNever;
};

class SafetyMonitor {
 public:
  // Validates (throws std::invalid_argument) and forgets all state.
  void initialize(const SafetyParameters& parameters);
  // Evaluates every rule at time now. Never throws: before initialize() it
  // evaluates nothing and returns the decision with that status.
  const SafetyDecision& evaluate(const SafetySnapshot& snapshot, double now);
  // Operator reset: un-latches everything. Conditions still present fire again after debounce (at once
  // above a rule's hard_limit).
  // Throws std::logic_error before initialize(); logs a Reset record (rule "operator_reset").
  void reset(double now);

  // The current decision (that of the last evaluate() or reset(); none before).
  const SafetyDecision& decision() const { return decision_; }
  // Every rule instance in evaluation order, per-jet and per-node ones included ("thrust_mismatch[2]").
  const std::vector<RuleStatus>& rules() const { return rules_; }
  // The rule instance of that name, or nullptr; valid until the next initialize().
  const RuleStatus* rule(const std::string& name) const;
  // The last log_capacity records, oldest first.
  const std::deque<SafetyRecord>& log() const { return log_; }
  // Returns and clears the records not yet taken (for the node to publish).
  std::vector<SafetyRecord> takeRecords();
  // The parameters of the last initialize() (defaults before).
  const SafetyParameters& parameters() const { return p_; }

 private:
  std::set<std::string> seen_active_;  // critical nodes seen active since initialize()
  struct Measurement {
    bool available = false;
    double value = 0.0;
    std::string detail;
  };
  void addRule(const std::string& name, const ThresholdRuleParameters& p);
  void addRule(const std::string& name, const EventRuleParameters& p);
  // Which received inputs hold only finite values, so that the other rules may use them.
  struct InputCheck {
    std::vector<std::string> bad;  // the non-finite fields, named (non_finite_input)
    bool imu = false, estimate = false, reference = false, rope = false, controller = false;
    std::array<bool, kJetCount> jets{};  // telemetry and thrust estimate both received and finite
  };
  static Measurement flag(bool b, std::string detail = {});
  static Measurement value(bool available, double v, std::string detail = {});
  // Age of a stamp, or time since monitoring started for an input never received.
  double since(double stamp, double now) const;
  InputCheck checkInputs(const SafetySnapshot& s, bool now_finite) const;
  void fireNonFiniteTime(std::size_t bad_count, double now);
  // The rules, in initialize()'s order; index is the next rule's and advances past them.
  void evaluateOperatorAndInputRules(const SafetySnapshot& s, const InputCheck& inputs, std::size_t& index, double now);
  void evaluateFlightRules(const SafetySnapshot& s, const InputCheck& inputs, std::size_t& index, double now);
  void evaluateJetRules(const SafetySnapshot& s, const InputCheck& inputs, std::size_t& index, double now);
  void evaluateNodeRules(const SafetySnapshot& s, const InputCheck& inputs, std::size_t& index, double now);
  // Measurements of the rules that keep state between evaluations.
  Measurement estimatorHealth(const BaseEstimateInput& e, bool estimate_ok, double now);
  Measurement thrustDeficit(std::size_t jet, const JetInput& j, bool jet_ok, double now);
  Measurement jetFault(std::size_t jet, const JetInput& j);
  void update(std::size_t index, const Measurement& m, double now);
  void record(double now, RecordKind kind, const RuleStatus& rule, double threshold, const std::string& detail);
  Action currentAction() const;

  SafetyParameters p_;
  bool initialized_ = false;
  bool started_ = false;
  double start_time_ = 0.0;
  std::vector<RuleStatus> rules_;
  std::vector<bool> enabled_;
  std::vector<double> condition_since_;
  SafetyDecision decision_;
  std::deque<SafetyRecord> log_;
  std::vector<SafetyRecord> pending_;
  // Per jet (time, commanded throttle) over the last thrust_settle_time, as a
  // monotonic queue: the front is the window's minimum.
  std::array<std::deque<std::pair<double, double>>, kJetCount> command_window_;
  // Time the base estimator was first seen DEGRADED in the current stretch (kNever: not degraded).
  double degraded_since_ = kNever;
  // Per jet: jet control stopped a lit turbine without a supervisor shutdown (held while it commands stop).
  std::array<bool, kJetCount> stopped_by_jet_control_{};
  // Per jet: lit at the last evaluation without a stop command (a stop that follows is jet control's).
  std::array<bool, kJetCount> lit_without_stop_{};
};

// Geodesic distance on SO(3): the rotation angle of a^-1 b, in [0, pi].
double geodesicAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);
// Angle between the two frames' z axes (tilt only), in [0, pi].
double tiltAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

}  // namespace ironflight::safety
