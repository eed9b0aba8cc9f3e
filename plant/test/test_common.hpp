// Helpers shared by the plant tests.
#pragma once

#include "ironflight/plant/plant.hpp"

#include <cstdlib>
#include <filesystem>
#include <string>

namespace ironflight::plant::test {

inline std::string sourceDir() {
  const char* dir = std::getenv("IRONFLIGHT_SOURCE_DIR");
  return dir ? dir : ".";
}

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
  if (noise_free) {
    auto& s = p.sensors;
    s.imu.gyro = {};
    s.imu.accelerometer = {};
    s.imu.orientation_std = 0.0;
    s.camera.position_std = s.camera.orientation_std = s.camera.linear_velocity_std = s.camera.angular_velocity_std = 0.0;
    s.ft.force = {};
    s.ft.torque = {};
    s.joints.position_std = s.joints.velocity_std = s.joints.effort_std = 0.0;
    s.rpm.std_krpm = 0.0;
  }
  return p;
}

}  // namespace ironflight::plant::test
