// The flight controller's policy around the MPC, cycle by cycle: whether the
// MPC runs, when the mission reference starts (the take-off gate), what the
// safety supervisor's decisions do to the mission (latched), which arm
// configuration the MPC plans from, and which of its commands go out.
//
// Usage, at the MPC rate:
//   MissionSequencer s;  s.initialize(parameters, mpc.horizonNodeTimes());
//   on a supervisor decision:  s.requestAction(action);
//   every cycle:  s.setInput(input);  s.advance();  const auto& d = s.getOutput();
//                 if (d.mode == CycleMode::RunMpc) { mpc.setInput(d.mpc_input);  mpc.advance();
//                                                    c = s.commandsFor(mpc.getOutput()); }
//
// Inputs:
//   requestAction(action)  the supervisor's decision; Hold, Land and
//                          JetsShutdown latch until initialize() (as the
//                          supervisor latches them), None and Warn change nothing
//   MissionSequencerInput  time [s] (node clock); estimates_ready (the
//                          estimates are complete and fresh enough to make an
//                          MPC input); jets_lit (every turbine idle or
//                          running); mpc_input: the measured state (CoM,
//                          momenta, rpy, geometry, measured arm joints, thrust,
//                          throttles applied), meaningful when estimates_ready
// Outputs:
//   MissionSequencerOutput  mode, in order of precedence:
//       Stopped              JetsShutdown latched: no MPC, no commands; the
//                            mission clock stopped at stop_time (the first
//                            cycle after the request)
//       WaitingForEstimates  estimates not ready: no MPC
//       WaitingForJets       mission not started, wait_for_jets and a turbine
//                            not lit: no MPC
//       RunMpc               mpc_input is complete: time, the reference sampled
//                            at the horizon nodes, and the arm joints the MPC
//                            plans from (the last ones commanded, the measured
//                            ones until a command went out)
//     and this cycle's events (for the log): the stop, the mission's start,
//     the hold and the landing taking effect.
//   commandsFor(mpc_output)  after a RunMpc cycle: joint references go out
//                            unless the MPC failed (and become the planning
//                            anchor); throttle setpoints go out with them on
//                            the last cycle before their 10 Hz boundary.
//   reference()              the mission reference (phase, evaluate).
#pragma once

#include "ironflight/flight_control/multi_rate_mpc.hpp"
#include "ironflight/flight_control/reference_generator.hpp"

#include <vector>

namespace ironflight::flight_control {

// The safety supervisor's decision, in increasing severity.
enum class SupervisorAction { None, Warn, Hold, Land, JetsShutdown };

struct MissionSequencerParameters {
  ReferenceParameters reference;
  bool wait_for_jets = true;  // the mission starts only once every turbine is lit
  double mpc_period = 0.005;  // [s] between cycles: decides the last cycle before a throttle boundary
};
// Throws std::invalid_argument naming the bad field.
void validate(const MissionSequencerParameters& p);

struct MissionSequencerInput {
  double time = 0.0;             // [s] node clock
  bool estimates_ready = false;  // the estimates make an MPC input
  bool jets_lit = false;         // every turbine idle or running
  MpcInput mpc_input;            // measured state; time and reference are the sequencer's
};

enum class CycleMode { Stopped, WaitingForEstimates, WaitingForJets, RunMpc };
// Lower-case text for logs, e.g. "waiting for jets".
const char* toString(CycleMode mode);

struct MissionSequencerOutput {
  CycleMode mode = CycleMode::WaitingForEstimates;
  MpcInput mpc_input;        // the input's, completed when mode is RunMpc
  double stop_time = -1.0;   // [s] when JetsShutdown stopped the mission (< 0: not stopped)
  bool stopped_now = false;  // this cycle stopped the mission
  bool started_now = false;  // this cycle started the mission reference
  bool held_now = false;     // this cycle's HOLD stopped the mission reference
  bool landing_now = false;  // this cycle's LAND started the descent
};

// Which of an MPC cycle's commands go out.
struct MissionCommands {
  bool joint_references = false;    // MpcOutput::joint_position_references
  bool throttle_setpoints = false;  // MpcOutput::throttle_setpoints
};

class MissionSequencer {
 public:
  // Validates (throws std::invalid_argument naming the field); resets the
  // mission, the latched actions and the planning anchor. `horizon_node_times`:
  // MultiRateMpc::horizonNodeTimes().
  void initialize(const MissionSequencerParameters& parameters, const std::vector<double>& horizon_node_times);
  // Latches Hold, Land or JetsShutdown until initialize(); they take effect at the next advance().
  void requestAction(SupervisorAction action);
  // Stores this cycle's input.
  void setInput(const MissionSequencerInput& input);
  // Decides this cycle's mode and, when the MPC runs, completes its input.
  void advance();
  // The last advance()'s decision (mode WaitingForEstimates before the first).
  const MissionSequencerOutput& getOutput() const { return output_; }
  // After the MPC of a RunMpc cycle: which commands go out; records the joints commanded.
  MissionCommands commandsFor(const MpcOutput& mpc_output);

  // The mission reference (started once a cycle ran the MPC).
  const ReferenceGenerator& reference() const { return reference_; }
  // The supervisor actions latched by requestAction() (cleared only by initialize()).
  bool holdRequested() const { return hold_requested_; }
  bool landRequested() const { return land_requested_; }
  bool jetsShutDown() const { return jets_shut_down_; }
  // As given to initialize().
  const MissionSequencerParameters& parameters() const { return parameters_; }

 private:
  MissionSequencerParameters parameters_;
  std::vector<double> node_times_;
  ReferenceGenerator reference_;
  MissionSequencerInput input_;
  MissionSequencerOutput output_;
  bool hold_requested_ = false;  // HOLD: the mission reference stops
  bool land_requested_ = false;  // LAND: controlled descent and landing ramp
  bool jets_shut_down_ = false;  // JETS_SHUTDOWN: no commands, mission stopped
  double stop_time_ = -1.0;      // [s] when it stopped (< 0: not stopped)
  JointVector commanded_joints_ = JointVector::Zero();
  bool has_commanded_joints_ = false;
};

}  // namespace ironflight::flight_control
