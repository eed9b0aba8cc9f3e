#include "ironflight/robot_model/sensor_frame_kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ironflight::robot_model {

void SensorFrameKinematics::initialize(const RobotModel& model, const std::vector<std::string>& frames) {
  kinematics_.initialize(model);
  frames_ = frames;
  joints_moving_.assign(frames.size(), {});
  for (std::size_t i = 0; i < frames.size(); ++i) {
    // Walk from the frame's body up to the root: the joints met move the frame.
    for (int b = model.link(frames[i]).body; b > 0; b = model.bodies[static_cast<std::size_t>(b)].parent) {
      const int j = model.bodies[static_cast<std::size_t>(b)].joint;
      if (j >= 0) joints_moving_[i].push_back(model.joints[static_cast<std::size_t>(j)].name);
    }
    std::reverse(joints_moving_[i].begin(), joints_moving_[i].end());
  }
  joint_positions_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(kinematics_.jointNames().size()));
  joint_velocities_ = joint_positions_;
  KinematicState s;
  s.joint_positions = joint_positions_;
  s.joint_velocities = joint_velocities_;
  kinematics_.setState(s);
  frame_in_base_.clear();
  for (const auto& f : frames_) frame_in_base_.push_back(kinematics_.framePose(f));
}

void SensorFrameKinematics::setJointState(const std::vector<std::string>& names, const std::vector<double>& positions,
                                          const std::vector<double>& velocities) {
  if (names.size() != positions.size())
    throw std::invalid_argument("joint states: " + std::to_string(names.size()) + " names but " +
                                std::to_string(positions.size()) + " positions");
  if (!velocities.empty() && velocities.size() != names.size())
    throw std::invalid_argument("joint states: " + std::to_string(names.size()) + " names but " +
                                std::to_string(velocities.size()) + " velocities");
  const auto& model_names = kinematics_.jointNames();
  std::vector<bool> given(model_names.size(), false);
  for (std::size_t k = 0; k < names.size(); ++k) {
    const auto it = std::find(model_names.begin(), model_names.end(), names[k]);
    if (it == model_names.end()) continue;  // a joint this model locks or does not have
    const double v = velocities.empty() ? 0.0 : velocities[k];
    if (!std::isfinite(positions[k]) || !std::isfinite(v))
      throw std::invalid_argument("joint states: position or velocity of '" + names[k] + "' is not finite");
    const auto j = static_cast<std::size_t>(it - model_names.begin());
    joint_positions_[static_cast<Eigen::Index>(j)] = positions[k];
    joint_velocities_[static_cast<Eigen::Index>(j)] = v;
    given[j] = true;
  }
  for (std::size_t i = 0; i < frames_.size(); ++i)
    for (const auto& joint : joints_moving_[i])
      if (!given[static_cast<std::size_t>(kinematics_.jointIndex(joint))])
        throw std::invalid_argument("joint states: joint '" + joint + "' (moves frame '" + frames_[i] + "') missing");
  KinematicState s;
  s.joint_positions = joint_positions_;
  s.joint_velocities = joint_velocities_;
  kinematics_.setState(s);
  for (std::size_t i = 0; i < frames_.size(); ++i) frame_in_base_[i] = kinematics_.framePose(frames_[i]);
}

}  // namespace ironflight::robot_model
