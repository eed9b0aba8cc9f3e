// CentroidalKinematics on the project's own robot model: Jacobians against
// finite differences, momenta against rigid-body identities.
#include "ironflight/robot_model/centroidal_kinematics.hpp"

#include <gtest/gtest.h>

#include "own_model.hpp"

#include <cstdlib>
#include <string>

using namespace ironflight::robot_model;

namespace {

const char* kJets[] = {"l_arm_jet_turbine", "r_arm_jet_turbine", "chest_l_jet_turbine", "chest_r_jet_turbine"};

struct Fixture {
  CentroidalKinematics k;
  KinematicState s;
  std::vector<int> arm;
  Fixture() {
    k.initialize(loadRobotModel(ownModelUrdf()));
    for (const char* n : {"l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw", "l_elbow", "r_shoulder_pitch",
                          "r_shoulder_roll", "r_shoulder_yaw", "r_elbow"}) {
      arm.push_back(k.jointIndex(n));
    }
    const auto nj = static_cast<Eigen::Index>(k.jointNames().size());
    s.joint_positions = Eigen::VectorXd::Zero(nj);
    s.joint_velocities = Eigen::VectorXd::Zero(nj);
    for (Eigen::Index i = 0; i < nj; ++i) s.joint_positions[i] = 0.1 + 0.05 * static_cast<double>(i);
    s.base_pose.linear() =
        (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    s.base_pose.translation() = Eigen::Vector3d(0.2, -0.1, 0.9);
    k.setState(s);
  }
};

}  // namespace

TEST(CentroidalKinematics, MassAndCoMOfTheOwnModel) {
  Fixture f;
  EXPECT_NEAR(f.k.totalMass(), 66.0, 3.0);
  // The CoM of a standing humanoid is near the pelvis: within 0.3 m of the base origin.
  EXPECT_LT((f.k.comPosition() - f.s.base_pose.translation()).norm(), 0.3);
  EXPECT_THROW(f.k.jointIndex("no_such_joint"), std::out_of_range);
  EXPECT_THROW(f.k.framePose("no_such_link"), std::out_of_range);
}

TEST(CentroidalKinematics, JacobiansMatchFiniteDifferences) {
  Fixture f;
  const double h = 1e-6;
  for (const char* jet : kJets) {
    const Eigen::Matrix3Xd Jr = f.k.framePositionJacobian(jet, f.arm);
    const Eigen::Matrix3Xd Ja = f.k.frameAxisJacobian(jet, -Eigen::Vector3d::UnitZ(), f.arm);
    for (size_t c = 0; c < f.arm.size(); ++c) {
      KinematicState plus = f.s, minus = f.s;
      plus.joint_positions[f.arm[c]] += h;
      minus.joint_positions[f.arm[c]] -= h;
      CentroidalKinematics& k = f.k;
      k.setState(plus);
      const Eigen::Isometry3d Xp = k.framePose(jet);
      const Eigen::Vector3d cp = k.comPosition();
      k.setState(minus);
      const Eigen::Isometry3d Xm = k.framePose(jet);
      const Eigen::Vector3d cm = k.comPosition();
      k.setState(f.s);
      const Eigen::Vector3d dr = (Xp.translation() - Xm.translation()) / (2 * h);
      const Eigen::Vector3d da = (Xp.linear() - Xm.linear()) * (-Eigen::Vector3d::UnitZ()) / (2 * h);
      const Eigen::Vector3d dc = (cp - cm) / (2 * h);
      const auto col = static_cast<Eigen::Index>(c);
      EXPECT_LT((Jr.col(col) - dr).norm(), 1e-6) << jet << " joint " << c;
      EXPECT_LT((Ja.col(col) - da).norm(), 1e-6) << jet << " joint " << c;
      EXPECT_LT((f.k.comJacobian(f.arm).col(col) - dc).norm(), 1e-6) << "CoM joint " << c;
    }
  }
  // An arm joint moves its own arm's jet and not the jetpack's.
  const int l_elbow = f.k.jointIndex("l_elbow");
  EXPECT_GT(f.k.framePositionJacobian("l_arm_jet_turbine", {l_elbow}).norm(), 1e-3);
  EXPECT_EQ(f.k.framePositionJacobian("chest_l_jet_turbine", {l_elbow}).norm(), 0.0);
}

TEST(CentroidalKinematics, MomentaOfARigidMotion) {
  Fixture f;
  // Joints still, base rotating and translating: p = m v_com, L = I_c w.
  KinematicState s = f.s;
  s.base_angular_velocity = Eigen::Vector3d(0.2, -0.4, 0.7);
  s.base_linear_velocity = Eigen::Vector3d(0.5, 0.1, -0.3);
  f.k.setState(s);
  const Eigen::Vector3d c = f.k.comPosition();
  const Eigen::Vector3d v_com_expected =
      s.base_linear_velocity + s.base_angular_velocity.cross(c - s.base_pose.translation());
  EXPECT_LT((f.k.comVelocity() - v_com_expected).norm(), 1e-9);
  EXPECT_LT((f.k.linearMomentum() - f.k.totalMass() * v_com_expected).norm(), 1e-8);
  EXPECT_LT((f.k.angularMomentum() - f.k.centroidalInertia() * s.base_angular_velocity).norm(), 1e-8);
  // Base still, joints moving: CoM velocity = comJacobian * qdot over all joints.
  KinematicState m = f.s;
  std::vector<int> all;
  for (size_t i = 0; i < f.k.jointNames().size(); ++i) {
    all.push_back(static_cast<int>(i));
    m.joint_velocities[static_cast<Eigen::Index>(i)] = 0.3 - 0.07 * static_cast<double>(i);
  }
  f.k.setState(m);
  EXPECT_LT((f.k.comVelocity() - f.k.comJacobian(all) * m.joint_velocities).norm(), 1e-9);
  // The centroidal inertia is symmetric positive definite.
  const Eigen::Matrix3d I = f.k.centroidalInertia();
  EXPECT_LT((I - I.transpose()).norm(), 1e-12);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues().minCoeff(), 0.1);
}

TEST(CentroidalKinematics, BadInputsNameTheField) {
  Fixture f;
  KinematicState s = f.s;
  s.joint_positions = Eigen::VectorXd::Zero(3);
  try {
    f.k.setState(s);
    FAIL() << "accepted 3 joint positions";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joint_positions"), std::string::npos) << e.what();
  }
  s = f.s;
  s.base_linear_velocity.x() = std::nan("");
  EXPECT_THROW(f.k.setState(s), std::invalid_argument);
  CentroidalKinematics empty;
  EXPECT_THROW(empty.initialize(RobotModel{}), std::invalid_argument);
}
