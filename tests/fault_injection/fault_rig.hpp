// Fault-injection rig for the safety supervisor (issue 6): one cell of the
// faults x flight phases matrix is one deterministic lockstep scenario of the
// whole flight stack, brought up in one process from
// launch_configs/takeoff_hover_short.yaml as tests/closed_loop does (plant +
// base/thrust estimators + jet control + safety supervisor + flight
// controller), plus two nodes of the rig:
//
//   /fault_rig       a lockstep participant (listed in the plant's
//                    lockstep_participants) with a timer on every tick; the
//                    node faults (crash = the component's node destroyed,
//                    deactivate = its lifecycle transition) run inside that
//                    timer at the fault's tick, so the plant waits for them
//                    and they happen between two ticks, not at a wall time;
//                    it also beats for the operator on /heartbeat every
//                    100 ms (as the launcher's lifecycle manager does) until
//                    the operator_lost fault stops it;
//   /fault_observer  listens only: /flight/reference (phases), /safety/status,
//                    /safety/events, /jets/telemetry, /jets/command,
//                    /ground_truth/base, /tether.
//
// Fault start times are the start of the cell's phase plus an offset, the
// phase start computed from the first PHASE_TAKEOFF reference (the end of the
// spool-up, simulated time) and the flight controller's durations in the
// launch config (takeoff_duration, climb_duration, square legs): never wall
// time. Plant faults go to /plant/inject_fault with that start time seconds of
// simulated time ahead of it; stalls use Node::stallDuring (decided per tick).
//
// Each component runs on its own single-threaded executor (a stall is exact
// per tick with one thread; a crashed node's executor is stopped before the
// node is destroyed). The plant drops participants that leave the graph
// (lockstep_on_timeout: drop). A scenario stops as soon as its end state is
// decided (docs/safety.md, "Fault-injection matrix").
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace ironflight::fault_injection {

// Flight phases of a cell: the alpha ramp (PHASE_TAKEOFF), hover, square.
enum class Phase { Takeoff, Hover, Square };
const char* toString(Phase p);

// How the fault is made.
enum class FaultType {
  Plant,         // a plant fault request: target, kind, duration, magnitude (docs/plant_node.md)
  Stall,         // Node::stallDuring on `node` from the fault time on (alive, acking, doing nothing)
  Crash,         // `node` destroyed in-process at the fault tick (its executor stopped first)
  Deactivate,    // lifecycle transition "deactivate" of `node` at the fault tick
  Component,     // a fault request on /faults/inject for the component `node` (target "/<node>"): `kind`
  OperatorLost,  // the operator's heartbeat (the rig beats as the launcher's lifecycle manager) stops
  Nominal,       // no fault: the nominal flight, nothing may fire (false alarms)
  None,          // not expressible by the plant or the stack: the cell is reported, not run
};

struct FaultSpec {
  FaultType type = FaultType::None;
  std::string target, kind;  // plant faults (kind also for component faults)
  double duration = 0.0;     // [s], 0 = permanent
  double magnitude = 0.0;
  std::string node;     // component name in the launch config ("flight_controller")
  std::string why_not;  // FaultType::None: why the cell cannot be expressed
};
std::string describe(const FaultSpec& f);

// Expected end state at the end of the observation.
enum class EndState {
  JetsOff,  // every turbine shut down (telemetry STOPPING, OFF or FAULT)
  Safe,     // jets off, or a controlled descent/landing (LAND latched, reference descending)
  Flying,   // no action, every turbine lit, the mission goes on
};
const char* toString(EndState e);

struct Scenario {
  std::string name;   // "imu_off@takeoff": fault @ phase
  std::string fault;  // fault column of the table ("imu off")
  FaultSpec spec;
  Phase phase = Phase::Takeoff;
  double offset = 5.0;  // [s] simulated, after the phase started
  // The first response (the supervisor's first action, or jet control's own
  // shutdown of all four jets when the supervisor is gone: "dead_man") must
  // name one of these rules (a name without [..] matches every instance).
  // Empty: benign, nothing may fire in the whole observation.
  std::vector<std::string> expected_rules;
  // Warn-level rules (advisory: the robot flies on, they are not a response)
  // that must fire after the fault and within the observation; any other
  // warning before the first response fails the cell, as does one before the fault.
  std::vector<std::string> expected_warnings;
  double max_latency = 0.0;  // [s] simulated, fault start -> first response
  EndState end = EndState::JetsOff;
  double observe = 3.0;  // [s] simulated after the fault start at most
  // A fault beyond control authority (a gust no thrust can counter, a jet
  // that cannot deliver its share): nothing can keep the robot inside the
  // tether envelope, the rope holds it. Instead of "never past the envelope"
  // the cell asserts that the supervisor responds at most the tether rules'
  // debounce + kEnvelopeReactionLag after the ground-truth base leaves it.
  bool beyond_authority = false;
};

// Beyond-authority cells: the supervisor's estimate trails the ground truth and
// it evaluates at its own rate; this is the allowance on top of the debounce [s].
constexpr double kEnvelopeReactionLag = 0.1;

// The whole matrix (every fault x phase cell, also the ones that cannot run).
std::vector<Scenario> matrix();

struct Result {
  std::string name;
  bool ran = false;
  std::string not_run;  // why the cell was not run (not expressible, phase not in the mission)
  bool pass = false;
  std::vector<std::string> failures;  // why it failed
  double phase_start = -1.0;          // [s] simulated
  double fault_time = -1.0;           // [s] simulated
  std::string response;               // rules of the first response ("estimator_stale", "dead_man", "" = none)
  std::string response_action;        // "jets_shutdown", "land", ..., "" = none
  double latency = -1.0;              // [s] simulated
  std::vector<std::string> fired;     // every rule that fired (from /safety/events), in order
  std::vector<std::string> warnings;  // the warn-level ones among them ("rule@time")
  std::string end_state;              // observed: "jets off", "landing", "flying", or what was seen
  double max_horizontal = 0.0, max_height = 0.0;  // ground-truth base, from the phase start [m]
  double left_envelope = -1.0;  // [s] simulated, the base first outside the tether envelope (-1: never)
  double max_tension = 0.0;     // [N]
  double sim_end = 0.0;         // [s] simulated time when the scenario stopped
  // Every supervisor rule's closest approach to its threshold over the run
  // (safety_supervisor::closestApproaches; empty if the supervisor is gone).
  struct Approach {
    std::string rule;
    double peak = 0.0, peak_time = 0.0, threshold = 0.0;
  };
  std::vector<Approach> approaches;
  double wall_seconds = 0.0;
  std::string log;  // notes of the run (injection reply, losses)
};

struct RigOptions {
  std::string launch_config = "launch_configs/takeoff_hover_short.yaml";  // relative: $IRONFLIGHT_SOURCE_DIR
  long seed = -1;                                                         // plant noise seed; -1: the launch config's
  double wall_timeout = 240.0;                                            // [s] wall, the whole scenario
  bool verbose = false;  // keep the components' stdout (else: to /dev/null)
  // The plant's lockstep_overlap (docs/architecture.md, "Both cores"); runScenariosIsolated turns it off when cells
  // run side by side: their processes already share the cores, and the second thread only slowed them.
  bool lockstep_overlap = true;
};

// Runs one scenario in this process and judges it.
Result runScenario(const Scenario& s, const RigOptions& o = {});
// Runs it in a forked child (so a crash of the stack is a failed cell, not a
// crashed matrix); the calling process must not have DDS entities yet.
Result runScenarioIsolated(const Scenario& s, const RigOptions& o = {});
// Several, each in its own child, up to `jobs` at a time (the lockstep runs
// do not depend on the machine's load); `done` is called for each result in
// the order of `cells`. Returns the results in that order.
std::vector<Result> runScenariosIsolated(const std::vector<Scenario>& cells, const RigOptions& o, int jobs,
                                         const std::function<void(const Scenario&, const Result&)>& done = {});

// One line of the table / the table header.
std::string tableHeader();
std::string tableRow(const Result& r, const Scenario& s);

}  // namespace ironflight::fault_injection
