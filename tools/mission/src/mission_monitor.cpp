#include "ironflight/mission/mission_monitor.hpp"
#include "ironflight/jet_model/turbine_state.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace ironflight::mission {

namespace {
constexpr std::size_t kMaxPending = 20000;   // ~10 s of both ground-truth topics at 1 kHz
constexpr double kReferenceWindow_s = 10.0;  // references kept for interpolation
constexpr double kHoldAfterLastReference_s = 0.02;

double angleDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond rel = a.conjugate() * b;
  const double angle = 2.0 * std::atan2(rel.vec().norm(), std::abs(rel.w()));
  return angle * 180.0 / M_PI;
}
}  // namespace

std::string phaseName(std::uint8_t p) {
  static const char* names[] = {"grounded", "spool_up", "takeoff", "climb", "square",
                                "hover",    "descent",  "landing", "landed"};
  return p < 9 ? names[p] : "phase" + std::to_string(p);
}
std::string actionName(std::uint8_t a) {
  static const char* names[] = {"NONE", "WARN", "HOLD", "LAND", "JETS_SHUTDOWN"};
  return a < 5 ? names[a] : "ACTION" + std::to_string(a);
}
std::string jetStateName(std::uint8_t s) {
  static const char* names[] = {"OFF", "STARTING", "IDLE", "RUNNING", "STOPPING", "FAULT"};
  return s < 6 ? names[s] : "STATE" + std::to_string(s);
}

MissionMonitor::MissionMonitor(double airborne_margin_m) : airborne_margin_(airborne_margin_m) {}

void MissionMonitor::setTipOverThreshold(double deg) {
  std::lock_guard<std::mutex> l(mutex_);
  tip_over_deg_ = deg;
}

void MissionMonitor::setClock(double t) {
  std::lock_guard<std::mutex> l(mutex_);
  if (!first_clock_) first_clock_ = t;
  if (!clock_ || t > *clock_) clock_ = t;
}

void MissionMonitor::addReference(double t, const Eigen::Vector3d& com, const Eigen::Quaterniond& q, double alpha,
                                  std::uint8_t phase) {
  std::lock_guard<std::mutex> l(mutex_);
  if (t > scoring_end_) return;
  if (!references_.empty() && t < references_.back().t) return;  // out of order: ignore
  references_.push_back({t, com, q.normalized(), phase});
  while (references_.size() > 2 && references_.front().t < t - kReferenceWindow_s) references_.pop_front();
  phase_ = phase;
  alpha_ = alpha;
  ref_com_ = com;
  scorePendingLocked(false);
}

void MissionMonitor::addGroundTruthCom(double t, const Eigen::Vector3d& com) {
  std::lock_guard<std::mutex> l(mutex_);
  last_heard_.gt_com = std::max(last_heard_.gt_com, t);
  if (t > scoring_end_) return;
  if (!stats_.has_ground_truth) {
    stats_.has_ground_truth = true;
    stats_.initial_com_z = com.z();
    stats_.max_com_z = com.z();
  }
  stats_.max_com_z = std::max(stats_.max_com_z, com.z());
  const bool airborne = com.z() > stats_.initial_com_z + airborne_margin_;
  if (last_gt_com_t_ && t > *last_gt_com_t_ && last_airborne_ && airborne)
    stats_.time_airborne_s += t - *last_gt_com_t_;
  last_gt_com_t_ = t;
  last_airborne_ = airborne;
  gt_com_ = com;
  if (references_.empty()) return;  // not scored before the first reference
  addPendingLocked({t, true, com, Eigen::Quaterniond::Identity()});
}

void MissionMonitor::addGroundTruthBase(double t, const Eigen::Quaterniond& q) {
  std::lock_guard<std::mutex> l(mutex_);
  last_heard_.gt_base = std::max(last_heard_.gt_base, t);
  if (t > scoring_end_ || references_.empty()) return;
  addPendingLocked({t, false, Eigen::Vector3d::Zero(), q.normalized()});
}

void MissionMonitor::addGroundTruthBase(double t, const Eigen::Quaterniond& q, const Eigen::Vector3d& position) {
  {
    std::lock_guard<std::mutex> l(mutex_);
    if (t <= scoring_end_ && (gt_base_.empty() || t > gt_base_.back().t)) {
      gt_base_.push_back({t, position, q.normalized()});
      while (gt_base_.size() > 2 && gt_base_.front().t < t - kReferenceWindow_s) gt_base_.pop_front();
      scoreEstimatesLocked();
    }
  }
  addGroundTruthBase(t, q);
}

void MissionMonitor::addEstimatedBase(double t, const Eigen::Vector3d& position, const Eigen::Quaterniond& q) {
  std::lock_guard<std::mutex> l(mutex_);
  last_heard_.estimate_seen = true;
  last_heard_.estimate = std::max(last_heard_.estimate, t);
  if (t > scoring_end_) return;
  estimates_.push_back({t, position, q.normalized()});
  if (estimates_.size() > kMaxPending) estimates_.pop_front();
  scoreEstimatesLocked();
}

void MissionMonitor::scoreEstimatesLocked() {
  // Estimates before the first ground truth, or older than the kept window, are dropped.
  while (!estimates_.empty() && !gt_base_.empty() && estimates_.front().t <= gt_base_.back().t) {
    const Pose e = estimates_.front();
    estimates_.pop_front();
    if (e.t < gt_base_.front().t) continue;
    auto it = std::lower_bound(gt_base_.begin(), gt_base_.end(), e.t, [](const Pose& a, double v) { return a.t < v; });
    Pose g = *it;
    if (it->t != e.t && it != gt_base_.begin()) {
      const Pose& a = *(it - 1);
      const double w = (e.t - a.t) / (it->t - a.t);
      g = {e.t, a.p + w * (it->p - a.p), a.q.slerp(w, it->q)};
    }
    const double err = (e.p - g.p).norm();
    estimate_sq_sum_ += err * err;
    ++stats_.estimate_samples;
    stats_.estimate_position_max_error = std::max(stats_.estimate_position_max_error, err);
    stats_.estimate_orientation_max_error_deg = std::max(stats_.estimate_orientation_max_error_deg, angleDeg(g.q, e.q));
  }
}

void MissionMonitor::addPendingLocked(const Pending& p) {
  // Scored at once when the reference already covers it, else when one arrives.
  if (p.t <= references_.back().t) {
    if (auto r = referenceAtLocked(p.t)) scoreLocked(p, *r);
    return;
  }
  pending_.push_back(p);
  if (pending_.size() > kMaxPending) pending_.pop_front();
}

void MissionMonitor::setControllerStatus(double, std::uint8_t status, double) {
  std::lock_guard<std::mutex> l(mutex_);
  controller_status_ = status;
}

void MissionMonitor::endScoringAt(double t) {
  std::lock_guard<std::mutex> l(mutex_);
  scoring_end_ = t;
}

bool MissionMonitor::heardPast(double t) const {
  std::lock_guard<std::mutex> l(mutex_);
  const bool ground_truth = last_heard_.gt_com > t && last_heard_.gt_base > t;
  const bool estimate = !last_heard_.estimate_seen || last_heard_.estimate > t;
  return ground_truth && estimate;
}

void MissionMonitor::addControllerTiming(double stamp, const ControllerTiming& t) {
  std::lock_guard<std::mutex> l(mutex_);
  if (stamp > scoring_end_) return;
  auto& s = stats_;
  ++s.controller_cycles;
  s.deadline_misses = std::max(s.deadline_misses, t.deadline_misses);
  if (std::isfinite(t.cycle_lateness)) s.max_cycle_lateness_s = std::max(s.max_cycle_lateness_s, t.cycle_lateness);
  if (std::isfinite(t.command_latency)) {
    ++s.command_latency_samples;
    s.command_latency_max_s = std::max(s.command_latency_max_s, t.command_latency);
  }
  if (std::isfinite(t.command_latency_median)) s.command_latency_median_s = t.command_latency_median;
  if (std::isfinite(t.command_latency_p99)) s.command_latency_p99_s = t.command_latency_p99;
}

void MissionMonitor::setSafetyStatus(double, bool armed, std::uint8_t action, const std::vector<std::string>& rules) {
  std::lock_guard<std::mutex> l(mutex_);
  have_safety_ = true;
  armed_ = armed;
  action_ = action;
  fired_rules_ = rules;
}

void MissionMonitor::addSafetyEvent(const SafetyEventRecord& e) {
  std::lock_guard<std::mutex> l(mutex_);
  stats_.safety_events.push_back(e);
}

void MissionMonitor::setJetStates(double, const std::array<std::uint8_t, 4>& states) {
  std::lock_guard<std::mutex> l(mutex_);
  jets_ = states;
}

std::optional<double> MissionMonitor::now() const {
  std::lock_guard<std::mutex> l(mutex_);
  return clock_;
}

bool MissionMonitor::hasJetTelemetry() const {
  std::lock_guard<std::mutex> l(mutex_);
  return jets_.has_value();
}

bool MissionMonitor::holds(WaitCondition c) const {
  std::lock_guard<std::mutex> l(mutex_);
  auto allJets = [&](auto pred) { return jets_ && std::all_of(jets_->begin(), jets_->end(), pred); };
  switch (c) {
    case WaitCondition::JetsLit:
      return allJets([](std::uint8_t s) { return jet_model::isLit(jet_model::turbineStateFromTelemetry(s)); });
    case WaitCondition::JetsOff:
      return allJets([](std::uint8_t s) { return s == jet_model::toTelemetryByte(jet_model::TurbineState::Off); });
    case WaitCondition::JetsStopped:
      return allJets([](std::uint8_t s) {
        return s == jet_model::toTelemetryByte(jet_model::TurbineState::Off) ||
               s == jet_model::toTelemetryByte(jet_model::TurbineState::Fault);
      });
    case WaitCondition::Landed: return phase_ && *phase_ == codes::kPhaseLanded;
    case WaitCondition::Armed: return have_safety_ && armed_;
    case WaitCondition::Disarmed: return have_safety_ && !armed_;
    case WaitCondition::Time: return false;
  }
  return false;
}

std::optional<SafetyEventRecord> MissionMonitor::firedSince(double since_s, std::uint8_t min_action,
                                                            const std::vector<std::string>& rules,
                                                            std::vector<SafetyEventRecord>* others) const {
  std::lock_guard<std::mutex> l(mutex_);
  auto matches = [&](const std::string& rule) {
    if (rules.empty()) return true;
    for (const auto& r : rules)
      if (rule == r || (r.find('[') == std::string::npos && rule.rfind(r + "[", 0) == 0)) return true;
    return false;
  };
  if (others) others->clear();
  for (const auto& e : stats_.safety_events) {
    if (e.kind != "fired" || e.t < since_s) continue;
    if (e.action >= min_action && matches(e.rule)) return e;
    if (others) others->push_back(e);
  }
  return std::nullopt;
}

std::optional<std::string> MissionMonitor::abortReason(const std::vector<AbortCondition>& conditions) const {
  std::lock_guard<std::mutex> l(mutex_);
  auto rules = [&] {
    std::string s;
    for (const auto& r : fired_rules_) s += (s.empty() ? "" : ", ") + r;
    return s.empty() ? std::string() : " (rules: " + s + ")";
  };
  for (const auto c : conditions) {
    switch (c) {
      case AbortCondition::JetsShutdown: {
        if (have_safety_ && action_ >= codes::kActionJetsShutdown)
          return "safety action " + actionName(action_) + rules();
        // The event can arrive before the status that carries the same action:
        // report it in the same words so the reason does not depend on that race.
        for (const auto& e : stats_.safety_events)
          if (e.kind == "fired" && e.action >= codes::kActionJetsShutdown)
            return "safety action " + actionName(e.action) + " (rules: " + e.rule + ")";
        break;
      }
      case AbortCondition::Land:
        if (have_safety_ && action_ >= codes::kActionLand) return "safety action " + actionName(action_) + rules();
        break;
      case AbortCondition::ControllerFailed:
        if (controller_status_ && *controller_status_ == codes::kControllerFailed)
          return "flight controller status FAILED";
        break;
      case AbortCondition::TippedOver:
        if (ground_attitude_error_deg_ > tip_over_deg_) {
          std::ostringstream s;
          s << std::fixed << std::setprecision(1) << "tipped over: attitude error " << ground_attitude_error_deg_
            << " deg > tip_over_deg " << tip_over_deg_ << " in phase " << phaseName(ground_attitude_error_phase_)
            << " at t=" << ground_attitude_error_t_ << " s";
          return s.str();
        }
        break;
      case AbortCondition::JetFault:
        if (jets_)
          for (std::size_t i = 0; i < 4; ++i)
            if ((*jets_)[i] == jet_model::toTelemetryByte(jet_model::TurbineState::Fault))
              return "jet " + std::to_string(i) + " in FAULT";
        break;
    }
  }
  return std::nullopt;
}

std::string MissionMonitor::progressLine() const {
  std::lock_guard<std::mutex> l(mutex_);
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << "[mission] t=";
  if (clock_) s << *clock_;
  else s << "-";
  s << " s  phase " << (phase_ ? phaseName(*phase_) : "-") << std::setprecision(2) << "  alpha " << alpha_ << "  z ";
  if (gt_com_) s << gt_com_->z();
  else s << "-";
  s << " m (ref ";
  if (ref_com_) s << ref_com_->z();
  else s << "-";
  s << ")  att.err ";
  if (have_attitude_error_) s << std::setprecision(1) << last_attitude_error_deg_ << " deg";
  else s << "-";
  s << "  jets ";
  if (!jets_) {
    s << "-";
  } else if (std::all_of(jets_->begin(), jets_->end(), [&](std::uint8_t x) { return x == (*jets_)[0]; })) {
    s << jetStateName((*jets_)[0]) << " x4";
  } else {
    for (std::size_t i = 0; i < 4; ++i) s << (i ? "/" : "") << jetStateName((*jets_)[i]);
  }
  s << "  safety ";
  if (have_safety_) s << actionName(action_) << (armed_ ? " armed" : " disarmed");
  else s << "-";
  return s.str();
}

std::optional<MissionMonitor::Reference> MissionMonitor::referenceAtLocked(double t) const {
  if (references_.empty() || t < references_.front().t || t > references_.back().t) return std::nullopt;
  auto it =
      std::lower_bound(references_.begin(), references_.end(), t, [](const Reference& r, double v) { return r.t < v; });
  if (it->t == t || it == references_.begin()) return *it;
  const Reference& b = *it;
  const Reference& a = *(it - 1);
  const double w = (t - a.t) / (b.t - a.t);
  return Reference{t, a.com + w * (b.com - a.com), a.q.slerp(w, b.q), a.phase};
}

void MissionMonitor::scoreLocked(const Pending& p, const Reference& ref) {
  if (p.is_com) {
    const Eigen::Vector3d e = p.com - ref.com;
    sq_sum_ += e.cwiseProduct(e);
    stats_.com_max_error = stats_.com_max_error.cwiseMax(e.cwiseAbs());
    ++stats_.tracked_samples;
  } else {
    const double deg = angleDeg(ref.q, p.q);
    last_attitude_error_deg_ = deg;
    have_attitude_error_ = true;
    ++stats_.attitude_samples;
    if (deg > stats_.max_attitude_error_deg) {
      stats_.max_attitude_error_deg = deg;
      stats_.max_attitude_error_at_s = p.t;
    }
    const bool on_ground = ref.phase == codes::kPhaseTakeoff || ref.phase == codes::kPhaseDescent ||
                           ref.phase == codes::kPhaseLanding || ref.phase == codes::kPhaseLanded;
    if (on_ground && deg > ground_attitude_error_deg_) {
      ground_attitude_error_deg_ = deg;
      ground_attitude_error_t_ = p.t;
      ground_attitude_error_phase_ = ref.phase;
    }
  }
}

void MissionMonitor::scorePendingLocked(bool flush) {
  const double last_ref = references_.empty() ? -1e300 : references_.back().t;
  std::deque<Pending> keep;
  for (const auto& p : pending_) {
    if (p.t <= last_ref) {
      if (auto r = referenceAtLocked(p.t)) scoreLocked(p, *r);  // else: older than the kept window, dropped
    } else if (flush) {
      if (p.t <= last_ref + kHoldAfterLastReference_s) scoreLocked(p, references_.back());
    } else {
      keep.push_back(p);
    }
  }
  pending_.swap(keep);
}

FlightStatistics MissionMonitor::statistics() {
  std::lock_guard<std::mutex> l(mutex_);
  scorePendingLocked(true);
  FlightStatistics s = stats_;
  if (first_clock_) s.sim_start_s = *first_clock_;
  if (clock_) s.sim_end_s = *clock_;
  if (s.estimate_samples > 0)
    s.estimate_position_rmse = std::sqrt(estimate_sq_sum_ / static_cast<double>(s.estimate_samples));
  if (s.tracked_samples > 0) s.com_rmse = (sq_sum_ / static_cast<double>(s.tracked_samples)).cwiseSqrt();
  return s;
}

}  // namespace ironflight::mission
