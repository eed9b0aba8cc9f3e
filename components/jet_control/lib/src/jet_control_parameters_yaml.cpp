// YAML reader for JetControlParameters: every key optional, unknown keys
// refused so that a misspelt limit cannot silently keep its default.
#include "ironflight/jet_control/jet_control.hpp"

#include "ironflight/config/yaml_reader.hpp"

#include <set>
#include <stdexcept>
#include <utility>

namespace ironflight::jet_control {

JetControlParameters loadJetControlParameters(const std::string& file, const jet_model::JetModelParameters& turbine) {
  const config::YamlReader<> r{file};
  const YAML::Node root = r.load();
  JetControlParameters p;
  p.turbine = turbine;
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
  if (root && !root.IsNull()) {
    std::set<std::string> keys{"event_log_capacity"};
    for (const auto& [name, target] : numbers) keys.insert(name);
    r.allowOnly(root, "the jet_control parameters", keys);
    for (const auto& [name, target] : numbers) r.read(root, name, name, *target, "a number");
    r.read(root, "event_log_capacity", "event_log_capacity", p.event_log_capacity, "a positive integer");
  }
  try {
    validate(p);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
  return p;
}

}  // namespace ironflight::jet_control
