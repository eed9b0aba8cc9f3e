// URDF -> rigid-body tree, ready to be turned into a Simbody system.
//
// Input:  a URDF file (parsed with urdfdom), the names of joints to lock and
//         the joint positions at which locked joints are frozen.
// Output: RobotModel, a list of rigid bodies (each the union of URDF links
//         welded by fixed or locked joints, with merged mass properties), the
//         movable joints between them, and every URDF link's pose on its body
//         (so any link can be used as a frame: jets, sensors, contact points).
//
// Supported: one floating root link, revolute, continuous, prismatic and
// fixed joints. Anything else throws std::runtime_error naming the element:
// planar/floating joints inside the tree, closed loops (a link with two parent
// joints), a movable joint whose child body has no mass, joint limits with
// lower > upper.
#pragma once

#include <Eigen/Geometry>

#include <map>
#include <set>
#include <string>
#include <vector>

namespace ironflight::robot_model {

enum class JointType { Revolute, Continuous, Prismatic };

struct MassProperties {
  double mass = 0.0;                                            // [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();                // in the owning frame [m]
  Eigen::Matrix3d inertia_about_com = Eigen::Matrix3d::Zero();  // in the owning frame [kg m^2]
};

struct RobotLink {
  std::string name;
  int body = -1;                                                     // index into RobotModel::bodies
  Eigen::Isometry3d body_from_link = Eigen::Isometry3d::Identity();  // X_BL
  MassProperties mass_properties;                                    // in the link frame (zero mass if none)
  bool has_inertial = false;
};

struct RobotBody {
  std::string name;                // the URDF link that defines the body frame
  int parent = -1;                 // parent body, -1 for the root (floating base)
  int joint = -1;                  // index into RobotModel::joints (-1 for the root)
  MassProperties mass_properties;  // merged, in the body frame
  std::vector<std::string> links;  // all links welded into this body
};

struct RobotJoint {
  std::string name;
  JointType type = JointType::Revolute;
  int parent_body = -1;
  int child_body = -1;
  // Joint frame in the parent body frame; its z axis (revolute) or x axis
  // (prismatic) is the URDF joint axis.
  Eigen::Isometry3d parent_from_joint = Eigen::Isometry3d::Identity();
  // The same joint frame in the child body frame (a pure rotation: the child
  // link frame coincides with the URDF joint frame at q = 0).
  Eigen::Isometry3d child_from_joint = Eigen::Isometry3d::Identity();
  bool has_position_limits = false;
  double lower = 0.0, upper = 0.0;  // [rad] or [m]
  double effort_limit = 0.0;        // [N m] or [N], 0 if unspecified
  double velocity_limit = 0.0;      // [rad/s] or [m/s], 0 if unspecified
};

struct RobotModel {
  std::string name;
  std::vector<RobotBody> bodies;   // parents before children; bodies[0] is the root
  std::vector<RobotJoint> joints;  // movable, unlocked joints, in body order
  std::vector<std::string> locked_joints;
  std::map<std::string, RobotLink> links;
  double total_mass = 0.0;
  int urdf_revolute_joint_count = 0;  // revolute + continuous joints in the URDF (locked or not)

  // Throws std::out_of_range naming the link.
  const RobotLink& link(const std::string& name) const;
  int jointIndex(const std::string& name) const;  // -1 if absent or locked
};

// Reads and converts a URDF file. locked_joints: names of movable joints to
// weld at locked_positions (default 0 clamped into the limits). Throws
// std::runtime_error for unreadable/unsupported files, naming the element.
RobotModel loadRobotModel(const std::string& urdf_file, const std::set<std::string>& locked_joints = {},
                          const std::map<std::string, double>& locked_positions = {});
// Same from a URDF string (tests).
RobotModel parseRobotModel(const std::string& urdf_xml, const std::string& source_name,
                           const std::set<std::string>& locked_joints = {},
                           const std::map<std::string, double>& locked_positions = {});

}  // namespace ironflight::robot_model
