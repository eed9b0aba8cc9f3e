#include "ironflight/safety/safety_rules.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace ironflight::safety {

const char* toString(Action a) {
  switch (a) {
    case Action::None: return "none";
    case Action::Warn: return "warn";
    case Action::Hold: return "hold";
    case Action::Land: return "land";
    case Action::JetsShutdown: return "jets_shutdown";
  }
  return "?";
}

Action parseAction(const std::string& name) {
  for (Action a : {Action::None, Action::Warn, Action::Hold, Action::Land, Action::JetsShutdown})
    if (name == toString(a)) return a;
  throw std::invalid_argument("unknown safety action '" + name +
                              "' (expected none, warn, hold, land or jets_shutdown)");
}

const char* toString(EvaluationStatus s) {
  switch (s) {
    case EvaluationStatus::Ok: return "ok";
    case EvaluationStatus::NotInitialized: return "not initialized";
  }
  return "?";
}

const char* toString(RecordKind k) {
  switch (k) {
    case RecordKind::Fired: return "fired";
    case RecordKind::Cleared: return "cleared";
    case RecordKind::Reset: return "reset";
  }
  return "?";
}

// --- Snapshot setters --------------------------------------------------------

void SafetySnapshot::setImu(const Eigen::Quaterniond& attitude, const Eigen::Vector3d& angular_rate, double stamp) {
  imu = {attitude, angular_rate, stamp};
}
void SafetySnapshot::setEstimate(const Eigen::Vector3d& position, const Eigen::Quaterniond& attitude,
                                 const Eigen::Vector3d& linear_velocity, bool healthy, double stamp) {
  const bool degraded = estimate.degraded;  // set by setEstimatorHealth, from another topic
  estimate = {position, attitude, linear_velocity, healthy, degraded, stamp};
}
void SafetySnapshot::setEstimatorHealth(bool healthy, bool degraded) {
  estimate.healthy = healthy;
  estimate.degraded = healthy && degraded;
}
void SafetySnapshot::setReference(const Eigen::Vector3d& position, const Eigen::Quaterniond& attitude, double stamp) {
  reference = {position, attitude, stamp};
}
void SafetySnapshot::setJetTelemetry(std::size_t jet, double commanded_throttle, double krpm, TurbineState state,
                                     double stamp) {
  JetInput& j = jets.at(jet);
  j.commanded_throttle = commanded_throttle;
  j.krpm = krpm;
  j.state = state;
  j.telemetry_stamp = stamp;
}
void SafetySnapshot::setThrustEstimate(std::size_t jet, double thrust, double variance, double efficiency,
                                       double stamp) {
  JetInput& j = jets.at(jet);
  j.thrust_estimate = thrust;
  j.thrust_variance = variance;
  j.thrust_efficiency = efficiency;
  j.estimate_stamp = stamp;
}
void SafetySnapshot::setJetCommand(std::size_t jet, bool stop_commanded, double stamp) {
  JetInput& j = jets.at(jet);
  j.stop_commanded = stop_commanded;
  j.command_stamp = stamp;
}
void SafetySnapshot::setRopeTension(double tension, double stamp) {
  rope_tension = tension;
  rope_tension_stamp = stamp;
}
void SafetySnapshot::setNodeState(const std::string& name, NodeLifecycleState state) { nodes[name].state = state; }
void SafetySnapshot::setNodeHeartbeat(const std::string& name, double stamp) { nodes[name].last_heartbeat = stamp; }
void SafetySnapshot::setOperatorHeartbeat(double stamp) { operator_heartbeat = stamp; }
void SafetySnapshot::setControllerTiming(double deadline_miss_ratio, double stamp) {
  controller.deadline_miss_ratio = deadline_miss_ratio;
  controller.stamp = stamp;
}
void SafetySnapshot::setEmergencyStop(bool pressed, double stamp) {
  emergency_stop = pressed;
  emergency_stop_stamp = stamp;
}

// --- Geometry ------------------------------------------------------------------

double geodesicAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  // q and -q are the same rotation: |<a, b>| picks the short way round.
  const double dot = std::abs(a.normalized().dot(b.normalized()));
  return 2.0 * std::acos(std::min(1.0, dot));
}

double tiltAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  // World z (gravity direction) seen in each body frame: invariant to yaw.
  const Eigen::Vector3d za = a.normalized().conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d zb = b.normalized().conjugate() * Eigen::Vector3d::UnitZ();
  return std::atan2(za.cross(zb).norm(), za.dot(zb));
}

// --- Parameters ------------------------------------------------------------------

namespace {

void validateRule(const ThresholdRuleParameters& r, const std::string& name) {
  auto fail = [&](const std::string& field, const std::string& why) {
    throw std::invalid_argument("safety parameters: field '" + name + "." + field + "' " + why);
  };
  if (!std::isfinite(r.threshold)) fail("threshold", "must be finite");
  if (!std::isfinite(r.clear_threshold) || r.clear_threshold > r.threshold)
    fail("clear_threshold", "must be finite and <= threshold");
  if (!std::isfinite(r.debounce) || r.debounce < 0.0) fail("debounce", "must be finite and >= 0");
  if (std::isnan(r.hard_limit) || r.hard_limit < r.threshold) fail("hard_limit", "must be >= threshold (+inf: none)");
  if (r.action > Action::JetsShutdown) fail("action", "is not a known action");
}

void validateRule(const EventRuleParameters& r, const std::string& name) {
  if (!std::isfinite(r.debounce) || r.debounce < 0.0)
    throw std::invalid_argument("safety parameters: field '" + name + ".debounce' must be finite and >= 0");
  if (r.action > Action::JetsShutdown)
    throw std::invalid_argument("safety parameters: field '" + name + ".action' is not a known action");
}

// The orientation error's stages, in rule order: rules on one measurement.
constexpr std::size_t kOrientationStages = 4;
std::array<std::pair<const ThresholdRuleParameters*, const char*>, kOrientationStages> orientationStages(
    const SafetyParameters& p) {
  return {{{&p.orientation_error_warn, "orientation_error_warn"},
           {&p.orientation_error, "orientation_error"},
           {&p.orientation_error_growing, "orientation_error_growing"},
           {&p.orientation_error_persistent, "orientation_error_persistent"}}};
}

}  // namespace

void validate(const SafetyParameters& p, bool check_jet_model) {
  auto fail = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument("safety parameters: field '" + field + "' " + why);
  };
  for (const auto& [rule, name] : orientationStages(p)) {
    validateRule(*rule, name);
    if (rule->threshold <= 0.0 || rule->threshold > M_PI)
      fail(std::string(name) + ".threshold", "must be in (0, pi] rad");
  }
  if (!p.crane_axis_xy.allFinite()) fail("crane_axis_xy", "must be finite");
  validateRule(p.altitude_ceiling, "altitude_ceiling");
  validateRule(p.crane_distance, "crane_distance");
  if (p.crane_distance.threshold <= 0.0) fail("crane_distance.threshold", "must be > 0");
  validateRule(p.rope_tension, "rope_tension");
  if (p.rope_tension.threshold <= 0.0) fail("rope_tension.threshold", "must be > 0");
  validateRule(p.estimator_stale, "estimator_stale");
  if (p.estimator_stale.threshold <= 0.0) fail("estimator_stale.threshold", "must be > 0 s");
  validateRule(p.estimator_unhealthy, "estimator_unhealthy");
  if (!std::isfinite(p.estimator_degraded_timeout) || p.estimator_degraded_timeout < 0.0)
    fail("estimator_degraded_timeout", "must be finite and >= 0 s");
  validateRule(p.imu_estimate_disagreement, "imu_estimate_disagreement");
  if (p.imu_estimate_disagreement.threshold <= 0.0 || p.imu_estimate_disagreement.threshold > M_PI)
    fail("imu_estimate_disagreement.threshold", "must be in (0, pi] rad");
  if (!p.imu_to_base.coeffs().allFinite() || std::abs(p.imu_to_base.norm() - 1.0) > 1e-6)
    fail("imu_to_base", "must be a unit quaternion");
  validateRule(p.thrust_mismatch, "thrust_mismatch");
  validateRule(p.jet_fault, "jet_fault");
  if (p.thrust_mismatch.threshold <= 0.0 || p.thrust_mismatch.threshold > 1.0)
    fail("thrust_mismatch.threshold", "must be in (0, 1] (relative thrust deficit)");
  if (!std::isfinite(p.thrust_mismatch_sigma) || p.thrust_mismatch_sigma < 0.0)
    fail("thrust_mismatch_sigma", "must be finite and >= 0");
  if (!std::isfinite(p.thrust_settle_time) || p.thrust_settle_time < 0.0)
    fail("thrust_settle_time", "must be finite and >= 0");
  validateRule(p.thrust_efficiency_loss, "thrust_efficiency_loss");
  if (p.thrust_efficiency_loss.threshold <= 0.0 || p.thrust_efficiency_loss.threshold >= 1.0)
    fail("thrust_efficiency_loss.threshold", "must be in (0, 1) (efficiency loss 1 - e)");
  if (!std::isfinite(p.thrust_efficiency_min_thrust) || p.thrust_efficiency_min_thrust < 0.0)
    fail("thrust_efficiency_min_thrust", "must be finite and >= 0 N");
  if (check_jet_model && p.thrust_mismatch.enabled) {
    try {
      jet_model::validate(p.jet_model);
    } catch (const std::invalid_argument& e) {
      fail("jet_model", std::string("is invalid (needed by thrust_mismatch): ") + e.what());
    }
  }
  for (std::size_t i = 0; i < p.critical_nodes.size(); ++i) {
    const std::string& n = p.critical_nodes[i];
    if (n.empty()) fail("critical_nodes[" + std::to_string(i) + "]", "is empty");
    if (std::find(p.critical_nodes.begin(), p.critical_nodes.begin() + i, n) != p.critical_nodes.begin() + i)
      fail("critical_nodes[" + std::to_string(i) + "]", "'" + n + "' is listed twice");
  }
  validateRule(p.node_inactive, "node_inactive");
  validateRule(p.node_heartbeat, "node_heartbeat");
  if (p.node_heartbeat.threshold <= 0.0) fail("node_heartbeat.threshold", "must be > 0 s");
  validateRule(p.operator_heartbeat, "operator_heartbeat");
  if (p.operator_heartbeat.threshold <= 0.0) fail("operator_heartbeat.threshold", "must be > 0 s");
  for (std::size_t i = 0; i < p.operator_nodes.size(); ++i)
    if (p.operator_nodes[i].empty()) fail("operator_nodes[" + std::to_string(i) + "]", "is empty");
  validateRule(p.controller_deadline, "controller_deadline");
  if (p.controller_deadline.threshold <= 0.0 || p.controller_deadline.threshold > 1.0)
    fail("controller_deadline.threshold", "must be a ratio in (0, 1]");
  validateRule(p.non_finite_input, "non_finite_input");
  validateRule(p.emergency_stop, "emergency_stop");
  if (p.log_capacity == 0) fail("log_capacity", "must be > 0");
}

// --- Monitor -------------------------------------------------------------------

void SafetyMonitor::addRule(const std::string& name, const ThresholdRuleParameters& p) {
  RuleStatus r;
  r.name = name;
  r.threshold = p.threshold;
  r.clear_threshold = p.clear_threshold;
  r.debounce = p.debounce;
  r.hard_limit = p.hard_limit;
  r.action = p.action;
  rules_.push_back(r);
  enabled_.push_back(p.enabled);
}

void SafetyMonitor::addRule(const std::string& name, const EventRuleParameters& p) {
  addRule(name, ThresholdRuleParameters{p.enabled, 0.5, 0.5, p.debounce, p.action});
}

void SafetyMonitor::initialize(const SafetyParameters& parameters) {
  validate(parameters);
  p_ = parameters;
  rules_.clear();
  enabled_.clear();
  // Order matters only for ties in the decision's `rule` and for evaluate().
  addRule("emergency_stop", p_.emergency_stop);
  addRule("non_finite_input", p_.non_finite_input);
  for (const auto& [rule, name] : orientationStages(p_)) addRule(name, *rule);
  addRule("altitude_ceiling", p_.altitude_ceiling);
  addRule("crane_distance", p_.crane_distance);
  addRule("rope_tension", p_.rope_tension);
  addRule("estimator_stale", p_.estimator_stale);
  addRule("estimator_unhealthy", p_.estimator_unhealthy);
  addRule("imu_estimate_disagreement", p_.imu_estimate_disagreement);
  for (std::size_t i = 0; i < kJetCount; ++i) addRule("thrust_mismatch[" + std::to_string(i) + "]", p_.thrust_mismatch);
  for (std::size_t i = 0; i < kJetCount; ++i)
    addRule("thrust_efficiency_loss[" + std::to_string(i) + "]", p_.thrust_efficiency_loss);
  for (std::size_t i = 0; i < kJetCount; ++i) addRule("jet_fault[" + std::to_string(i) + "]", p_.jet_fault);
  for (const auto& n : p_.critical_nodes) addRule("node_inactive[" + n + "]", p_.node_inactive);
  for (const auto& n : p_.critical_nodes) addRule("node_heartbeat[" + n + "]", p_.node_heartbeat);
  addRule("controller_deadline", p_.controller_deadline);
  addRule("operator_heartbeat", p_.operator_heartbeat);
  condition_since_.assign(rules_.size(), 0.0);
  for (auto& w : command_window_) w.clear();
  degraded_since_ = kNever;
  stopped_by_jet_control_.fill(false);
  lit_without_stop_.fill(false);
  decision_ = {};
  log_.clear();
  seen_active_.clear();
  pending_.clear();
  started_ = false;
  initialized_ = true;
}

const RuleStatus* SafetyMonitor::rule(const std::string& name) const {
  for (const auto& r : rules_)
    if (r.name == name) return &r;
  return nullptr;
}

std::vector<SafetyRecord> SafetyMonitor::takeRecords() {
  std::vector<SafetyRecord> out;
  out.swap(pending_);
  return out;
}

Action SafetyMonitor::currentAction() const {
  Action a = Action::None;
  for (const auto& r : rules_)
    if (r.fired) a = maxAction(a, r.action);
  return a;
}

void SafetyMonitor::record(double now, RecordKind kind, const RuleStatus& rule, double threshold,
                           const std::string& detail) {
  // Keep the decision current so the record carries the decision it caused.
  const Action before = decision_.action;
  decision_.action = currentAction();
  decision_.rule.clear();
  decision_.fired_rules.clear();
  for (const auto& r : rules_) {
    if (!r.fired) continue;
    decision_.fired_rules.push_back(r.name);
    if (decision_.rule.empty() && r.action == decision_.action) decision_.rule = r.name;
  }
  if (decision_.action != before) decision_.since = now;
  SafetyRecord rec{now, kind, rule.name, rule.measured, threshold, rule.action, decision_.action, detail};
  log_.push_back(rec);
  while (log_.size() > p_.log_capacity) log_.pop_front();
  pending_.push_back(std::move(rec));
  if (pending_.size() > p_.log_capacity) pending_.erase(pending_.begin());
}

void SafetyMonitor::update(std::size_t index, const Measurement& m, double now) {
  RuleStatus& r = rules_[index];
  if (!enabled_[index]) return;
  r.available = m.available;
  if (!m.available) {
    // No data: nothing pending. A fired rule keeps its state (latched, or a
    // warning that cannot be shown to have cleared).
    r.condition = false;
    return;
  }
  r.measured = m.value;
  if (m.value > r.peak) {
    r.peak = m.value;
    r.peak_time = now;
  }
  if (!r.condition) {
    if (m.value > r.threshold) {
      r.condition = true;
      condition_since_[index] = now;
    }
  } else if (m.value < r.clear_threshold) {
    r.condition = false;
  }
  if (r.condition && !r.fired && m.value > r.hard_limit) {
    // Beyond the hard limit: no debounce (a bouncing value may never hold above the threshold that long).
    r.fired = true;
    record(now, RecordKind::Fired, r, r.hard_limit,
           m.detail.empty() ? std::string("above hard_limit: no debounce") : m.detail + "; above hard_limit");
  } else if (r.condition && !r.fired && now - condition_since_[index] >= r.debounce) {
    r.fired = true;
    record(now, RecordKind::Fired, r, r.threshold, m.detail);
  } else if (!r.condition && r.fired && !isLatched(r.action)) {
    r.fired = false;
    record(now, RecordKind::Cleared, r, r.clear_threshold, m.detail);
  }
}

namespace {

// Collects the names of non-finite fields of the received inputs.
struct FiniteChecker {
  std::vector<std::string> bad;
  void check(double v, const std::string& name) {
    if (!std::isfinite(v)) bad.push_back(name);
  }
  template <typename Derived>
  void check(const Eigen::MatrixBase<Derived>& v, const std::string& name) {
    if (!v.allFinite()) bad.push_back(name);
  }
  void check(const Eigen::Quaterniond& q, const std::string& name) {
    if (!q.coeffs().allFinite()) bad.push_back(name);
    else if (q.norm() < 1e-6) bad.push_back(name + " (zero quaternion)");
  }
  // kNever means not received; NaN or +inf stamps are themselves bad.
  bool received(double stamp, const std::string& name) {
    if (stamp == kNever) return false;
    check(stamp, name);
    return true;
  }
};

}  // namespace

// A yes/no rule's measurement: 1 or 0 against 0.5.
SafetyMonitor::Measurement SafetyMonitor::flag(bool b, std::string detail) {
  return Measurement{true, b ? 1.0 : 0.0, std::move(detail)};
}

SafetyMonitor::Measurement SafetyMonitor::value(bool available, double v, std::string detail) {
  return Measurement{available, v, std::move(detail)};
}

double SafetyMonitor::since(double stamp, double now) const {
  return stamp == kNever ? now - start_time_ : now - stamp;
}

const SafetyDecision& SafetyMonitor::evaluate(const SafetySnapshot& s, double now) {
  if (!initialized_) {
    decision_.status = EvaluationStatus::NotInitialized;
    decision_.status_message = "SafetyMonitor::evaluate called before initialize()";
    return decision_;
  }
  decision_.status = EvaluationStatus::Ok;
  decision_.status_message.clear();
  const bool now_finite = std::isfinite(now);
  if (now_finite && !started_) {
    started_ = true;
    start_time_ = now;
  }
  const InputCheck inputs = checkInputs(s, now_finite);
  if (!now_finite) {
    fireNonFiniteTime(inputs.bad.size(), now);
    return decision_;
  }
  // Order as in initialize().
  std::size_t index = 0;
  evaluateOperatorAndInputRules(s, inputs, index, now);
  evaluateFlightRules(s, inputs, index, now);
  evaluateJetRules(s, inputs, index, now);
  evaluateNodeRules(s, inputs, index, now);
  return decision_;
}

// Non-finite inputs. An input with a bad field is also unusable for the
// other rules (they see it as unavailable rather than as a huge error).
SafetyMonitor::InputCheck SafetyMonitor::checkInputs(const SafetySnapshot& s, bool now_finite) const {
  FiniteChecker fc;
  InputCheck c;
  if (!now_finite) fc.bad.push_back("now");
  auto usable = [&](std::size_t bad_before, double stamp) { return stamp != kNever && fc.bad.size() == bad_before; };
  std::size_t mark = fc.bad.size();
  if (fc.received(s.imu.stamp, "imu.stamp")) {
    fc.check(s.imu.attitude, "imu.attitude");
    fc.check(s.imu.angular_rate, "imu.angular_rate");
  }
  c.imu = usable(mark, s.imu.stamp);
  mark = fc.bad.size();
  if (fc.received(s.estimate.stamp, "estimate.stamp")) {
    fc.check(s.estimate.position, "estimate.position");
    fc.check(s.estimate.attitude, "estimate.attitude");
    fc.check(s.estimate.linear_velocity, "estimate.linear_velocity");
  }
  c.estimate = usable(mark, s.estimate.stamp);
  mark = fc.bad.size();
  if (fc.received(s.reference.stamp, "reference.stamp")) {
    fc.check(s.reference.position, "reference.position");
    fc.check(s.reference.attitude, "reference.attitude");
  }
  c.reference = usable(mark, s.reference.stamp);
  for (std::size_t i = 0; i < kJetCount; ++i) {
    const JetInput& j = s.jets[i];
    const std::string prefix = "jets[" + std::to_string(i) + "].";
    mark = fc.bad.size();
    if (fc.received(j.telemetry_stamp, prefix + "telemetry_stamp")) {
      fc.check(j.commanded_throttle, prefix + "commanded_throttle");
      fc.check(j.krpm, prefix + "krpm");
    }
    if (fc.received(j.estimate_stamp, prefix + "estimate_stamp")) {
      fc.check(j.thrust_estimate, prefix + "thrust_estimate");
      fc.check(j.thrust_variance, prefix + "thrust_variance");
      fc.check(j.thrust_efficiency, prefix + "thrust_efficiency");
    }
    fc.received(j.command_stamp, prefix + "command_stamp");
    c.jets[i] = fc.bad.size() == mark && j.telemetry_stamp != kNever && j.estimate_stamp != kNever;
  }
  mark = fc.bad.size();
  if (fc.received(s.rope_tension_stamp, "rope_tension_stamp")) fc.check(s.rope_tension, "rope_tension");
  c.rope = usable(mark, s.rope_tension_stamp);
  for (const auto& [name, node] : s.nodes) fc.received(node.last_heartbeat, "nodes[" + name + "].last_heartbeat");
  fc.received(s.emergency_stop_stamp, "emergency_stop_stamp");
  fc.received(s.operator_heartbeat, "operator_heartbeat");
  mark = fc.bad.size();
  if (fc.received(s.controller.stamp, "controller.stamp"))
    fc.check(s.controller.deadline_miss_ratio, "controller.deadline_miss_ratio");
  c.controller = usable(mark, s.controller.stamp);
  c.bad = std::move(fc.bad);
  return c;
}

// Without a clock nothing can be debounced: fire the non-finite rule at once.
void SafetyMonitor::fireNonFiniteTime(std::size_t bad_count, double now) {
  const std::size_t nan_rule = 1;
  RuleStatus& r = rules_[nan_rule];
  if (!enabled_[nan_rule]) return;
  r.available = true;
  r.condition = true;
  r.measured = static_cast<double>(bad_count);
  if (!r.fired) {
    r.fired = true;
    record(now, RecordKind::Fired, r, r.threshold, "now");
  }
}

// emergency_stop, non_finite_input.
void SafetyMonitor::evaluateOperatorAndInputRules(const SafetySnapshot& s, const InputCheck& inputs, std::size_t& index,
                                                  double now) {
  update(index++, flag(s.emergency_stop, "operator emergency stop"), now);
  std::string detail;
  for (const auto& b : inputs.bad) detail += (detail.empty() ? "" : ", ") + b;
  update(index++, value(true, static_cast<double>(inputs.bad.size()), detail), now);
}

// The orientation stages, the tether envelope, the estimator, the IMU against the estimate.
void SafetyMonitor::evaluateFlightRules(const SafetySnapshot& s, const InputCheck& inputs, std::size_t& index,
                                        double now) {
  {
    // One measurement for every stage (orientationStages).
    const Measurement attitude =
        value(inputs.estimate && inputs.reference, geodesicAngle(s.reference.attitude, s.estimate.attitude));
    for (std::size_t stage = 0; stage < kOrientationStages; ++stage) update(index++, attitude, now);
  }
  update(index++, value(inputs.estimate, s.estimate.position.z()), now);
  update(index++, value(inputs.estimate, (s.estimate.position.head<2>() - p_.crane_axis_xy).norm()), now);
  update(index++, value(inputs.rope, s.rope_tension), now);
  update(index++,
         value(true, since(s.estimate.stamp, now), s.estimate.stamp == kNever ? "no estimate received yet" : ""), now);
  update(index++, estimatorHealth(s.estimate, inputs.estimate, now), now);
  {
    const bool available = inputs.estimate && inputs.imu;
    const Eigen::Quaterniond imu_base = s.imu.attitude.normalized() * p_.imu_to_base;
    const double angle = p_.imu_disagreement_tilt_only ? tiltAngle(imu_base, s.estimate.attitude)
                                                       : geodesicAngle(imu_base, s.estimate.attitude);
    update(index++, value(available, angle), now);
  }
}

// Unhealthy, or degraded (no position aiding) for longer than the timeout.
SafetyMonitor::Measurement SafetyMonitor::estimatorHealth(const BaseEstimateInput& e, bool estimate_ok, double now) {
  const bool degraded = estimate_ok && e.healthy && e.degraded;
  if (!degraded) degraded_since_ = kNever;
  else if (degraded_since_ == kNever) degraded_since_ = now;
  const double degraded_for = degraded ? now - degraded_since_ : 0.0;
  const bool too_long = degraded && degraded_for > p_.estimator_degraded_timeout;
  std::string detail;
  if (!e.healthy) detail = "estimator reports unhealthy";
  else if (too_long)
    detail = "estimator degraded (no position aiding) for " + std::to_string(degraded_for) +
             " s > estimator_degraded_timeout " + std::to_string(p_.estimator_degraded_timeout) + " s";
  return value(estimate_ok, (!e.healthy || too_long) ? 1.0 : 0.0, detail);
}

// thrust_mismatch, thrust_efficiency_loss and jet_fault, per jet.
void SafetyMonitor::evaluateJetRules(const SafetySnapshot& s, const InputCheck& inputs, std::size_t& index,
                                     double now) {
  for (std::size_t i = 0; i < kJetCount; ++i) update(index++, thrustDeficit(i, s.jets[i], inputs.jets[i], now), now);
  for (std::size_t i = 0; i < kJetCount; ++i) {
    const JetInput& j = s.jets[i];
    const bool available = isLit(j.state) && inputs.jets[i] && j.thrust_estimate >= p_.thrust_efficiency_min_thrust;
    update(index++,
           value(available, 1.0 - j.thrust_efficiency,
                 available ? "efficiency " + std::to_string(j.thrust_efficiency) + " at " +
                                 std::to_string(j.thrust_estimate) + " N"
                           : std::string()),
           now);
  }
  // After the rules above: a jet fault reads the decision they made in this evaluation.
  for (std::size_t i = 0; i < kJetCount; ++i) update(index++, jetFault(i, s.jets[i]), now);
}

// Relative thrust deficit of a lit jet against the steady state of its settled command.
SafetyMonitor::Measurement SafetyMonitor::thrustDeficit(std::size_t i, const JetInput& j, bool jet_ok, double now) {
  const bool available = p_.thrust_mismatch.enabled && isLit(j.state) && jet_ok;
  auto& window = command_window_[i];
  if (!available) {
    window.clear();
    return value(false, 0.0, "");
  }
  while (!window.empty() && window.back().second >= j.commanded_throttle) window.pop_back();
  window.emplace_back(now, j.commanded_throttle);
  while (window.front().first < now - p_.thrust_settle_time) window.pop_front();
  const double settled_command = window.front().second;
  const double expected = jet_model::steadyStateThrust(p_.jet_model, settled_command);
  const double optimistic = j.thrust_estimate + p_.thrust_mismatch_sigma * std::sqrt(std::max(0.0, j.thrust_variance));
  const double deficit = std::max(0.0, (expected - optimistic) / expected);
  return value(true, deficit,
               "expected " + std::to_string(expected) + " N for " + std::to_string(settled_command) + " %, estimated " +
                   std::to_string(j.thrust_estimate) + " N");
}

SafetyMonitor::Measurement SafetyMonitor::jetFault(std::size_t i, const JetInput& j) {
  // Jet control stopping a lit turbine that the supervisor did not shut down
  // is jet control's own fault verdict (e.g. a stuck throttle): the robot has
  // lost a jet. "Lit" is the ECU's state at the last evaluation before the
  // stop command (the ECU may report STOPPING by the first evaluation that
  // sees the command); a stop under the supervisor's own jets_shutdown, or
  // one still going on after an operator reset, is not jet control's.
  const bool lit = isLit(j.state);
  const bool stop = j.command_stamp != kNever && j.stop_commanded;
  if (!stop) {
    stopped_by_jet_control_[i] = false;
    lit_without_stop_[i] = lit;
  } else if (decision_.action >= Action::JetsShutdown) {
    lit_without_stop_[i] = false;
  } else if (lit_without_stop_[i] || lit) {
    stopped_by_jet_control_[i] = true;
  }
  const bool ecu_fault = j.state == TurbineState::Fault;
  return value(j.telemetry_stamp != kNever || j.command_stamp != kNever,
               ecu_fault || stopped_by_jet_control_[i] ? 1.0 : 0.0,
               ecu_fault ? "turbine reports fault"
                         : "jet control stopped the lit turbine (its fault) without a supervisor shutdown");
}

// node_inactive and node_heartbeat per critical node, controller_deadline, operator_heartbeat.
void SafetyMonitor::evaluateNodeRules(const SafetySnapshot& s, const InputCheck& inputs, std::size_t& index,
                                      double now) {
  for (const auto& n : p_.critical_nodes) {
    // "Leaving the active state": a node not yet activated (the flight
    // controller before take-off) is not a fault; one that was active since
    // initialize() and is not any more is. The heartbeat rule covers a
    // node that never showed up.
    const auto it = s.nodes.find(n);
    const NodeLifecycleState state = it == s.nodes.end() ? NodeLifecycleState::Unknown : it->second.state;
    if (state == NodeLifecycleState::Active) seen_active_.insert(n);
    update(index++,
           flag(seen_active_.count(n) && state != NodeLifecycleState::Active,
                "left the active state: state " + std::to_string(static_cast<int>(state))),
           now);
  }
  for (const auto& n : p_.critical_nodes) {
    const auto it = s.nodes.find(n);
    const double heartbeat = it == s.nodes.end() ? kNever : it->second.last_heartbeat;
    update(index++, value(true, since(heartbeat, now), heartbeat == kNever ? "no heartbeat received yet" : ""), now);
  }
  update(index++,
         value(inputs.controller, s.controller.deadline_miss_ratio,
               "flight controller late on " + std::to_string(100.0 * s.controller.deadline_miss_ratio) +
                   " % of its cycles over the last second"),
         now);
  update(index++,
         value(s.operator_heartbeat != kNever, since(s.operator_heartbeat, now),
               "no operator heartbeat (the link to the control room)"),
         now);
}

void SafetyMonitor::reset(double now) {
  if (!initialized_) throw std::logic_error("SafetyMonitor::reset called before initialize()");
  const Action before = decision_.action;
  for (auto& r : rules_) {
    r.fired = false;
    r.condition = false;
  }
  stopped_by_jet_control_.fill(false);
  lit_without_stop_.fill(false);
  RuleStatus reset_rule;
  reset_rule.name = "operator_reset";
  reset_rule.action = before;
  record(now, RecordKind::Reset, reset_rule, 0.0, std::string("was ") + toString(before));
}

}  // namespace ironflight::safety
