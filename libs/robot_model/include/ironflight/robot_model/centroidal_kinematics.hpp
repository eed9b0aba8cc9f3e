// Whole-body kinematics of a floating-base robot, computed with Simbody from
// a RobotModel (URDF): what a centroidal controller needs each cycle.
//
// Usage (BLF style):
//   CentroidalKinematics k;  k.initialize(loadRobotModel(urdf));
//   every cycle:  k.setState(state);  then query.
// Input (KinematicState): base pose in world, base twist (world axes; linear
//   velocity of the base frame origin), joint positions/velocities in
//   jointNames() order.
// Outputs (all world axes):
//   comPosition / comVelocity, totalMass,
//   linearMomentum = m ċ, angularMomentum about the CoM,
//   centroidalInertia (locked-joint inertia about the CoM),
//   framePose(link) for any URDF link,
//   Jacobians w.r.t. a chosen list of joints with the base held fixed
//   (the first-order effect of a joint motion on the jet placement, as the
//   MPC's LPV model uses it): framePositionJacobian, frameAxisJacobian,
//   comJacobian.
#pragma once

#include "ironflight/robot_model/robot_model.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <memory>
#include <string>
#include <vector>

namespace ironflight::robot_model {

struct KinematicState {
  Eigen::Isometry3d base_pose = Eigen::Isometry3d::Identity();      // root link -> world
  Eigen::Vector3d base_linear_velocity = Eigen::Vector3d::Zero();   // world [m/s]
  Eigen::Vector3d base_angular_velocity = Eigen::Vector3d::Zero();  // world [rad/s]
  Eigen::VectorXd joint_positions;                                  // jointNames() order; empty = all zero
  Eigen::VectorXd joint_velocities;                                 // jointNames() order; empty = all zero
};

class CentroidalKinematics {
 public:
  // Unusable until initialize(); every state query throws std::logic_error before the first setState().
  CentroidalKinematics();
  ~CentroidalKinematics();
  CentroidalKinematics(CentroidalKinematics&&) noexcept;
  CentroidalKinematics& operator=(CentroidalKinematics&&) noexcept;

  // Builds the Simbody tree. Throws std::invalid_argument for an empty model.
  void initialize(const RobotModel& model);
  // Throws std::invalid_argument for wrong sizes or non-finite values.
  void setState(const KinematicState& state);

  // The model given to initialize() (a copy).
  const RobotModel& model() const;
  const std::vector<std::string>& jointNames() const;  // movable joints, model order
  // Index in jointNames(); throws std::out_of_range naming the joint.
  int jointIndex(const std::string& name) const;
  // [kg], from the model: needs no state.
  double totalMass() const;

  // At the last setState(), world axes: CoM [m], CoM velocity [m/s], linear momentum [kg m/s], angular momentum
  // [kg m^2/s] and locked-joint inertia [kg m^2], both about the CoM.
  Eigen::Vector3d comPosition() const;
  Eigen::Vector3d comVelocity() const;
  Eigen::Vector3d linearMomentum() const;
  Eigen::Vector3d angularMomentum() const;  // about the CoM
  Eigen::Matrix3d centroidalInertia() const;
  // Throws std::out_of_range naming the link.
  Eigen::Isometry3d framePose(const std::string& link) const;
  // World velocity of a point fixed in a link (point in link coordinates).
  Eigen::Vector3d linkPointVelocity(const std::string& link, const Eigen::Vector3d& point_in_link) const;

  // 3 x joints.size(): d(origin of link)/dq, d(R_link * axis_in_link)/dq,
  // d(CoM)/dq, for the joints given as indices into jointNames().
  Eigen::Matrix3Xd framePositionJacobian(const std::string& link, const std::vector<int>& joints) const;
  Eigen::Matrix3Xd frameAxisJacobian(const std::string& link, const Eigen::Vector3d& axis_in_link,
                                     const std::vector<int>& joints) const;
  Eigen::Matrix3Xd comJacobian(const std::vector<int>& joints) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ironflight::robot_model
