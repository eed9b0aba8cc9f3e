// Jet control: turns the flight controller's throttle setpoints into the
// commands sent to the four turbines' ECUs, at 10 Hz (the rate of the
// turbines' own controllers), and owns the interlocks that sit between the
// flight software and the fuel.
//
// Inputs, one JetControlInput per step():
//   - throttle setpoints [%] for the 4 jets, with the time they were produced;
//   - the safety supervisor's state (active, jets armed, shutdown requested)
//     and the time of its last heartbeat;
//   - turbine telemetry per jet (shaft speed [kRPM], measured or estimated
//     thrust [N], the status reported by the turbine's ECU, receive time);
//   - the current time [s].
// Outputs (JetControlOutput), per jet:
//   - throttle command [%] in 0..100, limited and slew-rate limited;
//   - turbine command: none / start / stop (a level, repeated every cycle);
//   - the controller's view of the turbine state (TurbineState, libs/jet_model);
//   - the thrust expected from the command at steady state [N] (not zero at
//     idle: a lit turbine always pushes), from libs/jet_model.
// Plus an event log: every state change and every interlock that acted, with
// the reason.
//
// Per-jet state machine (see docs/jet_control.md):
//   off -> starting -> idle <-> running -> shutting_down -> off
//   any state -> fault on flameout, telemetry loss, failed start, an ECU fault,
//   or (lit) an ECU throttle that does not follow the command (stuck throttle).
//
// Interlocks:
//   - no throttle above idle unless the supervisor is active and has armed the jets;
//   - a supervisor shutdown request acts in the same step (the very next output);
//   - dead-man: supervisor heartbeat older than heartbeat_timeout -> shut down;
//   - stale setpoints: hold the last one, then ramp to idle.
// A shutdown (requested or dead-man) stays latched until the supervisor
// disarms the jets with a live heartbeat and no shutdown request; only then may
// arming start the turbines again.
// step() never throws: misuse (a step before initialize(), a non-finite time)
// is the output's status, and the step then changes nothing.
#pragma once

#include "ironflight/jet_model/jet_model.hpp"
#include "ironflight/jet_model/jets.hpp"
#include "ironflight/jet_model/turbine_state.hpp"

#include <array>
#include <cstddef>
#include <deque>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace ironflight::jet_control {

using jet_model::kJetCount;  // the robot's jets (jet_model/jets.hpp)

// Both the controller's view of a jet and what the jet's ECU reports it is doing.
using jet_model::toString;
using jet_model::TurbineState;
enum class TurbineCommand { None, Start, Stop };
// Whether step() ran; misuse of the controller is reported here, not thrown.
enum class StepStatus { Ok, NotInitialized, NonFiniteTime };

// Lower-case names for logs: "none", "start", "stop"; "ok", "not initialized", "non-finite time".
const char* toString(TurbineCommand c);
const char* toString(StepStatus s);

struct JetControlParameters {
  double period = 0.1;  // [s] nominal step (10 Hz); dt of the first step
  // Throttle limits [%]: commands stay in [idle_throttle, throttle_max] while lit.
  double idle_throttle = 0.0;  // what the ECU is sent at idle (idle thrust is not 0)
  double throttle_max = 100.0;
  double slew_rate_up = 50.0;     // [%/s]
  double slew_rate_down = 100.0;  // [%/s]
  // running -> idle once both setpoint and command are within this of idle [%].
  double idle_band = 0.5;
  // Start-up (ignition, preheat, spool-up to idle takes seconds).
  double start_timeout = 30.0;        // [s] starting -> fault if idle not reached by then
  double start_rpm_check_time = 8.0;  // [s] by then the shaft must turn at least...
  double start_rpm_min_krpm = 5.0;    // [kRPM] ...this fast, or -> fault
  double idle_reached_krpm = 33.0;    // [kRPM] starting -> idle above this
  double flameout_krpm = 28.0;        // [kRPM] idle/running and below this -> fault (flameout)
  double off_krpm = 5.0;              // [kRPM] shutting_down -> off below this; restarts allowed
  double telemetry_timeout = 0.5;     // [s] no telemetry for longer -> fault
  double heartbeat_timeout = 0.5;     // [s] dead-man on the supervisor heartbeat
  double setpoint_hold_after = 0.3;   // [s] older setpoints: hold the last fresh one
  double setpoint_ramp_after = 1.0;   // [s] older still: ramp to idle...
  double stale_ramp_rate = 10.0;      // [%/s] ...at this rate
  // Throttle feedback (stuck throttle): while lit, the throttle the ECU
  // reports it applies must lie within throttle_feedback_tolerance of the
  // commands sent over the last throttle_feedback_delay (the ECU samples the
  // command at its own 10 Hz and reports at 10 Hz, so it lags by up to two
  // cycles). Outside it for longer than throttle_feedback_debounce -> fault.
  double throttle_feedback_tolerance = 5.0;  // [%]
  double throttle_feedback_delay = 0.25;     // [s]
  double throttle_feedback_debounce = 0.3;   // [s]
  // Frozen echo (a throttle stuck near the command, e.g. in a steady hover,
  // where the tolerance above cannot see it): while lit, over the ECU reports
  // received in the last throttle_frozen_window, the commands the ECU must
  // have sampled in that time (sent from the first report to the last one
  // minus throttle_feedback_delay) moved by more than
  // throttle_frozen_command_span while the reported throttle moved by no more
  // than throttle_echo_resolution -> fault at once. A live ECU's report moves
  // with every command it samples.
  double throttle_frozen_window = 0.6;        // [s]
  double throttle_frozen_command_span = 0.3;  // [%]
  double throttle_echo_resolution = 0.05;     // [%]
  std::size_t event_log_capacity = 1000;
  // Turbine model (libs/jet_model), for the expected thrust of a command.
  jet_model::JetModelParameters turbine;
};

// Throws std::invalid_argument naming the first bad field.
void validate(const JetControlParameters& p);

// Reads the fields above from a YAML map (all keys optional, unknown keys are
// errors), e.g. {slew_rate_up: 40.0, heartbeat_timeout: 0.3}; `turbine` is
// not in it: pass the jet model (loadJetModelParameters("models/.../jets.yaml")).
// YAML errors name the file, line and field, validation errors the file and field; the result is
// validated.
JetControlParameters loadJetControlParameters(const std::string& yaml_file,
                                              const jet_model::JetModelParameters& turbine);

struct SupervisorState {
  bool active = false;              // supervisor lifecycle state is active
  bool jets_armed = false;          // supervisor allows the jets to run above idle
  bool shutdown_requested = false;  // supervisor wants the fuel cut now
};

struct TurbineTelemetry {
  double krpm = 0.0;                        // shaft speed [kRPM]
  double thrust = 0.0;                      // measured or estimated thrust [N] (only quoted in events)
  TurbineState status = TurbineState::Off;  // what the ECU reports
  double stamp = -1e300;                    // receive time [s]; default: never received
  // Throttle the ECU reports it applies [%]; NaN: not reported (no feedback check).
  // Last, so that {krpm, thrust, status, stamp} initialisers keep their meaning.
  double throttle = std::numeric_limits<double>::quiet_NaN();
};

struct JetControlInput {
  double now = 0.0;                                   // [s]
  std::array<double, kJetCount> throttle_setpoint{};  // [%]
  double setpoint_stamp = -1e300;                     // [s] default: never received
  SupervisorState supervisor;
  double supervisor_heartbeat = -1e300;  // [s] last heartbeat; default: never
  std::array<TurbineTelemetry, kJetCount> telemetry{};
};

struct JetOutput {
  double throttle = 0.0;  // [%] 0..100
  TurbineCommand command = TurbineCommand::None;
  TurbineState state = TurbineState::Off;
  double expected_thrust = 0.0;  // [N] steady-state thrust of the command; 0 unless lit
};

struct JetControlOutput {
  double stamp = 0.0;
  std::array<JetOutput, kJetCount> jets{};
  // Per jet: distance [%] of the ECU's reported throttle from the recent commands (0 when
  // within them, or not checked), the throttle_feedback measurement.
  std::array<double, kJetCount> throttle_feedback_error{};
  // Per jet: over the last throttle_frozen_window, how far the commands the ECU
  // must have sampled moved [%] and how far its reported throttle moved [%]
  // (0 / 0 until enough reports).
  std::array<double, kJetCount> frozen_command_span{};
  std::array<double, kJetCount> frozen_echo_span{};
  bool shutdown_latched = false;  // a shutdown/dead-man is holding the jets off
  bool dead_man_tripped = false;  // the supervisor heartbeat is missing right now
  bool setpoint_stale = false;
  // Ok: this is the step's output. Otherwise the step did not run (misuse of the
  // controller): nothing above changed since the last step that did (all jets off
  // before initialize()), and status_message says why.
  StepStatus status = StepStatus::Ok;
  std::string status_message;
};

struct JetControlEvent {
  double time = 0.0;
  int jet = -1;  // 0..3, or -1 for all jets / the controller
  TurbineState from = TurbineState::Off;
  TurbineState to = TurbineState::Off;
  std::string what;    // e.g. "state", "interlock", "dead_man", "start_refused"
  std::string reason;  // human-readable, with the figures
};

class JetController {
 public:
  // Validates (throws std::invalid_argument) and resets all state: jets off.
  void initialize(const JetControlParameters& parameters);
  // One control cycle. Never throws: before initialize() or with a non-finite
  // input.now it changes nothing and returns the output with that status.
  const JetControlOutput& step(const JetControlInput& input);
  // The last step()'s output, status included (all jets off before the first step).
  const JetControlOutput& getOutput() const { return output_; }
  // The parameters of the last initialize() (defaults before).
  const JetControlParameters& parameters() const { return p_; }

  // Event log: the last event_log_capacity events, oldest first.
  const std::deque<JetControlEvent>& events() const { return events_; }
  // Returns and clears the events logged so far (for a node to publish them).
  std::vector<JetControlEvent> takeEvents();

 private:
  struct Jet {
    TurbineState state = TurbineState::Off;
    double entered = 0.0;   // time the state was entered
    double throttle = 0.0;  // last throttle command
    bool start_refused_logged = false;
    // (time, throttle) sent while lit, over the last max(throttle_feedback_delay, throttle_frozen_window)
    std::deque<std::pair<double, double>> sent;
    double feedback_mismatch_since = -1.0;         // < 0: reported throttle within tolerance
    std::deque<std::pair<double, double>> echoes;  // (stamp, reported throttle) while lit, last throttle_frozen_window
  };
  // What the supervisor and the setpoints allow this step, the same for every jet.
  struct StepPlan {
    double now = 0.0;
    double dt = 0.0;        // [s] for the slew limits
    bool stop_all = false;  // shutdown latched
    bool start_wanted = false;
    bool throttle_allowed = false;  // above idle
    bool jets_armed = false;
    bool ramp = false;  // setpoints very stale or rejected: ramp to idle
  };
  // The output unchanged but for its status (a step that cannot run).
  const JetControlOutput& refuse(StepStatus status, const std::string& message);
  // Dead-man and the shutdown latch; returns whether the dead-man is tripped.
  bool updateShutdownLatch(const JetControlInput& in, double now);
  // Setpoint freshness: fresh -> held_setpoint_, stale -> hold, very stale -> ramp.
  // Returns whether the setpoints are fresh; sets plan.ramp.
  bool updateSetpoints(const JetControlInput& in, StepPlan& plan);
  // One jet's faults, state machine and command; returns whether the interlock holds it at idle.
  bool stepJet(std::size_t i, const TurbineTelemetry& tel, const StepPlan& plan);
  // Faults that apply to every state: telemetry lost, ECU fault.
  void checkTelemetry(std::size_t i, const TurbineTelemetry& tel, bool telemetry_ok, double telemetry_age, double now);
  // Stuck throttle: the ECU's reported throttle outside the recent commands for too long.
  void checkThrottleFeedback(std::size_t i, const TurbineTelemetry& tel, bool lit, bool telemetry_ok, double now);
  // Stuck throttle: the commands moved, the ECU's report did not.
  void checkFrozenEcho(std::size_t i, const TurbineTelemetry& tel, bool lit, bool telemetry_ok, double now);
  // The state machine's transitions of this step.
  void advanceState(std::size_t i, const TurbineTelemetry& tel, bool telemetry_ok, double target, const StepPlan& plan);
  // The command for the state reached in this very step, into output_.jets[i].
  void commandJet(std::size_t i, double target, const StepPlan& plan);
  void transition(std::size_t i, TurbineState to, double now, const std::string& reason);
  void log(double now, int jet, TurbineState from, TurbineState to, const std::string& what, const std::string& reason);

  JetControlParameters p_;
  bool initialized_ = false;
  bool has_last_time_ = false;
  double last_time_ = 0.0;
  std::array<Jet, kJetCount> jets_{};
  std::array<double, kJetCount> held_setpoint_{};  // last fresh setpoint
  bool have_setpoint_ = false;
  bool shutdown_latched_ = false;
  bool dead_man_was_tripped_ = false;
  bool stale_logged_ = false;
  bool ramp_logged_ = false;
  bool interlock_logged_ = false;
  JetControlOutput output_;
  std::deque<JetControlEvent> events_;
  std::vector<JetControlEvent> pending_;  // not yet handed out by takeEvents()
};

}  // namespace ironflight::jet_control
