// The `mission:` section of a launch config (docs/mission.md): an ordered list
// of steps (lifecycle transitions, safety commands, waits on observed
// conditions), the conditions that abort the mission, and the progress period.
//
//   mission:
//     steps:
//       - {transition: configure, components: [all]}
//       - {safety_command: arm}
//       - {wait: jets_lit, timeout: 20}      # simulated seconds
//     abort_on: [jets_shutdown]
//     progress_period: 1.0                   # wall seconds
//
// Input: the YAML node LaunchConfig::extra (the launch parser keeps it) and the
// launch's component names. Output: a validated MissionConfig; errors are
// MissionConfigError "file:line: message", like the rest of the launch schema.
#pragma once

#include <string>
#include <vector>

#include "ironflight/framework/launch_config.hpp"

namespace ironflight::mission {

struct MissionConfigError : framework::LaunchError {
  using framework::LaunchError::LaunchError;
};

enum class StepKind { Transition, SafetyCommand, Wait, Fault, Expect };

// The safety action an `expect` step waits for (at least this severe).
enum class ExpectedAction { Land, JetsShutdown };

// What a wait step waits for (all observed on the graph, see MissionMonitor).
enum class WaitCondition {
  JetsLit,      // /jets/telemetry: every turbine IDLE or RUNNING
  JetsOff,      // /jets/telemetry: every turbine OFF
  JetsStopped,  // /jets/telemetry: every turbine OFF or FAULT (a failed turbine stays FAULT)
  Landed,       // /flight/reference phase PHASE_LANDED
  Armed,        // /safety/status armed
  Disarmed,     // /safety/status not armed
  Time,         // `timeout` simulated seconds pass (a pause; never fails)
};

enum class SafetyCommandKind { Arm, Disarm, EmergencyStop, Reset };

// Conditions that end the mission as failed while they hold.
enum class AbortCondition {
  JetsShutdown,      // /safety/status action JETS_SHUTDOWN (or such a /safety/events record)
  Land,              // /safety/status action LAND or worse
  ControllerFailed,  // /controller/status status STATUS_FAILED
  JetFault,          // /jets/telemetry a turbine in FAULT
  TippedOver,        // ground-truth attitude error > tip_over_deg with the feet on the ground
};

struct MissionStep {
  StepKind kind = StepKind::Transition;
  std::string transition;               // Transition: configure | activate | deactivate | cleanup | shutdown
  std::vector<std::string> components;  // Transition: launch component names ("all" expanded, in listed order)
  SafetyCommandKind command = SafetyCommandKind::Arm;  // SafetyCommand
  WaitCondition condition = WaitCondition::JetsLit;    // Wait
  // Fault: a plant fault requested over the plant's inject_fault service,
  // starting `fault_delay_s` simulated seconds after the step runs.
  std::string fault_target, fault_kind;  // plant names: imu, jet_0, tether, ...; off, flameout, snag, ...
  double fault_duration_s = 0.0;         // 0 = permanent
  double fault_magnitude = 0.0;          // kind specific (docs/plant_node.md)
  double fault_delay_s = 0.0;
  std::string fault_service = "/plant/inject_fault";
  // Expect: a /safety/events record `fired` with at least `expect_action`,
  // from one of `expect_rules` (a name without [..] matches every instance;
  // empty: any rule), stamped at or after the last fault's start.
  ExpectedAction expect_action = ExpectedAction::JetsShutdown;
  std::vector<std::string> expect_rules;
  // Wait / Expect: simulated seconds before the step fails. SafetyCommand: simulated
  // seconds for /safety/status to confirm arm / disarm (default 5).
  double timeout_s = 0.0;
  int line = 0;
  std::string describe() const;  // e.g. "wait jets_lit (timeout 20 s)"
};

struct MissionConfig {
  bool present = false;  // the launch config has a `mission:` section
  std::vector<MissionStep> steps;
  std::vector<AbortCondition> abort_on;
  double progress_period_s = 1.0;  // wall seconds between progress lines; 0: none
  // tipped_over: the largest ground-truth attitude error (base vs reference)
  // allowed in the phases with the feet on the ground (take-off ramp,
  // descent, landing ramp, landed) [deg].
  double tip_over_deg = 10.0;
  // Wall seconds without a new /clock before a wait fails (the simulation
  // stopped advancing, so simulated timeouts would never expire).
  double clock_stall_timeout_s = 30.0;
  int line = 0;
};

// Parses `mission` (may be a null node: present = false). component_names:
// the launch's components, in listed order ("all" expands to them).
MissionConfig parseMissionConfig(const YAML::Node& mission, const std::string& file,
                                 const std::vector<std::string>& component_names);
// The same on a parsed launch config (its `extra` node and components).
MissionConfig missionFromLaunchConfig(const framework::LaunchConfig& launch);

// The names the mission schema uses ("jets_lit", "emergency_stop", "tipped_over", ...).
std::string toString(WaitCondition c);
std::string toString(SafetyCommandKind c);
std::string toString(AbortCondition c);
std::string toString(ExpectedAction a);

}  // namespace ironflight::mission
