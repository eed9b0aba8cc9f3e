// CentroidalStateBuilder on the project's model: the MPC's state and jet
// geometry from a kinematic state.
#include "ironflight/flight_control/centroidal_state.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

using namespace ironflight::flight_control;
using namespace ironflight::robot_model;

namespace {

const std::array<std::string, kJetCount> kJets = {"l_arm_jet_turbine", "r_arm_jet_turbine", "chest_l_jet_turbine",
                                                  "chest_r_jet_turbine"};

RobotModel ownModel() {
  const char* d = std::getenv("IRONFLIGHT_SOURCE_DIR");
  return loadRobotModel(std::string(d ? d : ".") + "/models/ironflight-mk3/ironflight_mk3.urdf");
}

}  // namespace

TEST(CentroidalState, RpyRoundTrip) {
  for (const Eigen::Vector3d& rpy :
       {Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(-0.5, 0.4, -3.0), Eigen::Vector3d(0.0, 0.0, 3.1)}) {
    const Eigen::Matrix3d R =
        (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    EXPECT_LT((rpyFromRotation(R) - rpy).norm(), 1e-12);
  }
}

TEST(CentroidalState, UprightRobotPushesUpAndGeometryIsConsistent) {
  CentroidalStateBuilder b;
  b.initialize(ownModel(), kJets);
  KinematicState s;
  const auto nj = static_cast<Eigen::Index>(b.kinematics().jointNames().size());
  s.joint_positions = Eigen::VectorXd::Zero(nj);
  s.joint_velocities = Eigen::VectorXd::Zero(nj);
  // The hover arm pose of plant.yaml.
  s.joint_positions[b.armJointIndices()[1]] = s.joint_positions[b.armJointIndices()[5]] = 0.15;
  s.joint_positions[b.armJointIndices()[3]] = s.joint_positions[b.armJointIndices()[7]] = 0.15;
  s.base_pose.translation() = Eigen::Vector3d(0.0, 0.0, 0.8);
  s.joint_velocities[b.armJointIndices()[0]] = 0.5;  // one arm swinging: momentum not zero
  MpcInput in;
  b.compute(s, in);
  EXPECT_NEAR(in.geometry.mass, b.kinematics().totalMass(), 1e-12);
  EXPECT_LT(in.rpy.norm(), 1e-12);
  EXPECT_GT(in.angular_momentum.norm(), 1e-3);
  EXPECT_NEAR(in.joint_positions[3], 0.15, 1e-12);
  double vertical = 0.0;
  for (int i = 0; i < kJetCount; ++i) {
    EXPECT_NEAR(in.geometry.axes.col(i).norm(), 1.0, 1e-12);
    EXPECT_GT(in.geometry.axes(2, i), 0.9) << "jet " << i << " must push the upright robot up";
    vertical += in.geometry.axes(2, i);
  }
  // Weight can be carried: four ~unit vertical components.
  EXPECT_GT(vertical, 3.6);
  // Left and right jets mirror each other about the sagittal plane.
  EXPECT_NEAR(in.geometry.positions_rel_com(1, 0), -in.geometry.positions_rel_com(1, 1), 0.02);
  EXPECT_NEAR(in.geometry.positions_rel_com(1, 2), -in.geometry.positions_rel_com(1, 3), 0.02);
  // d(r - c)/dq against a finite difference on one arm joint.
  const double h = 1e-6;
  for (int j : {0, 3, 5}) {
    KinematicState p = s, m = s;
    p.joint_positions[b.armJointIndices()[static_cast<size_t>(j)]] += h;
    m.joint_positions[b.armJointIndices()[static_cast<size_t>(j)]] -= h;
    MpcInput ip, im;
    b.compute(p, ip);
    b.compute(m, im);
    for (int i = 0; i < kJetCount; ++i) {
      const Eigen::Vector3d fd =
          (ip.geometry.positions_rel_com.col(i) - im.geometry.positions_rel_com.col(i)) / (2 * h);
      EXPECT_LT((in.geometry.d_position_d_joint[i].col(j) - fd).norm(), 1e-6) << "jet " << i << " joint " << j;
      const Eigen::Vector3d fa = (ip.geometry.axes.col(i) - im.geometry.axes.col(i)) / (2 * h);
      EXPECT_LT((in.geometry.d_axis_d_joint[i].col(j) - fa).norm(), 1e-6) << "jet " << i << " joint " << j;
    }
  }
}

TEST(CentroidalState, MissingFramesAreNamed) {
  CentroidalStateBuilder b;
  auto jets = kJets;
  jets[2] = "no_such_jet";
  try {
    b.initialize(ownModel(), jets);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_jet"), std::string::npos) << e.what();
  }
}
