// Test/benchmark plant for the MPC: a centroidal rigid body (CoM point mass +
// angular momentum with a fixed body inertia), four jets integrated with
// jet_model::integrate, throttles applied by a 10 Hz jet-control clock,
// position-controlled arm joints with a first-order lag, and a flat ground
// that holds the robot until the jets lift it. No Simbody: the jet geometry
// is a small analytic arm model (shoulder pitch/roll/yaw + elbow per arm,
// jets on the forearms; two fixed jetpack jets), its joint Jacobians by
// central differences.
#pragma once

#include "ironflight/flight_control/multi_rate_mpc.hpp"
#include "ironflight/jet_model/jet_model.hpp"

#include <Eigen/Geometry>

#include <array>
#include <cmath>

namespace ironflight::flight_control::testing {

inline Eigen::Matrix3d rotationFromRpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

struct BodyJets {
  Eigen::Matrix<double, 3, 4> position, axis;
};

// Jet positions (relative to the CoM) and axes in the body frame at joints q.
inline BodyJets bodyJets(const JointVector& q) {
  BodyJets b;
  for (int side = 0; side < 2; ++side) {
    const double sy = side == 0 ? 1.0 : -1.0;  // left +y, right −y
    const int o = 4 * side;
    const Eigen::Matrix3d shoulder = (Eigen::AngleAxisd(q[o + 0], Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(sy * q[o + 1], Eigen::Vector3d::UnitX()) *
                                      Eigen::AngleAxisd(sy * q[o + 2], Eigen::Vector3d::UnitZ()))
                                         .toRotationMatrix();
    const Eigen::Matrix3d elbow = Eigen::AngleAxisd(q[o + 3], Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Vector3d s(0.0, sy * 0.2, 0.25), upper(0.0, sy * 0.05, -0.15), fore(0.1, sy * 0.05, -0.15);
    b.position.col(side) = s + shoulder * (upper + elbow * fore);
    b.axis.col(side) = shoulder * elbow * Eigen::Vector3d::UnitZ();
  }
  b.position.col(2) << -0.1, 0.1, 0.1;
  b.position.col(3) << -0.1, -0.1, 0.1;
  b.axis.col(2) = Eigen::Vector3d::UnitZ();
  b.axis.col(3) = Eigen::Vector3d::UnitZ();
  return b;
}

inline JetGeometry geometryAt(const JointVector& q, const Eigen::Vector3d& rpy, double mass,
                              const Eigen::Matrix3d& body_inertia) {
  const Eigen::Matrix3d R = rotationFromRpy(rpy);
  const BodyJets b = bodyJets(q);
  JetGeometry g;
  g.positions_rel_com = R * b.position;
  g.axes = R * b.axis;
  const double h = 1e-6;
  for (int j = 0; j < kNumJoints; ++j) {
    JointVector qp = q, qm = q;
    qp[j] += h;
    qm[j] -= h;
    const BodyJets bp = bodyJets(qp), bm = bodyJets(qm);
    for (int i = 0; i < 4; ++i) {
      g.d_position_d_joint[i].col(j) = R * (bp.position.col(i) - bm.position.col(i)) / (2 * h);
      g.d_axis_d_joint[i].col(j) = R * (bp.axis.col(i) - bm.axis.col(i)) / (2 * h);
    }
  }
  g.centroidal_inertia = R * body_inertia * R.transpose();
  g.mass = mass;
  return g;
}

class PointMassSim {
 public:
  double mass = 66.0;
  Eigen::Matrix3d body_inertia = Eigen::Vector3d(7.0, 6.5, 2.2).asDiagonal();
  double gravity = 9.81;
  double ground_height = 0.6;    // CoM height standing on the ground [m]
  double throttle_period = 0.1;  // jet control clock [s]
  double joint_time_constant = 0.02;

  double time = 0.0;
  Eigen::Vector3d com{0.0, 0.0, 0.6}, velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero(), angular_momentum = Eigen::Vector3d::Zero();
  std::array<jet_model::JetState, 4> jets{};
  JointVector joints = JointVector::Zero();
  JetVector applied_throttle = JetVector::Zero(), pending_throttle = JetVector::Zero();
  jet_model::JetModelParameters jet_params;

  explicit PointMassSim(const jet_model::JetModelParameters& jp) : jet_params(jp) {
    for (auto& j : jets) j = {jet_model::steadyStateThrust(jp, 0.0), 0.0};
    next_boundary_ = throttle_period;
  }

  bool onGround() const { return com.z() <= ground_height + 1e-9; }

  JetGeometry geometry() const { return geometryAt(joints, rpy, mass, body_inertia); }

  MpcInput mpcInput() const {
    MpcInput in;
    in.time = time;
    in.com_position = com;
    in.linear_momentum = mass * velocity;
    in.rpy = rpy;
    in.angular_momentum = angular_momentum;
    for (int i = 0; i < 4; ++i) {
      in.thrust[i] = jets[i].thrust;
      in.thrust_rate[i] = jets[i].thrust_rate;
    }
    in.geometry = geometry();
    in.joint_positions = joints;
    in.throttles = applied_throttle;
    return in;
  }

  // One step: jets with the applied throttle, joints towards their reference,
  // rigid body on 1 ms sub-steps; at each 10 Hz boundary jet control applies
  // the latest throttle setpoint.
  void step(double dt, const JointVector& joint_reference, const JetVector& throttle_setpoint) {
    pending_throttle = throttle_setpoint;
    for (int i = 0; i < 4; ++i) jets[i] = jet_model::integrate(jet_params, jets[i], applied_throttle[i], dt);
    joints += (joint_reference - joints) * (1.0 - std::exp(-dt / joint_time_constant));
    const int sub = std::max(1, static_cast<int>(std::ceil(dt / 1e-3)));
    const double h = dt / sub;
    for (int s = 0; s < sub; ++s) {
      const JetGeometry g = geometry();
      Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector3d f = jets[i].thrust * g.axes.col(i);
        force += f;
        torque += g.positions_rel_com.col(i).cross(f);
      }
      Eigen::Vector3d acc = force / mass - Eigen::Vector3d(0, 0, gravity);
      if (onGround() && acc.z() <= 0.0) {  // feet on the ground: held, no rotation
        velocity.setZero();
        angular_momentum.setZero();
        com.z() = ground_height;
        continue;
      }
      velocity += h * acc;
      com += h * velocity;
      angular_momentum += h * torque;
      const Eigen::Vector3d omega = g.centroidal_inertia.inverse() * angular_momentum;
      rpy += h * rpyRateToAngularVelocity(rpy).inverse() * omega;
      if (com.z() < ground_height) {
        com.z() = ground_height;
        velocity.setZero();
      }
    }
    time += dt;
    if (time >= next_boundary_ - 1e-9) {
      applied_throttle = pending_throttle;
      next_boundary_ += throttle_period;
    }
  }

 private:
  double next_boundary_ = 0.1;
};

}  // namespace ironflight::flight_control::testing
