#include "ironflight/flight_control/centroidal_state.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ironflight::flight_control {

Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  return Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0)));
}

void CentroidalStateBuilder::initialize(const robot_model::RobotModel& model,
                                        const std::array<std::string, kJetCount>& jet_frames) {
  kinematics_.initialize(model);
  for (const auto& f : jet_frames) {
    if (!model.links.count(f)) {
      throw std::invalid_argument("flight controller: jet frame '" + f + "' is not a link of model '" + model.name +
                                  "'");
    }
  }
  jets_ = jet_frames;
  arm_list_.clear();
  for (int j = 0; j < kNumJoints; ++j) {
    try {
      arm_[static_cast<size_t>(j)] = kinematics_.jointIndex(kArmJointNames[static_cast<size_t>(j)]);
    } catch (const std::out_of_range&) {
      throw std::invalid_argument(std::string("flight controller: arm joint '") +
                                  kArmJointNames[static_cast<size_t>(j)] + "' is not a movable joint of model '" +
                                  model.name + "'");
    }
    arm_list_.push_back(arm_[static_cast<size_t>(j)]);
  }
}

void CentroidalStateBuilder::compute(const robot_model::KinematicState& state, MpcInput& in) {
  kinematics_.setState(state);
  const Eigen::Vector3d com = kinematics_.comPosition();
  in.com_position = com;
  in.linear_momentum = kinematics_.linearMomentum();
  in.angular_momentum = kinematics_.angularMomentum();
  in.rpy = rpyFromRotation(state.base_pose.linear());
  for (int j = 0; j < kNumJoints; ++j) {
    const int m = arm_[static_cast<size_t>(j)];
    in.joint_positions[j] = state.joint_positions.size() ? state.joint_positions[m] : 0.0;
  }
  JetGeometry& g = in.geometry;
  g.mass = kinematics_.totalMass();
  g.centroidal_inertia = kinematics_.centroidalInertia();
  const Eigen::Matrix3Xd Jc = kinematics_.comJacobian(arm_list_);
  const Eigen::Vector3d thrust_axis_in_jet(0.0, 0.0, -1.0);  // the plant's and the real robot's convention
  for (int i = 0; i < kJetCount; ++i) {
    const auto& frame = jets_[static_cast<size_t>(i)];
    const Eigen::Isometry3d X = kinematics_.framePose(frame);
    g.positions_rel_com.col(i) = X.translation() - com;
    g.axes.col(i) = X.linear() * thrust_axis_in_jet;
    g.d_position_d_joint[i] = kinematics_.framePositionJacobian(frame, arm_list_) - Jc;
    g.d_axis_d_joint[i] = kinematics_.frameAxisJacobian(frame, thrust_axis_in_jet, arm_list_);
  }
}

}  // namespace ironflight::flight_control
