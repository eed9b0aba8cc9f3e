#include "ironflight/robot_model/robot_model.hpp"

#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>

namespace ironflight::robot_model {

namespace {

Eigen::Isometry3d toIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  x.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  x.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return x;
}

// Rotation taking unit vector e (z or x axis) onto the unit vector axis.
Eigen::Matrix3d rotationAligning(const Eigen::Vector3d& e, const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond::FromTwoVectors(e, axis).toRotationMatrix();
}

// Adds mass properties b (expressed in frame B) into a (expressed in frame A), given X_AB.
void accumulate(MassProperties& a, const MassProperties& b, const Eigen::Isometry3d& a_from_b) {
  if (b.mass <= 0.0) return;
  const Eigen::Vector3d com_b = a_from_b * b.com;
  const Eigen::Matrix3d I_b = a_from_b.linear() * b.inertia_about_com * a_from_b.linear().transpose();
  const double m = a.mass + b.mass;
  const Eigen::Vector3d com = (a.mass * a.com + b.mass * com_b) / m;
  auto shift = [](double mass, const Eigen::Vector3d& d) {
    return Eigen::Matrix3d(mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  a.inertia_about_com = a.inertia_about_com + shift(a.mass, a.com - com) + I_b + shift(b.mass, com_b - com);
  a.com = com;
  a.mass = m;
}

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw std::runtime_error("URDF '" + source + "': " + what);
}

// Checks that urdfdom does not catch (or reports without naming the element).
void preScan(const std::string& xml, const std::string& source) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    std::ostringstream s;
    s << "XML error at line " << doc.ErrorRow() << ": " << doc.ErrorDesc();
    fail(source, s.str());
  }
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (!robot) fail(source, "no <robot> element");
  std::map<std::string, std::string> parent_joint_of_child;
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const char* name = j->Attribute("name");
    const char* type = j->Attribute("type");
    const std::string jname = name ? name : "<unnamed>";
    if (!type) fail(source, "joint '" + jname + "' has no type");
    const std::string jtype = type;
    if (jtype == "planar" || jtype == "floating") {
      fail(source, "joint '" + jname + "' has type '" + jtype +
                       "', which is not supported inside the tree (only the root link floats)");
    }
    if ((jtype == "revolute" || jtype == "prismatic") && !j->FirstChildElement("limit")) {
      fail(source, "joint '" + jname + "' (" + jtype + ") has no <limit> element");
    }
    const TiXmlElement* child = j->FirstChildElement("child");
    const char* child_link = child ? child->Attribute("link") : nullptr;
    if (!child_link) fail(source, "joint '" + jname + "' has no <child link=...>");
    auto [it, inserted] = parent_joint_of_child.emplace(child_link, jname);
    if (!inserted) {
      fail(source, "closed kinematic loop: link '" + std::string(child_link) + "' is the child of joints '" +
                       it->second + "' and '" + jname + "' (loops are not supported)");
    }
  }
}

}  // namespace

const RobotLink& RobotModel::link(const std::string& name) const {
  auto it = links.find(name);
  if (it == links.end()) throw std::out_of_range("robot model '" + this->name + "' has no link '" + name + "'");
  return it->second;
}

int RobotModel::jointIndex(const std::string& name) const {
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

RobotModel loadRobotModel(const std::string& urdf_file, const std::set<std::string>& locked_joints,
                          const std::map<std::string, double>& locked_positions) {
  std::ifstream in(urdf_file);
  if (!in) throw std::runtime_error("URDF file '" + urdf_file + "' cannot be opened");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parseRobotModel(buffer.str(), urdf_file, locked_joints, locked_positions);
}

RobotModel parseRobotModel(const std::string& xml, const std::string& source,
                           const std::set<std::string>& locked_joints,
                           const std::map<std::string, double>& locked_positions) {
  preScan(xml, source);
  urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(xml);
  if (!urdf) fail(source, "urdfdom rejected the file (its message is printed above)");
  urdf::LinkConstSharedPtr root = urdf->getRoot();
  if (!root) fail(source, "no root link");

  for (const auto& name : locked_joints) {
    auto j = urdf->getJoint(name);
    if (!j) fail(source, "locked joint '" + name + "' does not exist");
  }

  RobotModel model;
  model.name = urdf->getName();

  // Depth-first walk: each link is either the start of a new body (root or
  // child of a movable joint) or welded onto its parent's body.
  std::function<void(const urdf::LinkConstSharedPtr&, int, const Eigen::Isometry3d&)> visit;
  visit = [&](const urdf::LinkConstSharedPtr& link, int body, const Eigen::Isometry3d& body_from_link) {
    RobotLink info;
    info.name = link->name;
    info.body = body;
    info.body_from_link = body_from_link;
    if (link->inertial) {
      const auto& in = *link->inertial;
      if (!(in.mass >= 0.0) || !std::isfinite(in.mass)) fail(source, "link '" + link->name + "' has a negative mass");
      info.has_inertial = true;
      const Eigen::Isometry3d link_from_inertial = toIsometry(in.origin);
      Eigen::Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      info.mass_properties.mass = in.mass;
      info.mass_properties.com = link_from_inertial.translation();
      info.mass_properties.inertia_about_com =
          link_from_inertial.linear() * I * link_from_inertial.linear().transpose();
      if (in.mass > 0.0) {
        const Eigen::Vector3d eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
        if (eig.minCoeff() < -1e-12 || eig(0) + eig(1) < eig(2) * (1.0 - 1e-6) - 1e-12) {
          fail(source, "link '" + link->name +
                           "' has a non-physical inertia (not positive or violates the triangle inequality)");
        }
      }
      accumulate(model.bodies[body].mass_properties, info.mass_properties, body_from_link);
    }
    model.bodies[body].links.push_back(link->name);
    model.links.emplace(link->name, info);

    for (const auto& joint : link->child_joints) {
      urdf::LinkConstSharedPtr child = urdf->getLink(joint->child_link_name);
      const Eigen::Isometry3d parent_from_child = toIsometry(joint->parent_to_joint_origin_transform);
      const bool movable = joint->type == urdf::Joint::REVOLUTE || joint->type == urdf::Joint::CONTINUOUS ||
                           joint->type == urdf::Joint::PRISMATIC;
      if (joint->type == urdf::Joint::REVOLUTE || joint->type == urdf::Joint::CONTINUOUS) {
        ++model.urdf_revolute_joint_count;
      }
      if (!movable && joint->type != urdf::Joint::FIXED) {
        fail(source, "joint '" + joint->name + "' has an unsupported type");
      }
      Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
      if (movable) {
        if (axis.norm() < 1e-9) fail(source, "joint '" + joint->name + "' has a zero axis");
        axis.normalize();
      }
      double lower = 0.0, upper = 0.0;
      const bool limited = movable && joint->type != urdf::Joint::CONTINUOUS && joint->limits;
      if (limited) {
        lower = joint->limits->lower;
        upper = joint->limits->upper;
        if (lower > upper) fail(source, "joint '" + joint->name + "' has lower limit > upper limit");
      }
      if (!movable) {
        visit(child, body, body_from_link * parent_from_child);
        continue;
      }
      if (locked_joints.count(joint->name)) {
        double q = 0.0;
        if (auto it = locked_positions.find(joint->name); it != locked_positions.end()) q = it->second;
        if (limited) q = std::clamp(q, lower, upper);
        Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
        if (joint->type == urdf::Joint::PRISMATIC) {
          motion.translation() = q * axis;
        } else {
          motion.linear() = Eigen::AngleAxisd(q, axis).toRotationMatrix();
        }
        model.locked_joints.push_back(joint->name);
        visit(child, body, body_from_link * parent_from_child * motion);
        continue;
      }
      RobotJoint rj;
      rj.name = joint->name;
      rj.type = joint->type == urdf::Joint::PRISMATIC    ? JointType::Prismatic
                : joint->type == urdf::Joint::CONTINUOUS ? JointType::Continuous
                                                         : JointType::Revolute;
      rj.parent_body = body;
      const Eigen::Matrix3d align =
          rotationAligning(rj.type == JointType::Prismatic ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ(), axis);
      rj.parent_from_joint = body_from_link * parent_from_child;
      rj.parent_from_joint.linear() = rj.parent_from_joint.linear() * align;
      rj.child_from_joint = Eigen::Isometry3d::Identity();
      rj.child_from_joint.linear() = align;
      rj.has_position_limits = limited;
      rj.lower = lower;
      rj.upper = upper;
      if (joint->limits) {
        rj.effort_limit = joint->limits->effort;
        rj.velocity_limit = joint->limits->velocity;
      }
      RobotBody child_body;
      child_body.name = child->name;
      child_body.parent = body;
      child_body.joint = static_cast<int>(model.joints.size());
      model.bodies.push_back(child_body);
      rj.child_body = static_cast<int>(model.bodies.size()) - 1;
      model.joints.push_back(rj);
      visit(child, rj.child_body, Eigen::Isometry3d::Identity());
    }
  };

  RobotBody root_body;
  root_body.name = root->name;
  model.bodies.push_back(root_body);
  visit(root, 0, Eigen::Isometry3d::Identity());

  for (const auto& body : model.bodies) {
    model.total_mass += body.mass_properties.mass;
    if (body.mass_properties.mass > 0.0) continue;
    if (body.parent < 0) fail(source, "the root link '" + body.name + "' and the links welded to it have no mass");
    const auto& link = model.links.at(body.name);
    fail(source, "link '" + body.name + "' is moved by joint '" + model.joints[body.joint].name + "' but " +
                     (link.has_inertial ? "has zero mass" : "has no <inertial>") +
                     " (nor do the links fixed to it); zero-mass moving links are not supported");
  }
  return model;
}

}  // namespace ironflight::robot_model
