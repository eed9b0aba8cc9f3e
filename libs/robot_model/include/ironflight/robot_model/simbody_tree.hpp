// RobotModel -> Simbody mobilized bodies: the one place where the rigid-body
// tree of a URDF becomes a SimTK::SimbodyMatterSubsystem (used by the plant,
// which adds forces, and by CentroidalKinematics, which only computes).
//
// Includes Simbody: code including this header must be compiled with
// -UNDEBUG (Debian's Simbody is built without NDEBUG; see plant/CMakeLists.txt).
#pragma once

#include "ironflight/robot_model/robot_model.hpp"

#include "Simbody.h"

#include <vector>

namespace ironflight::robot_model {

// Eigen <-> SimTK vectors, rotations and transforms, element by element (toSimTK of a rotation assumes it orthonormal).
inline SimTK::Vec3 toSimTK(const Eigen::Vector3d& v) { return SimTK::Vec3(v.x(), v.y(), v.z()); }
inline Eigen::Vector3d toEigen(const SimTK::Vec3& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }
inline SimTK::Rotation toSimTK(const Eigen::Matrix3d& m) {
  SimTK::Mat33 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m(i, j);
  return SimTK::Rotation(r, true);
}
inline Eigen::Matrix3d toEigen(const SimTK::Rotation& r) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = r.asMat33()(i, j);
  return m;
}
inline SimTK::Transform toSimTK(const Eigen::Isometry3d& x) {
  return SimTK::Transform(toSimTK(Eigen::Matrix3d(x.linear())), toSimTK(Eigen::Vector3d(x.translation())));
}
inline Eigen::Isometry3d toEigen(const SimTK::Transform& x) {
  Eigen::Isometry3d e = Eigen::Isometry3d::Identity();
  e.linear() = toEigen(x.R());
  e.translation() = toEigen(x.p());
  return e;
}

// Adds one mobilized body per RobotBody (index i of the result = bodies[i]):
// a Free mobilizer for the root, Pin for revolute/continuous joints (about
// the joint frame's z), Slider for prismatic ones (along x).
inline std::vector<SimTK::MobilizedBody> addRobotToSimbody(const RobotModel& model,
                                                           SimTK::SimbodyMatterSubsystem& matter) {
  std::vector<SimTK::MobilizedBody> mobods;
  mobods.reserve(model.bodies.size());
  for (const auto& body : model.bodies) {
    const auto& mp = body.mass_properties;
    // Simbody wants the inertia about the body origin.
    const Eigen::Matrix3d I_o = mp.inertia_about_com + mp.mass * (mp.com.squaredNorm() * Eigen::Matrix3d::Identity() -
                                                                  mp.com * mp.com.transpose());
    SimTK::Inertia inertia(SimTK::Vec3(I_o(0, 0), I_o(1, 1), I_o(2, 2)), SimTK::Vec3(I_o(0, 1), I_o(0, 2), I_o(1, 2)));
    SimTK::Body::Rigid rigid(SimTK::MassProperties(mp.mass, toSimTK(mp.com), inertia));
    if (body.parent < 0) {
      mobods.push_back(SimTK::MobilizedBody::Free(matter.Ground(), SimTK::Transform(), rigid, SimTK::Transform()));
      continue;
    }
    const auto& joint = model.joints[static_cast<size_t>(body.joint)];
    const SimTK::Transform X_PF = toSimTK(joint.parent_from_joint), X_BM = toSimTK(joint.child_from_joint);
    auto& parent = mobods[static_cast<size_t>(body.parent)];
    if (joint.type == JointType::Prismatic) {
      mobods.push_back(SimTK::MobilizedBody::Slider(parent, X_PF, rigid, X_BM));
    } else {
      mobods.push_back(SimTK::MobilizedBody::Pin(parent, X_PF, rigid, X_BM));
    }
  }
  return mobods;
}

}  // namespace ironflight::robot_model
