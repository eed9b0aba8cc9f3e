// YAML reader for JetControlParameters: every key optional, unknown keys
// refused so that a misspelt limit cannot silently keep its default.
#include "ironflight/jet_control/jet_control.hpp"

#include <yaml-cpp/yaml.h>

#include <stdexcept>
#include <utility>

namespace ironflight::jet_control {

JetControlParameters loadJetControlParameters(const std::string& file, const jet_model::JetModelParameters& turbine) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(file + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  JetControlParameters p;
  p.turbine = turbine;
  if (!root || root.IsNull()) {
    validate(p);
    return p;
  }
  auto fail = [&](const YAML::Node& at, const std::string& field, const std::string& why) {
    throw std::runtime_error(file + ":" + std::to_string(at.Mark().line + 1) + ": field '" + field + "' " + why);
  };
  if (!root.IsMap()) fail(root, "<root>", "must be a map");
  std::pair<const char*, double*> numbers[] = {
      {"period", &p.period},
      {"idle_throttle", &p.idle_throttle},
      {"throttle_max", &p.throttle_max},
      {"slew_rate_up", &p.slew_rate_up},
      {"slew_rate_down", &p.slew_rate_down},
      {"idle_band", &p.idle_band},
      {"start_timeout", &p.start_timeout},
      {"start_rpm_check_time", &p.start_rpm_check_time},
      {"start_rpm_min_krpm", &p.start_rpm_min_krpm},
      {"idle_reached_krpm", &p.idle_reached_krpm},
      {"flameout_krpm", &p.flameout_krpm},
      {"off_krpm", &p.off_krpm},
      {"telemetry_timeout", &p.telemetry_timeout},
      {"heartbeat_timeout", &p.heartbeat_timeout},
      {"setpoint_hold_after", &p.setpoint_hold_after},
      {"setpoint_ramp_after", &p.setpoint_ramp_after},
      {"stale_ramp_rate", &p.stale_ramp_rate},
      {"throttle_feedback_tolerance", &p.throttle_feedback_tolerance},
      {"throttle_feedback_delay", &p.throttle_feedback_delay},
      {"throttle_feedback_debounce", &p.throttle_feedback_debounce},
      {"throttle_frozen_window", &p.throttle_frozen_window},
      {"throttle_frozen_command_span", &p.throttle_frozen_command_span},
      {"throttle_echo_resolution", &p.throttle_echo_resolution},
  };
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    bool known = false;
    for (auto& [name, target] : numbers) {
      if (key != name) continue;
      known = true;
      try {
        *target = kv.second.as<double>();
      } catch (const YAML::Exception&) {
        fail(kv.second, key, "must be a number");
      }
    }
    if (key == "event_log_capacity") {
      known = true;
      try {
        p.event_log_capacity = kv.second.as<std::size_t>();
      } catch (const YAML::Exception&) {
        fail(kv.second, key, "must be a positive integer");
      }
    }
    if (!known) fail(kv.first, key, "is not a known jet_control parameter");
  }
  try {
    validate(p);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
  return p;
}

}  // namespace ironflight::jet_control
