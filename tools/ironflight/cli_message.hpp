// Messages on the command line as ros2cli handles them: YAML values for a sample ("{data: 1.0}", topic pub and
// service call) and Python's repr of a sample (what ros2 prints after "publishing #1:" or "response:").
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include "ironflight/framework/idl_reflection.hpp"

namespace ironflight::cli {

// The VALUES argument read as YAML; throws std::runtime_error with ros2cli's words unless it is a map (or empty).
YAML::Node messageValues(const std::string& text);

// A decoded sample of `type_name` as Python's repr prints the rosidl message: "std_msgs.msg.String(data='hello')",
// numeric sequences as array('d', [...]), fixed numeric arrays as numpy's array([...]).
std::string pythonRepr(framework::IdlRegistry& reg, const std::string& type_name, const framework::DecodedValue& v);

}  // namespace ironflight::cli
