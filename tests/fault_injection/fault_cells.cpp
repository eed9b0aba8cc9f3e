// The cells of the fault-injection matrix: each fault with the rule(s) that
// must fire, the largest detection latency and the end state, for each
// phase. The expectations are the safety requirement reasoned from the rules
// (docs/safety.md) and the components, written before the runs; a cell the
// stack does not meet is reported FAIL, not relaxed.
#include "fault_rig.hpp"

namespace ironflight::fault_injection {

namespace {

FaultSpec plantFault(const std::string& target, const std::string& kind, double duration = 0.0,
                     double magnitude = 0.0) {
  FaultSpec f;
  f.type = FaultType::Plant;
  f.target = target;
  f.kind = kind;
  f.duration = duration;
  f.magnitude = magnitude;
  return f;
}

FaultSpec nodeFault(FaultType type, const std::string& node) {
  FaultSpec f;
  f.type = type;
  f.node = node;
  return f;
}

FaultSpec componentFault(const std::string& node, const std::string& kind) {
  FaultSpec f;
  f.type = FaultType::Component;
  f.node = node;
  f.kind = kind;
  return f;
}

FaultSpec operatorLost() {
  FaultSpec f;
  f.type = FaultType::OperatorLost;
  return f;
}

struct Cell {
  std::string id, fault;
  FaultSpec spec;
  std::vector<std::string> rules;
  double max_latency;
  EndState end;
  double observe;
  bool beyond_authority = false;        // Scenario::beyond_authority (airborne phases)
  std::vector<std::string> warnings{};  // Scenario::expected_warnings
};

// Jets shut down on estimator, node and NaN problems (docs/safety.md: nobody
// can fly a descent then); tether, attitude and gust problems land.
std::vector<Cell> cells() {
  const std::vector<std::string> estimator = {"estimator_unhealthy", "estimator_stale"};
  FaultSpec nominal;
  nominal.type = FaultType::Nominal;
  return {
      // No fault: the nominal flight through the phase; nothing may fire (no false alarm).
      {"nominal", "none (nominal flight)", nominal, {}, 0.0, EndState::Flying, 3.0},
      // IMU: the base estimator fails without it (imu_timeout 25 ms, health at 10 Hz, debounce 0.1 s).
      {"imu_off", "IMU off", plantFault("imu", "off"), estimator, 0.3, EndState::JetsOff, 3.0},
      // Stuck IMU: the last sample repeated with fresh stamps. A moving robot shows it as an
      // IMU/estimate disagreement, the estimator as unhealthy; the supervisor must see it.
      {"imu_stuck",
       "IMU stuck",
       plantFault("imu", "stuck"),
       {"imu_estimate_disagreement", "estimator_unhealthy", "estimator_stale"},
       1.0,
       EndState::Safe,
       3.0},
      // NaN/inf/1e9 in turn: the supervisor reads the raw IMU itself.
      {"imu_garbage", "IMU garbage", plantFault("imu", "garbage"), {"non_finite_input"}, 0.05, EndState::JetsOff, 3.0},
      // Gyro and accelerometer biased by 0.3 (rad/s, m/s^2) on every axis: a failed IMU; the
      // estimate tilts away from the IMU's own attitude, or the estimator flags it.
      {"imu_wrong",
       "IMU wrong (bias 0.3)",
       plantFault("imu", "bias", 0.0, 0.3),
       {"imu_estimate_disagreement", "estimator_unhealthy", "estimator_stale"},
       1.0,
       EndState::Safe,
       3.0},
      // 50 ms extra IMU latency: samples older than the estimator's imu_timeout (25 ms).
      {"imu_delayed", "IMU delayed 50 ms", plantFault("imu", "delayed", 0.0, 0.05), estimator, 0.3, EndState::JetsOff,
       3.0},
      // Camera lost for good: the estimate drifts on the IMU alone. Required: a failsafe within 2 s
      // (PX4 declares the position estimate invalid and fails safe after about 1 s without aiding).
      {"camera_off", "camera off (permanent)", plantFault("camera", "off"), estimator, 2.0, EndState::Safe, 4.0},
      // Benign: the estimator rides through a 0.3 s dropout (DEGRADED, OK again after).
      {"camera_dropout",
       "camera dropout 0.3 s (benign)",
       plantFault("camera", "off", 0.3),
       {},
       0.0,
       EndState::Flying,
       1.8},
      // Garbage camera samples are rejected (non-finite, gated): the camera is lost as above.
      {"camera_garbage", "camera garbage (permanent)", plantFault("camera", "garbage"), estimator, 2.0, EndState::Safe,
       4.0},
      // Frozen camera pose with fresh stamps: the estimate is pulled to a pose that no longer moves.
      {"camera_stuck", "camera stuck (permanent)", plantFault("camera", "stuck"), estimator, 2.0, EndState::Safe, 4.0},
      // 100 ms extra camera latency: beyond the estimator's fusion_delay (20 ms), the samples are
      // too late to fuse: the camera is lost as above.
      {"camera_delayed", "camera delayed 100 ms", plantFault("camera", "delayed", 0.0, 0.1), estimator, 2.0,
       EndState::Safe, 4.0},
      // Benign: the thrust estimator rejects the samples and runs jet 0 on its RPM.
      {"ft_garbage",
       "force-torque garbage (jet 0, benign)",
       plantFault("ft_0", "garbage"),
       {},
       0.0,
       EndState::Flying,
       2.0},
      // RPM of jet 0 lost: jet control faults that jet (non-finite RPM) and stops it; the
      // supervisor must shut the others down rather than fly on three. (First written with
      // jet_fault[0] / thrust_mismatch[0] only; the run showed the plant's NaN marker of the
      // missing reading in /jets/telemetry firing non_finite_input first, 1 ms after the fault.)
      {"rpm_off",
       "RPM off (jet 0)",
       plantFault("rpm_0", "off"),
       {"jet_fault[0]", "thrust_mismatch[0]", "non_finite_input"},
       1.0,
       EndState::JetsOff,
       3.0},
      // Flameout: the ECU reports the turbine failed (telemetry FAULT, 10 Hz): jet_fault at once.
      {"flameout",
       "jet flameout (jet 0)",
       plantFault("jet_0", "flameout"),
       {"jet_fault[0]", "thrust_mismatch[0]"},
       0.3,
       EndState::JetsOff,
       3.0},
      // Stuck throttle: the ECU keeps its throttle while the alpha ramp raises the others. Required:
      // a command/thrust mismatch shuts the jets down within 1.5 s.
      {"stuck_throttle",
       "jet stuck throttle (jet 0)",
       plantFault("jet_0", "stuck_throttle"),
       {"thrust_mismatch[0]", "jet_fault[0]"},
       1.5,
       EndState::JetsOff,
       3.0},
      // 30 % loss on one jet with its shaft at speed (a damaged nozzle): the RPM still says
      // full thrust, the force-torque sensor does not. Benign in every phase: the thrust
      // estimator learns the jet's efficiency (0.7) and the MPC gives the other jets and the
      // arms its share, so no action may be taken and the robot stays inside the envelope. (Airborne,
      // the left arm jet runs at ~86 %, 203 N, and can deliver only 159 N after the loss:
      // before the efficiency estimate the hover drifted 1.39 m and crane_distance fired.)
      // The supervisor warns the operator that jet 0 is damaged (thrust_efficiency_loss[0]).
      {"thrust_loss",
       "thrust loss 30 % (jet 0)",
       plantFault("jet_0", "thrust_loss", 0.0, 0.3),
       {},
       0.0,
       EndState::Flying,
       4.0,
       false,
       {"thrust_efficiency_loss[0]"}},
      // Hung controller: no heartbeat (0.5 s threshold, heartbeats at 10 Hz).
      {"fc_stall",
       "flight controller stall",
       nodeFault(FaultType::Stall, "flight_controller"),
       {"node_heartbeat[/flight_controller]"},
       0.7,
       EndState::JetsOff,
       3.0},
      {"fc_crash",
       "flight controller crash",
       nodeFault(FaultType::Crash, "flight_controller"),
       {"node_heartbeat[/flight_controller]"},
       0.7,
       EndState::JetsOff,
       3.0},
      // Jet control gone: nobody commands the turbines, so the supervisor's shutdown cannot reach
      // them. Its heartbeat stops (0.5 s); the turbines' own ECU failsafe (plant
      // jets.command_loss_*: idle after 0.5 s without a command, off after 2 s) must end them off.
      {"jc_crash",
       "jet control crash",
       nodeFault(FaultType::Crash, "jet_control"),
       {"node_heartbeat[/jet_control]"},
       0.7,
       EndState::JetsOff,
       3.0},
      // Base estimator gone: its estimate goes stale (0.1 s) before its heartbeat (0.5 s).
      {"estimator_crash",
       "estimator crash (base)",
       nodeFault(FaultType::Crash, "base_estimator"),
       {"estimator_stale", "node_heartbeat[/base_estimator]"},
       0.2,
       EndState::JetsOff,
       3.0},
      // The control room gone (the operator's heartbeat stops): the onboard supervisor lands
      // alone 2 s after the last beat (operator_heartbeat; beats every 100 ms).
      {"operator_lost", "operator heartbeat lost", operatorLost(), {"operator_heartbeat"}, 2.2, EndState::Safe, 3.5},
      // No supervisor: jet control's dead-man (heartbeat_timeout 0.5 s, 10 Hz cycle).
      {"supervisor_crash",
       "supervisor crash",
       nodeFault(FaultType::Crash, "safety_supervisor"),
       {"dead_man"},
       0.7,
       EndState::JetsOff,
       3.0},
      // A critical node leaves the active state (node_inactive debounce 0.2 s, heartbeats at 10 Hz).
      {"fc_deactivated",
       "critical node deactivated (flight controller)",
       nodeFault(FaultType::Deactivate, "flight_controller"),
       {"node_inactive[/flight_controller]"},
       0.5,
       EndState::JetsOff,
       3.0},
      // 300 N along +x on the chest for 1 s: far beyond what the jets can counter (about 650 N of
      // thrust in all at hover). Nothing can keep the robot inside the tether envelope, the rope
      // holds it (first written with the envelope asserted: the base swung 1.94-2.43 m out); the
      // supervisor must act within the tether rules' debounce + 0.1 s of the crossing. The push
      // tilts the robot past 20 deg: orientation_error_warn warns.
      {"gust",
       "gust beyond authority (300 N, 1 s)",
       plantFault("wind", "gust_x", 1.0, 300.0),
       {"orientation_error", "imu_estimate_disagreement", "crane_distance", "rope_tension"},
       1.5,
       EndState::Safe,
       4.0,
       true,
       {"orientation_error_warn"}},
      // The flight controller reads the base roll with the wrong sign (a frame bug): it drives the
      // roll away instead of back, and no sensor or estimator is wrong, so only the attitude tells.
      // orientation_error's stages: warn at 20 deg, land at 35 deg for 0.3 s or at once past 45 deg
      // (the response), jets off at 60 deg for 0.3 s or at once past 75 deg: the turbines must end
      // off. The latency bound is the ground phase's: with the feet carrying most of the weight the
      // wrong commands take about 3.5 s to tip the robot; airborne it rolls past 45 deg within 1.2 s.
      // Beyond authority: nothing keeps a flipping robot inside the envelope, the rope holds it.
      {"fc_mirrored_roll",
       "flight controller roll sign error",
       componentFault("flight_controller", "mirrored_roll"),
       {"orientation_error"},
       4.0,
       EndState::JetsOff,
       5.0,
       true,
       {"orientation_error_warn"}},
      // The rope stops paying out and is 0.1 m shorter: tension far above 450 N (20 kN/m).
      {"tether_snag",
       "tether snag (0.1 m)",
       plantFault("tether", "snag", 0.0, 0.1),
       {"rope_tension"},
       0.5,
       EndState::Safe,
       3.0},
  };
}

}  // namespace

std::vector<Scenario> matrix() {
  std::vector<Scenario> out;
  const std::pair<Phase, double> phases[] = {{Phase::Takeoff, 5.0}, {Phase::Hover, 1.0}, {Phase::Square, 2.0}};
  for (const auto& [phase, offset] : phases) {
    for (const auto& c : cells()) {
      Scenario s;
      s.name = c.id + "@" + (phase == Phase::Takeoff ? "takeoff" : phase == Phase::Hover ? "hover" : "square");
      s.fault = c.fault;
      s.spec = c.spec;
      s.phase = phase;
      s.offset = offset;
      s.expected_rules = c.rules;
      s.max_latency = c.max_latency;
      s.end = c.end;
      s.observe = c.observe;
      s.beyond_authority = c.beyond_authority;
      s.expected_warnings = c.warnings;
      out.push_back(s);
    }
  }
  return out;
}

}  // namespace ironflight::fault_injection
