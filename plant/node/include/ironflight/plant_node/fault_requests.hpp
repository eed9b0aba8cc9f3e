// Fault requests of the plant node, in the three forms they arrive in, turned
// into plant::FaultRequest (taxonomy: docs/plant_node.md, docs/plant.md):
//  - a launch-config string  "target:kind:start[:duration[:magnitude]]"
//    e.g. "imu:off:0.5", "jet/2:flameout:12", "jet_0:thrust_loss:3:0:0.4";
//  - a launch-config map      {target, kind, start, duration, magnitude, scale, direction};
//  - an ironflight_msgs/FaultInjection message (topic /faults/inject, service ~/inject_fault).
// Targets: the plant's names (imu, camera, joints, ft_<jet>, rpm_<jet>, jet_<jet>,
// tether, cable_<i>, wind) or the same with '/' ("jet/2", "ft/l_arm_jet_turbine").
// Kinds: the plant's names plus the aliases bias (wrong, +magnitude),
// scale (wrong, x magnitude) and gust_x|gust_y|gust_z (gust along that world axis).
// Whether a kind applies to a target is checked by plant::Plant::injectFault.
// Errors: std::invalid_argument naming the bad field.
#pragma once

#include <ironflight_msgs/msg/FaultInjection.h>
#include <yaml-cpp/yaml.h>

#include <string>

#include "ironflight/plant/plant.hpp"

namespace ironflight::plant_node {

// Maps target/kind names and aliases; start/duration [s] must be >= 0.
plant::FaultRequest makeFaultRequest(const std::string& target, const std::string& kind, double start_time,
                                     double duration, double magnitude);

// "target:kind:start[:duration[:magnitude]]".
plant::FaultRequest faultFromSpec(const std::string& spec);

// A string (as faultFromSpec) or a map with keys target, kind, start
// (required), duration, magnitude, scale, direction ([x, y, z], gust).
plant::FaultRequest faultFromYaml(const YAML::Node& node);

// start_time and duration converted to seconds, then as makeFaultRequest; the message has no scale or direction
// (scale 1; a gust is along +x unless its kind is gust_x|gust_y|gust_z).
plant::FaultRequest faultFromMessage(const ironflight_msgs::msg::FaultInjection& message);

// "imu off at 0.5 s (permanent)", "jet_0 thrust_loss at 3 s for 2 s, magnitude 0.4": for logs and service replies.
std::string describe(const plant::FaultRequest& fault);

}  // namespace ironflight::plant_node
