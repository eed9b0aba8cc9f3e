// Helpers shared by the plant tests.
#pragma once

#include "ironflight/plant/plant.hpp"

#include <cstdlib>
#include <filesystem>
#include <string>
#include "ironflight/testing/paths.hpp"

namespace ironflight::plant::test {

using ironflight::testing::sourceDir;

inline std::string ownModelDir() { return sourceDir() + "/models/ironflight-mk3"; }

// The real iRonCub-Mk3 data folder, or "" when absent.
inline std::string realModelDir() {
  if (const char* shared = std::getenv("IRONFLIGHT_SHARED_DIR")) {
    const std::string d = std::string(shared) + "/models/ironcub-mk3";
    if (std::filesystem::exists(d + "/model.urdf")) return d;
  }
  const std::string d = sourceDir() + "/../shared/models/ironcub-mk3";
  return std::filesystem::exists(d + "/model.urdf") ? d : "";
}

// The project's model with noise-free sensors (tests that compare physics).
inline PlantParameters ownParameters(bool noise_free = true) {
  PlantParameters p = loadPlantParameters(ownModelDir() + "/plant.yaml");
  // These tests set a throttle once and hold it, where jet control would
  // command at 10 Hz: the ECU's command-loss failsafe is off here and has a
  // test of its own (EcuFailsafeIdlesThenStopsATurbineWhoseCommandsStop).
  p.jets.command_loss_idle_after = 0.0;
  p.jets.command_loss_off_after = 0.0;
  if (noise_free) {
    auto& s = p.sensors;
    s.imu.gyro = {};
    s.imu.accelerometer = {};
    s.imu.orientation_std = 0.0;
    s.camera.position_std = s.camera.orientation_std = s.camera.linear_velocity_std = s.camera.angular_velocity_std =
        0.0;
    s.ft.force = {};
    s.ft.torque = {};
    s.joints.position_std = s.joints.velocity_std = s.joints.effort_std = 0.0;
    s.rpm.std_krpm = 0.0;
  }
  return p;
}

// Plant parameters for the real iRonCub-Mk3 URDF in `dir`: the project's
// sensor/contact/jet settings with the real model's frames. Leg joints are
// locked (welded at 0): the flight controller does not use them and the
// light feet on PD-held ankles would need a much smaller step.
inline PlantParameters realModelParameters(const std::string& dir, bool noise_free = true) {
  PlantParameters p = ownParameters(noise_free);
  p.urdf_file = dir + "/model.urdf";
  p.initial.joint_positions.clear();
  p.initial.joint_positions["l_shoulder_roll"] = p.initial.joint_positions["r_shoulder_roll"] = 0.3;
  p.initial.joint_positions["l_elbow"] = p.initial.joint_positions["r_elbow"] = 0.3;
  p.joint_control.locked_joints = {"l_hip_*", "r_hip_*", "l_knee", "r_knee", "l_ankle_*", "r_ankle_*"};
  p.jets.jets = {{"l_arm_jet_turbine", "", "", 1.0},
                 {"r_arm_jet_turbine", "", "", 1.0},
                 {"chest_l_jet_turbine", "l_jet_ft", "", 1.0},
                 {"chest_r_jet_turbine", "r_jet_ft", "", 1.0}};
  p.contact.feet.clear();
  for (const char* side : {"l", "r"}) {
    FootParameters foot;
    foot.name = side[0] == 'l' ? "left" : "right";
    for (int k = 1; k <= 4; ++k) {
      foot.points.push_back(
          {std::string(side) + "_sole_" + std::to_string(k), Eigen::Vector3d(0.0, 0.0, p.contact.sphere_radius)});
    }
    p.contact.feet.push_back(foot);
  }
  p.cables.clear();  // the real model has no eyelet frame
  p.wind.link = "chest";
  p.sensors.imu.frame = "root_link";
  p.sensors.camera.frame = "realsense_imu";
  return p;
}

}  // namespace ironflight::plant::test
