// Poses, in the base (root link) frame, of sensor frames the robot's joints
// carry (the jet-mount force-torque sensors on the forearms), from the joint
// positions as a sensor_msgs/JointState reports them: by name, any order.
//
// Usage:
//   SensorFrameKinematics k;  k.initialize(loadRobotModel(urdf), {"l_arm_jet_ft", ...});
//   each cycle:  k.setJointState(names, positions, velocities);  then frameInBase(i).
// Input:  joint names, positions [rad] or [m] and (optionally, may be empty)
//   velocities. Joints the message does not name stay at their last value
//   (zero before the first message) unless a frame depends on them: then
//   setJointState throws, naming the joint and the frame. Non-finite values
//   throw too.
// Outputs, at the last state set (q = 0, q' = 0 before the first call):
//   frameInBase(i): X_base_frame of frames[i];
//   linkPointVelocityInBase(link, p): velocity, in base axes, of a point fixed
//   in a link, from the joint motion alone (the base held still).
#pragma once

#include "ironflight/robot_model/centroidal_kinematics.hpp"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace ironflight::robot_model {

class SensorFrameKinematics {
 public:
  // Throws std::out_of_range naming a frame that is not a link of the model.
  void initialize(const RobotModel& model, const std::vector<std::string>& frames);
  // Names the model locks or lacks are ignored. Throws std::invalid_argument (see above; also mismatched sizes), the
  // frames then unchanged, though the joints already read from the message keep their new values for the next call.
  void setJointState(const std::vector<std::string>& names, const std::vector<double>& positions,
                     const std::vector<double>& velocities = {});

  // frames.size(); frameInBase(i): X_base_frame of frames[i] at the last joint state (std::out_of_range for a bad i).
  std::size_t frameCount() const { return frames_.size(); }
  const Eigen::Isometry3d& frameInBase(std::size_t i) const { return frame_in_base_.at(i); }
  // Throws std::out_of_range naming a link that is not in the model.
  Eigen::Vector3d linkPointVelocityInBase(const std::string& link, const Eigen::Vector3d& point_in_link) const {
    return kinematics_.linkPointVelocity(link, point_in_link);
  }
  // Names of the joints between the base and frames[i], base first.
  const std::vector<std::string>& jointsMoving(std::size_t i) const { return joints_moving_.at(i); }

 private:
  CentroidalKinematics kinematics_;
  std::vector<std::string> frames_;
  std::vector<std::vector<std::string>> joints_moving_;
  std::vector<Eigen::Isometry3d> frame_in_base_;
  Eigen::VectorXd joint_positions_, joint_velocities_;  // kinematics_.jointNames() order
};

}  // namespace ironflight::robot_model
