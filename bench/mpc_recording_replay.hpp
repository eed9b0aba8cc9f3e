// bench_mpc --recording DIR: the flight controller's inputs of a recorded
// flight (rosbag2 sqlite3, docs/recording.md) replayed through the MPC library.
//
// For every cycle in which the recorded controller ran its MPC (a
// /controller/status that is not WAITING), the MPC input is rebuilt from what
// the flight controller node had at that moment (flight_controller_node.cpp,
// buildInput):
//   /estimation/base (nav_msgs/Odometry) + /joint_states -> CentroidalStateBuilder
//                     (CoM, momenta, rpy, jet geometry) on the robot model
//   /estimation/thrust  thrust and thrust rate
//   /jets/command       throttles being applied
//   /joint_references   of the previous cycle: the joints the controller had
//                       commanded (it plans from those, not from the measurement)
//   /flight/reference   of this cycle: the reference point (CoM, velocity,
//                       orientation, alpha), held over the horizon (the node
//                       samples its generator at every node; the recording
//                       holds only the point at "now")
// each the latest received before the status. The MPC is then timed exactly
// like the point-mass scenario.
#pragma once

#include "../test/closed_loop_scenario.hpp"

#include "ironflight/flight_control/mpc_parameters.hpp"

#include <functional>
#include <string>
#include <vector>

namespace ironflight::flight_control::bench {

struct RecordingReplayOptions {
  std::string recording;                                            // bag directory
  std::string model = "models/ironflight-mk3/ironflight_mk3.urdf";  // flight controller's default "model"
  std::array<std::string, kJetCount> jet_frames = {"l_arm_jet_turbine", "r_arm_jet_turbine", "chest_l_jet_turbine",
                                                   "chest_r_jet_turbine"};
  int max_cycles = -1;  // < 0: every MPC cycle of the recording
  // Called after every replayed advance(), outside the timed part (bench_mpc --write-qps).
  std::function<void(const MultiRateMpc&)> after_cycle;
};

struct RecordingReplay {
  testing::ClosedLoopLog log;  // one entry per replayed cycle (com / phase fields unused)
  // What the recorded controller reported for the same cycles (/controller/status).
  std::vector<double> recorded_solve_time_s;
  std::vector<int> recorded_iterations;
  int skipped_cycles = 0;  // status without all inputs received yet
  double first_time = 0.0, last_time = 0.0;
};

// Throws std::runtime_error (bag::BagError) naming the problem.
RecordingReplay replayRecording(const MpcParameters& parameters, const RecordingReplayOptions& options);

}  // namespace ironflight::flight_control::bench
