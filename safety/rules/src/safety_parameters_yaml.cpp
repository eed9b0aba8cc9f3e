// YAML reader for SafetyParameters: every key optional, unknown keys refused
// (a misspelt rule name must not silently leave a default in place).
#include "ironflight/safety/safety_rules.hpp"

#include "ironflight/config/yaml_reader.hpp"

#include <set>
#include <stdexcept>

namespace ironflight::safety {

namespace {

// The project's reader plus the two shapes of a rule.
struct Reader : config::YamlReader<> {
  void readAction(const YAML::Node& parent, const std::string& field, Action& out) const {
    const YAML::Node n = parent["action"];
    if (!n) return;
    try {
      out = parseAction(n.as<std::string>());
    } catch (const std::exception& e) {
      fail(n, "'" + field + ".action' is invalid: " + e.what());
    }
  }
  void readRule(const YAML::Node& rules, const std::string& name, ThresholdRuleParameters& r) const {
    const YAML::Node n = rules[name];
    if (!n) return;
    const std::string f = "rules." + name;
    allowOnly(n, f, {"enabled", "threshold", "clear_threshold", "debounce", "hard_limit", "action"});
    read(n, "enabled", f + ".enabled", r.enabled, "true or false");
    read(n, "threshold", f + ".threshold", r.threshold, "a number");
    read(n, "clear_threshold", f + ".clear_threshold", r.clear_threshold, "a number");
    read(n, "debounce", f + ".debounce", r.debounce, "a number [s]");
    read(n, "hard_limit", f + ".hard_limit", r.hard_limit, "a number (.inf: none)");
    readAction(n, f, r.action);
  }
  void readRule(const YAML::Node& rules, const std::string& name, EventRuleParameters& r) const {
    const YAML::Node n = rules[name];
    if (!n) return;
    const std::string f = "rules." + name;
    allowOnly(n, f, {"enabled", "debounce", "action"});
    read(n, "enabled", f + ".enabled", r.enabled, "true or false");
    read(n, "debounce", f + ".debounce", r.debounce, "a number [s]");
    readAction(n, f, r.action);
  }
};

}  // namespace

SafetyParameters safetyParametersFromYaml(const YAML::Node& root, const std::string& source) {
  const Reader r{{source}};
  SafetyParameters p;
  if (!root || root.IsNull()) return p;
  r.allowOnly(root, "the safety parameters",
              {"crane_axis_xy", "imu_to_base", "imu_disagreement_tilt_only", "thrust_mismatch_sigma",
               "thrust_settle_time", "thrust_efficiency_min_thrust", "estimator_degraded_timeout", "critical_nodes",
               "operator_nodes", "log_capacity", "rules"});
  if (root["crane_axis_xy"]) {
    const auto v = r.numbers(root["crane_axis_xy"], "crane_axis_xy", 2);
    p.crane_axis_xy = {v[0], v[1]};
  }
  if (root["imu_to_base"]) {
    const auto v = r.numbers(root["imu_to_base"], "imu_to_base", 4);
    p.imu_to_base = Eigen::Quaterniond(v[0], v[1], v[2], v[3]);  // w, x, y, z
  }
  r.read(root, "imu_disagreement_tilt_only", "imu_disagreement_tilt_only", p.imu_disagreement_tilt_only,
         "true or false");
  r.read(root, "thrust_mismatch_sigma", "thrust_mismatch_sigma", p.thrust_mismatch_sigma, "a number");
  r.read(root, "thrust_settle_time", "thrust_settle_time", p.thrust_settle_time, "a number [s]");
  r.read(root, "thrust_efficiency_min_thrust", "thrust_efficiency_min_thrust", p.thrust_efficiency_min_thrust,
         "a number [N]");
  r.read(root, "estimator_degraded_timeout", "estimator_degraded_timeout", p.estimator_degraded_timeout,
         "a number [s]");
  r.read(root, "critical_nodes", "critical_nodes", p.critical_nodes, "a list of node names");
  r.read(root, "operator_nodes", "operator_nodes", p.operator_nodes, "a list of node names");
  r.read(root, "log_capacity", "log_capacity", p.log_capacity, "a positive integer");
  if (const YAML::Node rules = root["rules"]) {
    r.allowOnly(
        rules, "rules",
        {"orientation_error_warn", "orientation_error", "orientation_error_growing", "orientation_error_persistent",
         "altitude_ceiling", "crane_distance", "rope_tension", "estimator_stale", "estimator_unhealthy",
         "imu_estimate_disagreement", "thrust_mismatch", "thrust_efficiency_loss", "jet_fault", "node_inactive",
         "node_heartbeat", "controller_deadline", "operator_heartbeat", "non_finite_input", "emergency_stop"});
    r.readRule(rules, "orientation_error_warn", p.orientation_error_warn);
    r.readRule(rules, "orientation_error", p.orientation_error);
    r.readRule(rules, "orientation_error_growing", p.orientation_error_growing);
    r.readRule(rules, "orientation_error_persistent", p.orientation_error_persistent);
    r.readRule(rules, "altitude_ceiling", p.altitude_ceiling);
    r.readRule(rules, "crane_distance", p.crane_distance);
    r.readRule(rules, "rope_tension", p.rope_tension);
    r.readRule(rules, "estimator_stale", p.estimator_stale);
    r.readRule(rules, "estimator_unhealthy", p.estimator_unhealthy);
    r.readRule(rules, "imu_estimate_disagreement", p.imu_estimate_disagreement);
    r.readRule(rules, "thrust_mismatch", p.thrust_mismatch);
    r.readRule(rules, "thrust_efficiency_loss", p.thrust_efficiency_loss);
    r.readRule(rules, "jet_fault", p.jet_fault);
    r.readRule(rules, "node_inactive", p.node_inactive);
    r.readRule(rules, "node_heartbeat", p.node_heartbeat);
    r.readRule(rules, "controller_deadline", p.controller_deadline);
    r.readRule(rules, "operator_heartbeat", p.operator_heartbeat);
    r.readRule(rules, "non_finite_input", p.non_finite_input);
    r.readRule(rules, "emergency_stop", p.emergency_stop);
  }
  try {
    validate(p, /*check_jet_model=*/false);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(source + ": " + e.what());
  }
  return p;
}

SafetyParameters loadSafetyParameters(const std::string& yaml_file) {
  return safetyParametersFromYaml(config::YamlReader<>{yaml_file}.load(), yaml_file);
}

}  // namespace ironflight::safety
