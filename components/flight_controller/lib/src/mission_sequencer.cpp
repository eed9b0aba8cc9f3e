#include "ironflight/flight_control/mission_sequencer.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ironflight::flight_control {

void validate(const MissionSequencerParameters& p) {
  validate(p.reference);
  if (!(p.mpc_period > 0.0) || !std::isfinite(p.mpc_period))
    throw std::invalid_argument("mission sequencer: mpc_period must be > 0 s, got " + std::to_string(p.mpc_period));
}

const char* toString(CycleMode mode) {
  switch (mode) {
    case CycleMode::Stopped: return "stopped";
    case CycleMode::WaitingForEstimates: return "waiting for estimates";
    case CycleMode::WaitingForJets: return "waiting for jets";
    case CycleMode::RunMpc: return "run MPC";
  }
  return "unknown";
}

void MissionSequencer::initialize(const MissionSequencerParameters& parameters,
                                  const std::vector<double>& horizon_node_times) {
  validate(parameters);
  parameters_ = parameters;
  node_times_ = horizon_node_times;
  reference_.initialize(parameters_.reference);  // the mission starts at the first cycle with all inputs
  input_ = {};
  output_ = {};
  hold_requested_ = land_requested_ = jets_shut_down_ = false;
  stop_time_ = -1.0;
  has_commanded_joints_ = false;  // the first cycle plans from the measured joints
}

void MissionSequencer::requestAction(SupervisorAction action) {
  if (action == SupervisorAction::Hold) hold_requested_ = true;
  if (action == SupervisorAction::Land) land_requested_ = true;
  if (action == SupervisorAction::JetsShutdown) jets_shut_down_ = true;
}

void MissionSequencer::setInput(const MissionSequencerInput& input) { input_ = input; }

void MissionSequencer::advance() {
  const double now = input_.time;
  output_.mpc_input = input_.mpc_input;
  output_.stopped_now = output_.started_now = output_.held_now = output_.landing_now = false;
  if (jets_shut_down_) {
    // Nothing left to control: the mission clock stops (the reference no
    // longer ramps alpha or climbs), no joint or throttle command is sent.
    if (stop_time_ < 0.0) {
      stop_time_ = now;
      output_.stopped_now = true;
    }
    output_.stop_time = stop_time_;
    output_.mode = CycleMode::Stopped;
    return;
  }
  if (!input_.estimates_ready) {
    output_.mode = CycleMode::WaitingForEstimates;
    return;
  }
  if (!reference_.started()) {
    if (parameters_.wait_for_jets && !input_.jets_lit) {
      output_.mode = CycleMode::WaitingForJets;
      return;
    }
    reference_.start(now, input_.mpc_input.com_position, input_.mpc_input.rpy);
    output_.started_now = true;
  }
  if (hold_requested_ && reference_.hold(now)) output_.held_now = true;
  if (land_requested_ && reference_.land(now)) output_.landing_now = true;
  MpcInput& in = output_.mpc_input;
  // The arms are position controlled: the MPC plans increments from the
  // configuration it last commanded, not from the measured one. Planning from
  // the measurement made the references walk: the jets' thrust deflects the
  // joints a little, each cycle re-anchored there, and the elbows crept by
  // tenths of a radian during the take-off on the plant.
  if (has_commanded_joints_) in.joint_positions = commanded_joints_;
  in.time = now;
  in.reference = reference_.sample(now, node_times_);
  output_.mode = CycleMode::RunMpc;
}

MissionCommands MissionSequencer::commandsFor(const MpcOutput& mpc_output) {
  MissionCommands c;
  if (output_.mode != CycleMode::RunMpc || mpc_output.status == MpcStatus::Failed) return c;
  c.joint_references = true;
  commanded_joints_ = mpc_output.joint_position_references;
  has_commanded_joints_ = true;
  // The last cycle before a 10 Hz boundary decides the throttle applied there.
  c.throttle_setpoints = input_.time + parameters_.mpc_period > mpc_output.throttle_setpoint_time - 1e-9;
  return c;
}

}  // namespace ironflight::flight_control
