#include "ironflight/robot_model/centroidal_kinematics.hpp"

#include "ironflight/robot_model/simbody_tree.hpp"

#include <cmath>
#include <stdexcept>

namespace ironflight::robot_model {

struct CentroidalKinematics::Impl {
  RobotModel model;
  std::vector<std::string> joint_names;
  // Simbody system with no forces: only positions and velocities are realised.
  std::unique_ptr<SimTK::MultibodySystem> system;
  std::unique_ptr<SimTK::SimbodyMatterSubsystem> matter;
  std::vector<SimTK::MobilizedBody> mobods;
  SimTK::State state;
  // is_descendant[j][b]: body b moves with joint j (b is the joint's child or below it).
  std::vector<std::vector<bool>> is_descendant;
  bool has_state = false;

  void requireState() const {
    if (!has_state) throw std::logic_error("CentroidalKinematics: setState() was not called");
  }
  void requireJoint(int j) const {
    if (j < 0 || j >= static_cast<int>(model.joints.size()))
      throw std::out_of_range("CentroidalKinematics: joint index " + std::to_string(j) + " out of range");
  }
  // World origin and unit axis of joint j (z of the joint frame for a pin, x for a slider).
  void jointAxis(int j, Eigen::Vector3d& origin, Eigen::Vector3d& axis, bool& prismatic) const {
    const auto& joint = model.joints[static_cast<size_t>(j)];
    const Eigen::Isometry3d X_GP = toEigen(mobods[static_cast<size_t>(joint.parent_body)].getBodyTransform(state));
    const Eigen::Isometry3d X_GF = X_GP * joint.parent_from_joint;
    prismatic = joint.type == JointType::Prismatic;
    origin = X_GF.translation();
    axis = X_GF.linear().col(prismatic ? 0 : 2);
  }
};

CentroidalKinematics::CentroidalKinematics() = default;
CentroidalKinematics::~CentroidalKinematics() = default;
CentroidalKinematics::CentroidalKinematics(CentroidalKinematics&&) noexcept = default;
CentroidalKinematics& CentroidalKinematics::operator=(CentroidalKinematics&&) noexcept = default;

void CentroidalKinematics::initialize(const RobotModel& model) {
  if (model.bodies.empty()) throw std::invalid_argument("CentroidalKinematics: the robot model has no bodies");
  auto impl = std::make_unique<Impl>();
  impl->model = model;
  for (const auto& j : model.joints) impl->joint_names.push_back(j.name);
  impl->system = std::make_unique<SimTK::MultibodySystem>();
  impl->matter = std::make_unique<SimTK::SimbodyMatterSubsystem>(*impl->system);
  impl->mobods = addRobotToSimbody(impl->model, *impl->matter);
  impl->state = impl->system->realizeTopology();
  const size_t nb = model.bodies.size();
  impl->is_descendant.assign(model.joints.size(), std::vector<bool>(nb, false));
  for (size_t b = 0; b < nb; ++b) {
    // Bodies are ordered parents first: walk up from b and mark every joint on the way.
    for (int c = static_cast<int>(b); c >= 0 && model.bodies[static_cast<size_t>(c)].parent >= 0;
         c = model.bodies[static_cast<size_t>(c)].parent) {
      impl->is_descendant[static_cast<size_t>(model.bodies[static_cast<size_t>(c)].joint)][b] = true;
    }
  }
  impl_ = std::move(impl);
}

void CentroidalKinematics::setState(const KinematicState& s) {
  if (!impl_) throw std::logic_error("CentroidalKinematics: initialize() was not called");
  const auto nj = static_cast<Eigen::Index>(impl_->joint_names.size());
  auto check = [&](const Eigen::VectorXd& v, const char* field) {
    if (v.size() != 0 && v.size() != nj) {
      throw std::invalid_argument(std::string("KinematicState.") + field + ": expected " + std::to_string(nj) +
                                  " values, got " + std::to_string(v.size()));
    }
    if (!v.allFinite()) throw std::invalid_argument(std::string("KinematicState.") + field + " is not finite");
  };
  check(s.joint_positions, "joint_positions");
  check(s.joint_velocities, "joint_velocities");
  if (!s.base_pose.matrix().allFinite() || !s.base_linear_velocity.allFinite() ||
      !s.base_angular_velocity.allFinite()) {
    throw std::invalid_argument("KinematicState: base pose or twist is not finite");
  }
  auto& st = impl_->state;
  Eigen::Matrix3d R = s.base_pose.linear();
  R = Eigen::Quaterniond(R).normalized().toRotationMatrix();  // tolerate a slightly non-orthonormal input
  impl_->mobods[0].setQToFitTransform(
      st, SimTK::Transform(toSimTK(R), toSimTK(Eigen::Vector3d(s.base_pose.translation()))));
  for (Eigen::Index j = 0; j < nj; ++j) {
    const auto& joint = impl_->model.joints[static_cast<size_t>(j)];
    const auto& mb = impl_->mobods[static_cast<size_t>(joint.child_body)];
    mb.setOneQ(st, 0, s.joint_positions.size() ? s.joint_positions[j] : 0.0);
  }
  impl_->system->realize(st, SimTK::Stage::Position);
  impl_->mobods[0].setUToFitVelocity(
      st, SimTK::SpatialVec(toSimTK(s.base_angular_velocity), toSimTK(s.base_linear_velocity)));
  for (Eigen::Index j = 0; j < nj; ++j) {
    const auto& joint = impl_->model.joints[static_cast<size_t>(j)];
    impl_->mobods[static_cast<size_t>(joint.child_body)].setOneU(
        st, 0, s.joint_velocities.size() ? s.joint_velocities[j] : 0.0);
  }
  impl_->system->realize(st, SimTK::Stage::Velocity);
  impl_->has_state = true;
}

const RobotModel& CentroidalKinematics::model() const { return impl_->model; }
const std::vector<std::string>& CentroidalKinematics::jointNames() const { return impl_->joint_names; }

int CentroidalKinematics::jointIndex(const std::string& name) const {
  for (size_t i = 0; i < impl_->joint_names.size(); ++i) {
    if (impl_->joint_names[i] == name) return static_cast<int>(i);
  }
  throw std::out_of_range("CentroidalKinematics: no movable joint '" + name + "' in model '" + impl_->model.name + "'");
}

double CentroidalKinematics::totalMass() const { return impl_->model.total_mass; }

Eigen::Vector3d CentroidalKinematics::comPosition() const {
  impl_->requireState();
  return toEigen(impl_->matter->calcSystemMassCenterLocationInGround(impl_->state));
}

Eigen::Vector3d CentroidalKinematics::comVelocity() const {
  impl_->requireState();
  return toEigen(impl_->matter->calcSystemMassCenterVelocityInGround(impl_->state));
}

Eigen::Vector3d CentroidalKinematics::linearMomentum() const {
  impl_->requireState();
  return toEigen(impl_->matter->calcSystemCentralMomentum(impl_->state)[1]);
}

Eigen::Vector3d CentroidalKinematics::angularMomentum() const {
  impl_->requireState();
  return toEigen(impl_->matter->calcSystemCentralMomentum(impl_->state)[0]);
}

Eigen::Matrix3d CentroidalKinematics::centroidalInertia() const {
  impl_->requireState();
  const SimTK::Inertia I = impl_->matter->calcSystemCentralInertiaInGround(impl_->state);
  Eigen::Matrix3d m;
  const SimTK::Mat33 M = I.toMat33();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = M(i, j);
  return m;
}

Eigen::Isometry3d CentroidalKinematics::framePose(const std::string& link) const {
  impl_->requireState();
  const RobotLink& l = impl_->model.link(link);
  return toEigen(impl_->mobods[static_cast<size_t>(l.body)].getBodyTransform(impl_->state)) * l.body_from_link;
}

Eigen::Vector3d CentroidalKinematics::linkPointVelocity(const std::string& link,
                                                        const Eigen::Vector3d& point_in_link) const {
  impl_->requireState();
  const RobotLink& l = impl_->model.link(link);
  const Eigen::Vector3d on_body = l.body_from_link * point_in_link;
  return toEigen(
      impl_->mobods[static_cast<size_t>(l.body)].findStationVelocityInGround(impl_->state, toSimTK(on_body)));
}

Eigen::Matrix3Xd CentroidalKinematics::framePositionJacobian(const std::string& link,
                                                             const std::vector<int>& joints) const {
  const RobotLink& l = impl_->model.link(link);
  const Eigen::Vector3d r = framePose(link).translation();
  Eigen::Matrix3Xd J = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(joints.size()));
  for (size_t k = 0; k < joints.size(); ++k) {
    const int j = joints[k];
    impl_->requireJoint(j);
    if (!impl_->is_descendant[static_cast<size_t>(j)][static_cast<size_t>(l.body)]) continue;
    Eigen::Vector3d origin, axis;
    bool prismatic = false;
    impl_->jointAxis(j, origin, axis, prismatic);
    J.col(static_cast<Eigen::Index>(k)) = prismatic ? axis : Eigen::Vector3d(axis.cross(r - origin));
  }
  return J;
}

Eigen::Matrix3Xd CentroidalKinematics::frameAxisJacobian(const std::string& link, const Eigen::Vector3d& axis_in_link,
                                                         const std::vector<int>& joints) const {
  const RobotLink& l = impl_->model.link(link);
  const Eigen::Vector3d a = framePose(link).linear() * axis_in_link;
  Eigen::Matrix3Xd J = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(joints.size()));
  for (size_t k = 0; k < joints.size(); ++k) {
    const int j = joints[k];
    impl_->requireJoint(j);
    if (!impl_->is_descendant[static_cast<size_t>(j)][static_cast<size_t>(l.body)]) continue;
    Eigen::Vector3d origin, axis;
    bool prismatic = false;
    impl_->jointAxis(j, origin, axis, prismatic);
    if (!prismatic) J.col(static_cast<Eigen::Index>(k)) = axis.cross(a);  // a slider does not turn the frame
  }
  return J;
}

Eigen::Matrix3Xd CentroidalKinematics::comJacobian(const std::vector<int>& joints) const {
  impl_->requireState();
  const auto& model = impl_->model;
  const double M = model.total_mass;
  Eigen::Matrix3Xd J = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(joints.size()));
  if (!(M > 0.0)) return J;
  for (size_t k = 0; k < joints.size(); ++k) {
    const int j = joints[k];
    impl_->requireJoint(j);
    // dc/dq_j = (1/M) sum over the moving subtree of m_b * (w x (c_b - p)) (or m_b * w for a slider).
    Eigen::Vector3d origin, axis;
    bool prismatic = false;
    impl_->jointAxis(j, origin, axis, prismatic);
    double m_sub = 0.0;
    Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
    for (size_t b = 0; b < model.bodies.size(); ++b) {
      if (!impl_->is_descendant[static_cast<size_t>(j)][b]) continue;
      const auto& mp = model.bodies[b].mass_properties;
      const Eigen::Isometry3d X_GB = toEigen(impl_->mobods[b].getBodyTransform(impl_->state));
      m_sub += mp.mass;
      first_moment += mp.mass * (X_GB * mp.com);
    }
    if (m_sub <= 0.0) continue;
    const Eigen::Vector3d c_sub = first_moment / m_sub;
    J.col(static_cast<Eigen::Index>(k)) =
        (m_sub / M) * (prismatic ? axis : Eigen::Vector3d(axis.cross(c_sub - origin)));
  }
  return J;
}

}  // namespace ironflight::robot_model
