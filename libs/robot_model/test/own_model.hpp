// The project's own robot model, for the robot_model tests (ctest runs them
// from the repository root; IRONFLIGHT_SOURCE_DIR when run from elsewhere).
#pragma once

#include <cstdlib>
#include <string>

inline std::string ownModelUrdf() {
  const char* d = std::getenv("IRONFLIGHT_SOURCE_DIR");
  return std::string(d ? d : ".") + "/models/ironflight-mk3/ironflight_mk3.urdf";
}
