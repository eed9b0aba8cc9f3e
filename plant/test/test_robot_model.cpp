// URDF -> rigid-body tree: masses, joints, limits, fixed-joint merging and
// the errors for unsupported files.
#include "ironflight/robot_model/robot_model.hpp"
#include "test_common.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace ironflight::plant;
using namespace ironflight::robot_model;

namespace {

std::string link(const std::string& name, double mass) {
  return "<link name=\"" + name + "\"><inertial><mass value=\"" + std::to_string(mass) +
         "\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>";
}
std::string joint(const std::string& name, const std::string& type, const std::string& parent, const std::string& child,
                  const std::string& extra = "") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" + child +
         "\"/><origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/>" + extra + "</joint>";
}
const std::string kLimit = "<axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"2\"/>";

std::string robot(const std::string& body) { return "<robot name=\"r\">" + body + "</robot>"; }

std::string errorOf(const std::string& xml) {
  try {
    parseRobotModel(xml, "test.urdf");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(RobotModel, OwnModelMassJointsAndLimits) {
  const RobotModel m = loadRobotModel(test::ownModelDir() + "/ironflight_mk3.urdf");
  EXPECT_NEAR(m.total_mass, 66.0, 0.5);
  EXPECT_EQ(m.joints.size(), 8u);  // 4 per arm
  EXPECT_EQ(m.bodies.size(), 9u);  // root + 8 arm bodies: everything else is welded
  EXPECT_EQ(m.bodies.front().name, "root_link");
  const int sp = m.jointIndex("l_shoulder_pitch");
  ASSERT_GE(sp, 0);
  EXPECT_NEAR(m.joints[sp].lower, -95.0 * M_PI / 180.0, 1e-6);
  EXPECT_NEAR(m.joints[sp].upper, 10.0 * M_PI / 180.0, 1e-6);
  EXPECT_GT(m.joints[sp].effort_limit, 0.0);
  // Turbines: arm 2.1 kg, chest 2.5 kg, jetpack 4.5 kg.
  EXPECT_NEAR(m.link("l_arm_jet_turbine").mass_properties.mass, 2.1, 0.05);
  EXPECT_NEAR(m.link("chest_l_jet_turbine").mass_properties.mass, 2.5, 0.05);
  EXPECT_NEAR(m.link("chest_jetpack").mass_properties.mass, 4.5, 0.05);
  for (const char* frame : {"root_link_imu", "head_tracking_camera", "tether_eyelet", "l_arm_jet_ft", "r_arm_jet_ft",
                            "chest_l_jet_ft", "chest_r_jet_ft", "l_sole", "r_sole"}) {
    EXPECT_NO_THROW(m.link(frame)) << frame;
  }
  // The arm turbine hangs below the elbow and is welded onto the forearm body.
  EXPECT_EQ(m.link("l_arm_jet_turbine").body, m.link("l_forearm").body);
}

TEST(RobotModel, ChestJetsCantedFifteenDegreesOutwards) {
  const RobotModel m = loadRobotModel(test::ownModelDir() + "/ironflight_mk3.urdf");
  for (const char* name : {"chest_l_jet_turbine", "chest_r_jet_turbine"}) {
    const auto& l = m.link(name);
    ASSERT_EQ(l.body, 0);
    // Thrust direction (-z of the jet frame) in the root frame at q = 0.
    const Eigen::Vector3d thrust = -(l.body_from_link.linear() * Eigen::Vector3d::UnitZ());
    EXPECT_NEAR(std::acos(thrust.z()) * 180.0 / M_PI, 15.0, 1e-6) << name;
    // Exhaust outwards => thrust points inwards (towards the robot's sagittal plane).
    const double side = l.body_from_link.translation().y();
    EXPECT_LT(thrust.y() * side, 0.0) << name;
  }
}

TEST(RobotModel, FixedJointsMergeInertia) {
  // Two 1 kg links 0.1 m apart, welded: one body of 2 kg, COM in the middle,
  // inertia = 2 * 0.01 + parallel-axis terms.
  const std::string xml = robot(link("a", 1.0) + link("b", 1.0) + joint("w", "fixed", "a", "b"));
  const RobotModel m = parseRobotModel(xml, "test.urdf");
  ASSERT_EQ(m.bodies.size(), 1u);
  const auto& mp = m.bodies[0].mass_properties;
  EXPECT_DOUBLE_EQ(mp.mass, 2.0);
  EXPECT_NEAR(mp.com.z(), 0.05, 1e-12);
  EXPECT_NEAR(mp.inertia_about_com(0, 0), 0.02 + 2.0 * 0.05 * 0.05, 1e-12);
  EXPECT_NEAR(mp.inertia_about_com(2, 2), 0.02, 1e-12);
}

TEST(RobotModel, LockedJointBecomesWeld) {
  const std::string xml = robot(link("a", 1.0) + link("b", 1.0) + joint("j", "revolute", "a", "b", kLimit));
  EXPECT_EQ(parseRobotModel(xml, "t").joints.size(), 1u);
  const RobotModel locked = parseRobotModel(xml, "t", {"j"}, {{"j", 5.0}});
  EXPECT_TRUE(locked.joints.empty());
  EXPECT_EQ(locked.bodies.size(), 1u);
  EXPECT_EQ(locked.locked_joints.size(), 1u);
  EXPECT_EQ(locked.urdf_revolute_joint_count, 1);
}

TEST(RobotModel, UnsupportedFeaturesNameTheElement) {
  const std::string planar =
      robot(link("a", 1.0) + link("b", 1.0) + joint("slide_plane", "planar", "a", "b", "<axis xyz=\"0 0 1\"/>"));
  EXPECT_NE(errorOf(planar).find("slide_plane"), std::string::npos) << errorOf(planar);
  const std::string floating = robot(link("a", 1.0) + link("b", 1.0) + joint("free_j", "floating", "a", "b"));
  EXPECT_NE(errorOf(floating).find("free_j"), std::string::npos);
  const std::string loop =
      robot(link("a", 1.0) + link("b", 1.0) + link("c", 1.0) + joint("j1", "revolute", "a", "b", kLimit) +
            joint("j2", "revolute", "a", "c", kLimit) + joint("j3", "revolute", "c", "b", kLimit));
  const std::string loop_error = errorOf(loop);
  EXPECT_NE(loop_error.find("loop"), std::string::npos) << loop_error;
  EXPECT_NE(loop_error.find("'b'"), std::string::npos) << loop_error;
  const std::string massless =
      robot(link("a", 1.0) + "<link name=\"ghost\"/>" + link("c", 1.0) + joint("j1", "revolute", "a", "ghost", kLimit) +
            joint("j2", "revolute", "ghost", "c", kLimit));
  const std::string massless_error = errorOf(massless);
  EXPECT_NE(massless_error.find("ghost"), std::string::npos) << massless_error;
  EXPECT_NE(massless_error.find("j1"), std::string::npos) << massless_error;
  const std::string no_limit =
      robot(link("a", 1.0) + link("b", 1.0) + joint("elbow_x", "revolute", "a", "b", "<axis xyz=\"0 1 0\"/>"));
  EXPECT_NE(errorOf(no_limit).find("elbow_x"), std::string::npos);
  EXPECT_THROW(loadRobotModel("/nonexistent/robot.urdf"), std::runtime_error);
}

TEST(RobotModel, RealModelCounts) {
  const std::string dir = test::realModelDir();
  if (dir.empty()) GTEST_SKIP() << "real iRonCub-Mk3 model folder (../shared/models/ironcub-mk3) is absent";
  const RobotModel m = loadRobotModel(dir + "/model.urdf");
  EXPECT_NEAR(m.total_mass, 65.95, 0.01);
  EXPECT_EQ(m.urdf_revolute_joint_count, 26);
  EXPECT_EQ(m.joints.size(), 26u);
  EXPECT_EQ(m.links.size(), 61u);
  for (const char* jet : {"l_arm_jet_turbine", "r_arm_jet_turbine", "chest_l_jet_turbine", "chest_r_jet_turbine"}) {
    EXPECT_NO_THROW(m.link(jet)) << jet;
  }
}

TEST(PlantParametersYaml, LoadsTheProjectFileAndNamesBadFields) {
  const PlantParameters p = loadPlantParameters(test::ownModelDir() + "/plant.yaml");
  EXPECT_EQ(p.jets.jets.size(), 4u);
  EXPECT_EQ(p.jets.jets[2].frame, "chest_l_jet_turbine");
  EXPECT_NEAR(p.jets.model.thrust_max, 227.03, 1e-9);  // from jets.yaml beside it
  EXPECT_EQ(p.contact.feet.size(), 2u);
  EXPECT_EQ(p.cables.size(), 1u);
  EXPECT_TRUE(std::filesystem::exists(p.urdf_file));

  const std::string file = testing::TempDir() + "/bad_plant.yaml";
  auto errorOfYaml = [&](const std::string& text) {
    std::ofstream(file) << text;
    try {
      loadPlantParameters(file);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(errorOfYaml("urdf_file: x.urdf\nintegration_step: fast\n").find("integration_step"), std::string::npos);
  EXPECT_NE(errorOfYaml("integration_step: 0.001\n").find("urdf_file"), std::string::npos);
  EXPECT_NE(errorOfYaml("urdf_file: x.urdf\ninitial:\n  base_rpy: [0, 1]\n").find("initial.base_rpy"),
            std::string::npos);
  EXPECT_NE(errorOfYaml("urdf_file: x.urdf\njets:\n  jets:\n    - {frame: a}\n").find("jets.model_file"),
            std::string::npos);
}

// Bad configurations reaching Plant::initialize name the field or file.
TEST(PlantParametersYaml, InitializeNamesTheBadField) {
  auto errorOfInit = [](const PlantParameters& p) {
    try {
      Plant plant;
      plant.initialize(p);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const PlantParameters good = test::ownParameters();
  PlantParameters p = good;
  p.jets.jets[0].frame = "no_such_frame";
  EXPECT_NE(errorOfInit(p).find("jets.jets[0].frame"), std::string::npos) << errorOfInit(p);
  p = good;
  p.sensors.imu.rate = 0.0;
  EXPECT_NE(errorOfInit(p).find("sensors.imu.rate"), std::string::npos) << errorOfInit(p);
  p = good;
  p.joint_control.locked_joints = {"no_joint_*"};
  EXPECT_NE(errorOfInit(p).find("locked_joints"), std::string::npos) << errorOfInit(p);
  p = good;
  p.contact.feet[1].points[0].frame = "nowhere";
  EXPECT_NE(errorOfInit(p).find("contact.feet[1].points[0]"), std::string::npos) << errorOfInit(p);
  p = good;
  p.contact.stiffness = 0.0;
  EXPECT_NE(errorOfInit(p).find("contact.stiffness"), std::string::npos) << errorOfInit(p);
  p = good;
  p.contact.dynamic_friction = p.contact.static_friction + 0.1;
  EXPECT_NE(errorOfInit(p).find("static_friction >= dynamic_friction"), std::string::npos) << errorOfInit(p);
  p = good;
  p.urdf_file = "/nonexistent/robot.urdf";
  EXPECT_NE(errorOfInit(p).find("/nonexistent/robot.urdf"), std::string::npos) << errorOfInit(p);
  const std::string broken = testing::TempDir() + "/broken.urdf";
  std::ofstream(broken) << "<robot name=\"x\"><link name=\"a\"></robot";
  p.urdf_file = broken;
  EXPECT_FALSE(errorOfInit(p).empty());
  p = good;
  p.integration_step = 0.0;
  EXPECT_NE(errorOfInit(p).find("integration_step"), std::string::npos) << errorOfInit(p);
  Plant uninitialized;
  EXPECT_THROW(uninitialized.advance(0.001), std::logic_error);
}
