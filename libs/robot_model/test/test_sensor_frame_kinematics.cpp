// SensorFrameKinematics on the project's own robot model: the jet-mount FT
// frames follow the arm joints, the jetpack's do not, and missing or bad joint
// states are refused with the joint's name.
#include "ironflight/robot_model/sensor_frame_kinematics.hpp"

#include <gtest/gtest.h>

#include "own_model.hpp"

#include <cstdlib>
#include <string>

using namespace ironflight::robot_model;

namespace {

const std::vector<std::string> kFrames = {"l_arm_jet_ft", "r_arm_jet_ft", "chest_l_jet_ft", "chest_r_jet_ft"};
const std::vector<std::string> kArm = {"l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw", "l_elbow",
                                       "r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow"};

double angleBetween(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

}  // namespace

TEST(SensorFrameKinematics, ArmFramesDependOnTheArmJointsJetpackFramesOnNone) {
  SensorFrameKinematics k;
  k.initialize(loadRobotModel(ownModelUrdf()), kFrames);
  ASSERT_EQ(k.frameCount(), 4u);
  EXPECT_EQ(k.jointsMoving(0),
            (std::vector<std::string>{"l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw", "l_elbow"}));
  EXPECT_EQ(k.jointsMoving(1),
            (std::vector<std::string>{"r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow"}));
  EXPECT_TRUE(k.jointsMoving(2).empty());
  EXPECT_TRUE(k.jointsMoving(3).empty());
}

TEST(SensorFrameKinematics, ElbowRotationTurnsTheForearmFrameByTheSameAngleOnly) {
  SensorFrameKinematics k;
  k.initialize(loadRobotModel(ownModelUrdf()), kFrames);
  std::vector<double> q = {0.1, 0.15, 0.0, 0.1, 0.1, 0.15, 0.0, 0.1};
  k.setJointState(kArm, q);
  const Eigen::Isometry3d l0 = k.frameInBase(0), r0 = k.frameInBase(1), c0 = k.frameInBase(2);
  q[3] += 0.3;  // l_elbow
  k.setJointState(kArm, q);
  EXPECT_NEAR(angleBetween(l0, k.frameInBase(0)), 0.3, 1e-9);
  EXPECT_GT((l0.translation() - k.frameInBase(0).translation()).norm(), 1e-3);  // the forearm swings
  EXPECT_NEAR(angleBetween(r0, k.frameInBase(1)), 0.0, 1e-12);
  EXPECT_NEAR(angleBetween(c0, k.frameInBase(2)), 0.0, 1e-12);
  EXPECT_NEAR((c0.translation() - k.frameInBase(2).translation()).norm(), 0.0, 1e-12);
}

TEST(SensorFrameKinematics, NamesInAnyOrderAndExtraJointsAreIgnored) {
  SensorFrameKinematics a, b;
  a.initialize(loadRobotModel(ownModelUrdf()), kFrames);
  b.initialize(loadRobotModel(ownModelUrdf()), kFrames);
  const std::vector<double> q = {0.2, 0.1, -0.1, 0.4, 0.3, 0.2, 0.1, 0.5};
  a.setJointState(kArm, q);
  std::vector<std::string> names(kArm.rbegin(), kArm.rend());
  std::vector<double> qr(q.rbegin(), q.rend());
  names.push_back("not_a_joint");
  qr.push_back(7.0);
  b.setJointState(names, qr);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_TRUE(a.frameInBase(i).isApprox(b.frameInBase(i), 1e-12)) << i;
}

TEST(SensorFrameKinematics, MissingOrNonFiniteJointIsRefusedNamingIt) {
  SensorFrameKinematics k;
  k.initialize(loadRobotModel(ownModelUrdf()), kFrames);
  std::vector<std::string> names = kArm;
  std::vector<double> q(8, 0.1);
  names.pop_back();  // r_elbow
  q.pop_back();
  try {
    k.setJointState(names, q);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'r_elbow' (moves frame 'r_arm_jet_ft') missing"), std::string::npos)
        << e.what();
  }
  q.assign(8, 0.1);
  q[1] = std::nan("");
  EXPECT_THROW(k.setJointState(kArm, q), std::invalid_argument);
  EXPECT_THROW(k.setJointState(kArm, {0.1}), std::invalid_argument);
  EXPECT_THROW(SensorFrameKinematics().initialize(loadRobotModel(ownModelUrdf()), {"no_such_link"}), std::out_of_range);
}

TEST(SensorFrameKinematics, PointVelocityMatchesTheFiniteDifferenceOfItsPosition) {
  SensorFrameKinematics k;
  k.initialize(loadRobotModel(ownModelUrdf()), {"l_arm_jet_turbine"});
  const std::vector<double> q = {0.2, 0.1, -0.1, 0.4, 0.3, 0.2, 0.1, 0.5};
  const std::vector<double> qd = {0.5, -0.3, 0.2, 1.0, 0.0, 0.0, 0.0, 0.0};
  const Eigen::Vector3d com(0.0, 0.0, -0.15);  // the turbine's centre of mass in its link
  k.setJointState(kArm, q, qd);
  const Eigen::Vector3d v = k.linkPointVelocityInBase("l_arm_jet_turbine", com);
  const double h = 1e-6;
  std::vector<double> q1 = q, q0 = q;
  for (std::size_t i = 0; i < q.size(); ++i) {
    q1[i] += h * qd[i];
    q0[i] -= h * qd[i];
  }
  k.setJointState(kArm, q1);
  const Eigen::Vector3d p1 = k.frameInBase(0) * com;
  k.setJointState(kArm, q0);
  const Eigen::Vector3d p0 = k.frameInBase(0) * com;
  EXPECT_GT(v.norm(), 0.1);
  EXPECT_LT((v - (p1 - p0) / (2 * h)).norm(), 1e-6) << v.transpose() << " vs " << ((p1 - p0) / (2 * h)).transpose();
  // No joint velocities given: the point is still.
  EXPECT_LT(k.linkPointVelocityInBase("l_arm_jet_turbine", com).norm(), 1e-12);
}
