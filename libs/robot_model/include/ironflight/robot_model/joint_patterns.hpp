// Joint name patterns, as the plant's joint_control.locked_joints and the
// thrust estimator's locked_joints give them: a joint name, or a prefix
// followed by '*' ("l_shoulder_*").
#pragma once

#include <set>
#include <string>
#include <vector>

#include "ironflight/robot_model/robot_model.hpp"

namespace ironflight::robot_model {

// Whether `name` is `pattern`, or starts with it less its trailing '*'.
bool jointNameMatches(const std::string& name, const std::string& pattern);
// The movable joints of `model` that match any of `patterns`; throws std::invalid_argument
// "'<pattern>' matches no movable joint" for a pattern that matches none.
std::set<std::string> matchingJoints(const RobotModel& model, const std::vector<std::string>& patterns);

}  // namespace ironflight::robot_model
