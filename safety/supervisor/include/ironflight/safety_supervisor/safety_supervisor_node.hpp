// Component `ironflight/SafetySupervisor`: the dedicated, independent guard of
// the flight stack, a thin lifecycle node over ironflight::safety::SafetyMonitor
// (safety/rules). It listens to the raw sensors and to every critical node, not
// to the loop's own verdicts, fills a safety::SafetySnapshot, evaluates it at
// `rate_hz` on the node clock (simulated time in lockstep) and publishes the
// decision. See docs/safety_supervisor.md.
//
// Ports (absolute topics; remap in the launch config):
//   in   /imu                     sensor_msgs/Imu                 raw IMU attitude and rate
//   in   /estimation/base         nav_msgs/Odometry               base estimate (pose, twist)
//   in   /estimation/base/health  ironflight_msgs/EstimatorHealth estimator health (OK/DEGRADED = healthy)
//   in   /jets/telemetry          ironflight_msgs/JetTelemetry    throttle, rpm, turbine state
//   in   /jets/command            ironflight_msgs/JetCommand      which turbines jet control commands to STOP
//   in   /estimation/thrust       ironflight_msgs/ThrustEstimate  thrust and variance per jet
//   in   /flight/reference        ironflight_msgs/FlightReference reference attitude and position
//   in   /tether                  ironflight_msgs/TetherState     rope tension
//   in   /controller/status       ironflight_msgs/ControllerStatus the flight controller's deadline-miss ratio
//   in   /heartbeat               ironflight_msgs/Heartbeat       lifecycle state + liveliness of critical nodes
//   in   /safety/command          ironflight_msgs/SafetyCommand   ARM, DISARM, EMERGENCY_STOP (RESET: see below)
//   out  /safety/status           ironflight_msgs/SafetyStatus    every evaluation; stamp = node clock
//   out  /safety/events           ironflight_msgs/SafetyEvent     one per rule record (fired/cleared/reset)
// Parameters: rules (safety YAML), critical_nodes (fully qualified names;
//   empty = the rules file's list), rate_hz (200), auto_arm (false),
//   jet_model (turbine YAML, for the thrust mismatch rule).
//   All are read on configure. A set (ros2 param set) is refused while armed
//   ("armed: the supervisor's thresholds do not change while armed ..."),
//   refused while active (LifecycleNode's rule), accepted otherwise; the next
//   configure reads it.
// Reset policy: latched actions are cleared only by the lifecycle transition
//   deactivate -> activate (on_activate calls SafetyMonitor::reset). A RESET
//   command is rejected (logged) in every state.
#pragma once

#include <string>
#include <vector>

namespace ironflight::framework {
class LifecycleNode;
}

namespace ironflight::safety_supervisor {
// Adds "ironflight/SafetySupervisor" to the framework's ComponentRegistry.
void registerComponents();

// How close one rule instance came to firing since the supervisor was
// configured (safety::RuleStatus::peak): for the tests' false-alarm margins.
struct RuleApproach {
  std::string name;        // "orientation_error", "thrust_mismatch[2]", ...
  double peak = 0.0;       // largest measured value (-inf: never available)
  double peak_time = 0.0;  // [s] node clock when it was seen
  double threshold = 0.0;
  double hard_limit = 0.0;  // +inf: none
  bool fired = false;
};
// The rule instances of `node` if it is an ironflight/SafetySupervisor
// created by this library (configured), else empty. Thread-safe.
std::vector<RuleApproach> closestApproaches(framework::LifecycleNode& node);
}  // namespace ironflight::safety_supervisor
