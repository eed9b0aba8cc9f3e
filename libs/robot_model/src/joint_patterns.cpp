#include "ironflight/robot_model/joint_patterns.hpp"

#include <stdexcept>

namespace ironflight::robot_model {

bool jointNameMatches(const std::string& name, const std::string& pattern) {
  const bool prefix = !pattern.empty() && pattern.back() == '*';
  const std::string stem = prefix ? pattern.substr(0, pattern.size() - 1) : pattern;
  return prefix ? name.compare(0, stem.size(), stem) == 0 : name == stem;
}

std::set<std::string> matchingJoints(const RobotModel& model, const std::vector<std::string>& patterns) {
  std::set<std::string> matched;
  for (const auto& pattern : patterns) {
    bool any = false;
    for (const auto& j : model.joints) {
      if (jointNameMatches(j.name, pattern)) {
        matched.insert(j.name);
        any = true;
      }
    }
    if (!any) throw std::invalid_argument("'" + pattern + "' matches no movable joint");
  }
  return matched;
}

}  // namespace ironflight::robot_model
