// From the robot model and an estimate of the robot's state to the MPC's
// centroidal state and jet geometry (the "configuration-dependent" part of
// the LPV model, recomputed every cycle).
//
// Input:  robot_model::KinematicState (base pose and twist from the base
//         estimator, joints from /joint_states; joints in model order).
// Output: fills MpcInput::com_position, linear_momentum, rpy,
//         angular_momentum, joint_positions (kArmJointNames order) and
//         geometry (jet positions relative to the CoM, thrust axes = -z of
//         each jet frame, their Jacobians w.r.t. the 8 arm joints with the
//         base held fixed, centroidal inertia, mass). Thrust, throttles,
//         time and reference are the caller's.
#pragma once

#include "ironflight/flight_control/multi_rate_mpc.hpp"
#include "ironflight/robot_model/centroidal_kinematics.hpp"

#include <array>
#include <string>
#include <vector>

namespace ironflight::flight_control {

// R = Rz(yaw) Ry(pitch) Rx(roll) -> (roll, pitch, yaw), pitch in [-pi/2, pi/2].
Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R);

class CentroidalStateBuilder {
 public:
  // Throws std::invalid_argument naming a jet frame or arm joint the model lacks.
  void initialize(const robot_model::RobotModel& model, const std::array<std::string, kJetCount>& jet_frames);
  // Throws std::invalid_argument for a malformed state.
  void compute(const robot_model::KinematicState& state, MpcInput& input);

  // The kinematics at the state of the last compute() (CoM, frame poses, Jacobians).
  const robot_model::CentroidalKinematics& kinematics() const { return kinematics_; }
  // Model joint index of each arm joint (kArmJointNames order).
  const std::array<int, kNumJoints>& armJointIndices() const { return arm_; }

 private:
  robot_model::CentroidalKinematics kinematics_;
  std::array<std::string, kJetCount> jets_;
  std::array<int, kNumJoints> arm_{};
  std::vector<int> arm_list_;
};

}  // namespace ironflight::flight_control
