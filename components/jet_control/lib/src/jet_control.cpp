#include "ironflight/jet_control/jet_control.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace ironflight::jet_control {

const char* toString(TurbineCommand c) {
  switch (c) {
    case TurbineCommand::None: return "none";
    case TurbineCommand::Start: return "start";
    case TurbineCommand::Stop: return "stop";
  }
  return "?";
}

const char* toString(StepStatus s) {
  switch (s) {
    case StepStatus::Ok: return "ok";
    case StepStatus::NotInitialized: return "not initialized";
    case StepStatus::NonFiniteTime: return "non-finite time";
  }
  return "?";
}

namespace {

std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, format, a, b, c);
  return buffer;
}

// Ages above this come from the "never received" default stamp.
constexpr double kNeverAge = 1e200;

// "0.512 s" or "never received" for messages.
std::string ageText(double age) { return age > kNeverAge ? std::string("never received") : fmt("%.3f s old", age); }

// Age of a stamp; NaN stamps count as infinitely old.
double age(double now, double stamp) {
  const double a = now - stamp;
  return std::isnan(a) ? INFINITY : a;
}

constexpr int kAll = -1;                          // the jet of controller-wide events
constexpr TurbineState kOff = TurbineState::Off;  // placeholder state of controller-wide events

}  // namespace

void validate(const JetControlParameters& p) {
  auto fail = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument("jet_control parameters: field '" + field + "' " + why);
  };
  auto positive = [&](double v, const char* field) {
    if (!std::isfinite(v) || v <= 0.0) fail(field, "must be finite and > 0");
  };
  auto non_negative = [&](double v, const char* field) {
    if (!std::isfinite(v) || v < 0.0) fail(field, "must be finite and >= 0");
  };
  positive(p.period, "period");
  non_negative(p.idle_throttle, "idle_throttle");
  if (!std::isfinite(p.throttle_max) || p.throttle_max > 100.0 || p.throttle_max <= p.idle_throttle)
    fail("throttle_max", "must be in (idle_throttle, 100]");
  positive(p.slew_rate_up, "slew_rate_up");
  positive(p.slew_rate_down, "slew_rate_down");
  non_negative(p.idle_band, "idle_band");
  positive(p.start_timeout, "start_timeout");
  positive(p.start_rpm_check_time, "start_rpm_check_time");
  if (p.start_rpm_check_time >= p.start_timeout) fail("start_rpm_check_time", "must be < start_timeout");
  positive(p.start_rpm_min_krpm, "start_rpm_min_krpm");
  positive(p.idle_reached_krpm, "idle_reached_krpm");
  positive(p.flameout_krpm, "flameout_krpm");
  positive(p.off_krpm, "off_krpm");
  if (p.flameout_krpm >= p.idle_reached_krpm) fail("flameout_krpm", "must be < idle_reached_krpm");
  if (p.off_krpm >= p.flameout_krpm) fail("off_krpm", "must be < flameout_krpm");
  if (p.start_rpm_min_krpm >= p.idle_reached_krpm) fail("start_rpm_min_krpm", "must be < idle_reached_krpm");
  positive(p.telemetry_timeout, "telemetry_timeout");
  positive(p.heartbeat_timeout, "heartbeat_timeout");
  positive(p.setpoint_hold_after, "setpoint_hold_after");
  if (!std::isfinite(p.setpoint_ramp_after) || p.setpoint_ramp_after <= p.setpoint_hold_after)
    fail("setpoint_ramp_after", "must be finite and > setpoint_hold_after");
  positive(p.stale_ramp_rate, "stale_ramp_rate");
  positive(p.throttle_feedback_tolerance, "throttle_feedback_tolerance");
  non_negative(p.throttle_feedback_delay, "throttle_feedback_delay");
  non_negative(p.throttle_feedback_debounce, "throttle_feedback_debounce");
  if (!std::isfinite(p.throttle_frozen_window) || p.throttle_frozen_window <= p.throttle_feedback_delay)
    fail("throttle_frozen_window", "must be finite and > throttle_feedback_delay");
  positive(p.throttle_frozen_command_span, "throttle_frozen_command_span");
  non_negative(p.throttle_echo_resolution, "throttle_echo_resolution");
  if (p.throttle_echo_resolution >= p.throttle_frozen_command_span)
    fail("throttle_echo_resolution", "must be < throttle_frozen_command_span");
  if (p.event_log_capacity == 0) fail("event_log_capacity", "must be > 0");
  try {
    jet_model::validate(p.turbine);
  } catch (const std::invalid_argument& e) {
    fail("turbine", std::string("is invalid: ") + e.what());
  }
}

void JetController::initialize(const JetControlParameters& parameters) {
  validate(parameters);
  p_ = parameters;
  initialized_ = true;
  has_last_time_ = false;
  last_time_ = 0.0;
  jets_ = {};
  held_setpoint_.fill(p_.idle_throttle);
  have_setpoint_ = false;
  shutdown_latched_ = false;
  dead_man_was_tripped_ = false;
  stale_logged_ = false;
  ramp_logged_ = false;
  interlock_logged_ = false;
  output_ = {};
  events_.clear();
  pending_.clear();
}

std::vector<JetControlEvent> JetController::takeEvents() {
  std::vector<JetControlEvent> out;
  out.swap(pending_);
  return out;
}

void JetController::log(double now, int jet, TurbineState from, TurbineState to, const std::string& what,
                        const std::string& reason) {
  JetControlEvent e{now, jet, from, to, what, reason};
  events_.push_back(e);
  while (events_.size() > p_.event_log_capacity) events_.pop_front();
  pending_.push_back(std::move(e));
  if (pending_.size() > p_.event_log_capacity) pending_.erase(pending_.begin());
}

void JetController::transition(std::size_t i, TurbineState to, double now, const std::string& reason) {
  Jet& jet = jets_[i];
  if (jet.state == to) return;
  log(now, static_cast<int>(i), jet.state, to, "state", reason);
  jet.state = to;
  jet.entered = now;
  jet.start_refused_logged = false;
  if (isLit(to)) {
    jet.throttle = std::max(jet.throttle, p_.idle_throttle);
  } else {
    jet.throttle = 0.0;
  }
}

const JetControlOutput& JetController::refuse(StepStatus status, const std::string& message) {
  output_.status = status;
  output_.status_message = message;
  return output_;
}

const JetControlOutput& JetController::step(const JetControlInput& in) {
  if (!initialized_) return refuse(StepStatus::NotInitialized, "JetController::step called before initialize()");
  const double now = in.now;
  if (!std::isfinite(now)) return refuse(StepStatus::NonFiniteTime, "jet_control input: field 'now' is not finite");
  output_.status = StepStatus::Ok;
  output_.status_message.clear();
  StepPlan plan;
  plan.now = now;
  const double dt = has_last_time_ ? now - last_time_ : p_.period;
  // Time went backwards: no slew this step. A late step may not turn a long
  // gap into one large throttle jump: at most two periods' worth of slew.
  plan.dt = std::clamp(dt, 0.0, 2.0 * p_.period);
  has_last_time_ = true;
  last_time_ = now;

  const SupervisorState& sup = in.supervisor;
  const bool dead_man = updateShutdownLatch(in, now);
  plan.stop_all = shutdown_latched_;
  plan.start_wanted = sup.active && sup.jets_armed && !plan.stop_all;
  plan.throttle_allowed = sup.active && sup.jets_armed && !plan.stop_all;
  plan.jets_armed = sup.jets_armed;
  const bool fresh = updateSetpoints(in, plan);

  // Interlock: nothing above idle unless the supervisor is active and armed.
  bool interlock_acting = false;
  for (std::size_t i = 0; i < kJetCount; ++i)
    if (stepJet(i, in.telemetry[i], plan)) interlock_acting = true;

  if (interlock_acting && !interlock_logged_) {
    log(now, kAll, kOff, kOff, "interlock",
        plan.stop_all
            ? "throttle held at idle: shutdown latched"
            : (sup.active ? "throttle held at idle: jets not armed" : "throttle held at idle: supervisor not active"));
  }
  interlock_logged_ = interlock_acting;

  output_.stamp = now;
  output_.shutdown_latched = shutdown_latched_;
  output_.dead_man_tripped = dead_man;
  output_.setpoint_stale = !fresh;
  return output_;
}

// --- Supervisor, dead-man and the shutdown latch --------------------------
bool JetController::updateShutdownLatch(const JetControlInput& in, double now) {
  const SupervisorState& sup = in.supervisor;
  const double heartbeat_age = age(now, in.supervisor_heartbeat);
  const bool dead_man = !(heartbeat_age <= p_.heartbeat_timeout);
  if (dead_man && !dead_man_was_tripped_) {
    log(now, kAll, kOff, kOff, "dead_man",
        "supervisor heartbeat missing (" + ageText(heartbeat_age) +
            fmt(" > heartbeat_timeout %.3f s): shutting jets down", p_.heartbeat_timeout));
  } else if (!dead_man && dead_man_was_tripped_) {
    log(now, kAll, kOff, kOff, "dead_man", "supervisor heartbeat back (shutdown stays latched until disarm)");
  }
  dead_man_was_tripped_ = dead_man;
  if (!shutdown_latched_ && (dead_man || sup.shutdown_requested)) {
    shutdown_latched_ = true;
    log(now, kAll, kOff, kOff, "shutdown",
        dead_man ? "latched by the dead-man" : "latched: shutdown requested by the supervisor");
  } else if (shutdown_latched_ && !dead_man && !sup.shutdown_requested && !sup.jets_armed) {
    shutdown_latched_ = false;
    log(now, kAll, kOff, kOff, "shutdown", "latch released: supervisor alive, no shutdown request, jets disarmed");
  }
  return dead_man;
}

// --- Setpoint freshness: fresh -> use, stale -> hold, very stale -> ramp to idle
bool JetController::updateSetpoints(const JetControlInput& in, StepPlan& plan) {
  const double now = plan.now;
  const double setpoint_age = age(now, in.setpoint_stamp);
  bool setpoint_finite = true;
  for (double u : in.throttle_setpoint) setpoint_finite = setpoint_finite && std::isfinite(u);
  const bool fresh = setpoint_age <= p_.setpoint_hold_after && setpoint_finite;
  const bool ramp = !fresh && (!have_setpoint_ || setpoint_age > p_.setpoint_ramp_after || !setpoint_finite);
  plan.ramp = ramp;
  if (fresh) {
    for (std::size_t i = 0; i < kJetCount; ++i)
      held_setpoint_[i] = std::clamp(in.throttle_setpoint[i], p_.idle_throttle, p_.throttle_max);
    have_setpoint_ = true;
    if (stale_logged_ || ramp_logged_) log(now, kAll, kOff, kOff, "setpoint", "setpoints fresh again");
    stale_logged_ = ramp_logged_ = false;
  } else if (ramp && !ramp_logged_) {
    ramp_logged_ = true;
    log(now, kAll, kOff, kOff, "setpoint",
        !setpoint_finite ? std::string("non-finite setpoint rejected: ramping to idle")
                         : "setpoints " + ageText(setpoint_age) +
                               fmt(" > setpoint_ramp_after %.3f s: ramping to idle at %.1f %%/s",
                                   p_.setpoint_ramp_after, p_.stale_ramp_rate));
  } else if (!ramp && !stale_logged_) {
    stale_logged_ = true;
    log(now, kAll, kOff, kOff, "setpoint",
        "setpoints " + ageText(setpoint_age) +
            fmt(" > setpoint_hold_after %.3f s: holding the last one", p_.setpoint_hold_after));
  }
  return fresh;
}

// --- One jet ---------------------------------------------------------------
bool JetController::stepJet(std::size_t i, const TurbineTelemetry& tel, const StepPlan& plan) {
  const double now = plan.now;
  const Jet& jet = jets_[i];
  const double telemetry_age = age(now, tel.stamp);
  const bool telemetry_ok = telemetry_age <= p_.telemetry_timeout && std::isfinite(tel.krpm);
  const double wanted = plan.ramp ? p_.idle_throttle : held_setpoint_[i];
  const double target = plan.throttle_allowed ? wanted : p_.idle_throttle;
  const bool lit = isLit(jet.state);
  const bool interlock_acting = !plan.throttle_allowed && lit && wanted > p_.idle_throttle + p_.idle_band;

  checkTelemetry(i, tel, telemetry_ok, telemetry_age, now);
  // The stuck-throttle checks judge a jet lit after the telemetry faults of this step.
  const bool lit_before = isLit(jet.state);
  checkThrottleFeedback(i, tel, lit_before, telemetry_ok, now);
  checkFrozenEcho(i, tel, lit_before, telemetry_ok, now);
  advanceState(i, tel, telemetry_ok, target, plan);
  commandJet(i, target, plan);
  return interlock_acting;
}

// Faults that apply to every state.
void JetController::checkTelemetry(std::size_t i, const TurbineTelemetry& tel, bool telemetry_ok, double telemetry_age,
                                   double now) {
  if (jets_[i].state == TurbineState::Fault) return;
  if (!telemetry_ok) {
    transition(i, TurbineState::Fault, now,
               std::isfinite(tel.krpm) ? "telemetry lost: " + ageText(telemetry_age) +
                                             fmt(" > telemetry_timeout %.3f s", p_.telemetry_timeout)
                                       : std::string("telemetry lost: non-finite RPM"));
  } else if (tel.status == TurbineState::Fault) {
    transition(i, TurbineState::Fault, now, fmt("ECU reports fault at %.1f kRPM", tel.krpm));
  }
}

// Throttle feedback: the ECU must apply what it was sent (within the
// commands of the last throttle_feedback_delay, it samples at its own rate).
void JetController::checkThrottleFeedback(std::size_t i, const TurbineTelemetry& tel, bool lit, bool telemetry_ok,
                                          double now) {
  Jet& jet = jets_[i];
  output_.throttle_feedback_error[i] = 0.0;
  // Commands older than both checks' windows go (checkFrozenEcho reads jet.sent after this).
  const double keep = std::max(p_.throttle_feedback_delay, p_.throttle_frozen_window);
  while (!jet.sent.empty() && jet.sent.front().first < now - keep - 1e-9) jet.sent.pop_front();
  bool recent = false;  // a command sent within throttle_feedback_delay
  for (const auto& [t, u] : jet.sent) recent = recent || t >= now - p_.throttle_feedback_delay - 1e-9;
  if (!(lit && telemetry_ok && std::isfinite(tel.throttle) && recent)) {
    jet.feedback_mismatch_since = -1.0;
    return;
  }
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& [t, u] : jet.sent) {
    if (t < now - p_.throttle_feedback_delay - 1e-9) continue;
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  const double error = std::max({0.0, lo - tel.throttle, tel.throttle - hi});
  output_.throttle_feedback_error[i] = error;
  if (error <= p_.throttle_feedback_tolerance) {
    jet.feedback_mismatch_since = -1.0;
    return;
  }
  if (jet.feedback_mismatch_since < 0.0) jet.feedback_mismatch_since = now;
  const double held = now - jet.feedback_mismatch_since;
  if (held >= p_.throttle_feedback_debounce - 1e-9) {
    char reason[256];
    std::snprintf(reason, sizeof reason,
                  "throttle feedback: ECU applies %.1f %% while commanded %.1f-%.1f %% over the last %.2f s, "
                  "off by %.1f %% > throttle_feedback_tolerance %.1f %% for %.2f s (stuck throttle)",
                  tel.throttle, lo, hi, p_.throttle_feedback_delay, error, p_.throttle_feedback_tolerance, held);
    transition(i, TurbineState::Fault, now, reason);
  }
}

// Frozen echo: the commands moved, the ECU's report did not.
void JetController::checkFrozenEcho(std::size_t i, const TurbineTelemetry& tel, bool lit, bool telemetry_ok,
                                    double now) {
  Jet& jet = jets_[i];
  output_.frozen_command_span[i] = output_.frozen_echo_span[i] = 0.0;
  if (!(lit && telemetry_ok && std::isfinite(tel.throttle) && jet.state != TurbineState::Fault)) {
    jet.echoes.clear();
    return;
  }
  if (jet.echoes.empty() || tel.stamp > jet.echoes.back().first) jet.echoes.emplace_back(tel.stamp, tel.throttle);
  while (!jet.echoes.empty() && jet.echoes.front().first < now - p_.throttle_frozen_window - 1e-9)
    jet.echoes.pop_front();
  const double first = jet.echoes.front().first, last = jet.echoes.back().first;
  double elo = std::numeric_limits<double>::infinity(), ehi = -elo;
  for (const auto& [t, u] : jet.echoes) {
    elo = std::min(elo, u);
    ehi = std::max(ehi, u);
  }
  double clo = std::numeric_limits<double>::infinity(), chi = -clo;
  int sampled = 0;  // commands the ECU must have taken between the first and the last report
  for (const auto& [t, u] : jet.sent) {
    if (t < first - 1e-9 || t > last - p_.throttle_feedback_delay + 1e-9) continue;
    clo = std::min(clo, u);
    chi = std::max(chi, u);
    ++sampled;
  }
  if (jet.echoes.size() < 3 || sampled < 2) return;
  output_.frozen_command_span[i] = chi - clo;
  output_.frozen_echo_span[i] = ehi - elo;
  if (chi - clo > p_.throttle_frozen_command_span && ehi - elo <= p_.throttle_echo_resolution) {
    char reason[320];
    std::snprintf(reason, sizeof reason,
                  "throttle frozen: ECU reports %.2f-%.2f %% over the last %.2f s (%zu reports) while the "
                  "commands it must have sampled moved %.2f-%.2f %% (> throttle_frozen_command_span %.2f %%; "
                  "stuck throttle)",
                  elo, ehi, last - first, jet.echoes.size(), clo, chi, p_.throttle_frozen_command_span);
    transition(i, TurbineState::Fault, now, reason);
  }
}

// The state machine (docs/jet_control.md).
void JetController::advanceState(std::size_t i, const TurbineTelemetry& tel, bool telemetry_ok, double target,
                                 const StepPlan& plan) {
  Jet& jet = jets_[i];
  const double now = plan.now;
  const double krpm = tel.krpm;
  switch (jet.state) {
    case TurbineState::Off:
      if (plan.start_wanted) transition(i, TurbineState::Starting, now, "start: supervisor active and jets armed");
      break;
    case TurbineState::Starting: {
      const double elapsed = now - jet.entered;
      if (plan.stop_all) {
        transition(i, TurbineState::ShuttingDown, now, "start aborted: shutdown latched");
      } else if (krpm >= p_.idle_reached_krpm) {
        transition(i, TurbineState::Idle, now,
                   fmt("idle reached: %.1f kRPM >= %.1f kRPM after %.1f s", krpm, p_.idle_reached_krpm, elapsed));
      } else if (elapsed >= p_.start_timeout) {
        transition(i, TurbineState::Fault, now,
                   fmt("start failed: idle not reached in start_timeout %.1f s (%.1f kRPM)", p_.start_timeout, krpm));
      } else if (elapsed >= p_.start_rpm_check_time && krpm < p_.start_rpm_min_krpm) {
        transition(i, TurbineState::Fault, now,
                   fmt("start failed: RPM did not rise (%.1f kRPM < %.1f kRPM after %.1f s)", krpm,
                       p_.start_rpm_min_krpm, elapsed));
      }
      break;
    }
    case TurbineState::Idle:
    case TurbineState::Running:
      if (plan.stop_all) {
        transition(i, TurbineState::ShuttingDown, now, "shutdown: fuel cut");
      } else if (krpm < p_.flameout_krpm) {
        transition(i, TurbineState::Fault, now,
                   fmt("flameout: %.1f kRPM < flameout_krpm %.1f while lit (thrust %.1f N)", krpm, p_.flameout_krpm,
                       tel.thrust));
      } else if (jet.state == TurbineState::Idle && target > p_.idle_throttle + p_.idle_band) {
        transition(i, TurbineState::Running, now, fmt("throttle up: setpoint %.1f %%", target));
      } else if (jet.state == TurbineState::Running && target <= p_.idle_throttle + p_.idle_band &&
                 jet.throttle <= p_.idle_throttle + p_.idle_band) {
        transition(i, TurbineState::Idle, now, "throttle back at idle");
      }
      break;
    case TurbineState::ShuttingDown:
      if (krpm < p_.off_krpm) {
        transition(i, TurbineState::Off, now, fmt("spooled down: %.1f kRPM < off_krpm %.1f", krpm, p_.off_krpm));
      } else if (plan.start_wanted && !jet.start_refused_logged) {
        jet.start_refused_logged = true;
        log(now, static_cast<int>(i), jet.state, jet.state, "start_refused",
            fmt("start refused during spool-down: %.1f kRPM >= off_krpm %.1f", krpm, p_.off_krpm));
      }
      break;
    case TurbineState::Fault:
      if (!plan.jets_armed && telemetry_ok && tel.status != TurbineState::Fault && krpm < p_.off_krpm) {
        transition(i, TurbineState::Off, now, "fault cleared: jets disarmed, turbine stopped, telemetry fresh");
      }
      break;
  }
}

// Output for the state reached in this very step.
void JetController::commandJet(std::size_t i, double target, const StepPlan& plan) {
  Jet& jet = jets_[i];
  JetOutput& out = output_.jets[i];
  out.state = jet.state;
  switch (jet.state) {
    case TurbineState::Off:
      jet.throttle = 0.0;
      out.command = TurbineCommand::None;
      break;
    case TurbineState::Starting:
      jet.throttle = 0.0;  // the ECU runs its own start sequence
      out.command = TurbineCommand::Start;
      break;
    case TurbineState::Idle:
      jet.throttle = p_.idle_throttle;
      out.command = TurbineCommand::None;
      break;
    case TurbineState::Running: {
      const double down = plan.ramp ? std::min(p_.slew_rate_down, p_.stale_ramp_rate) : p_.slew_rate_down;
      double u = jet.throttle + std::clamp(target - jet.throttle, -down * plan.dt, p_.slew_rate_up * plan.dt);
      if (!plan.throttle_allowed) u = std::min(u, p_.idle_throttle);  // interlock acts at once, not slewed
      jet.throttle = std::clamp(u, p_.idle_throttle, p_.throttle_max);
      out.command = TurbineCommand::None;
      break;
    }
    case TurbineState::ShuttingDown:
    case TurbineState::Fault:
      jet.throttle = 0.0;
      out.command = TurbineCommand::Stop;
      break;
  }
  out.throttle = jet.throttle;
  if (isLit(jet.state)) {
    jet.sent.emplace_back(plan.now, jet.throttle);
  } else {
    jet.sent.clear();
    jet.echoes.clear();
    jet.feedback_mismatch_since = -1.0;
  }
  out.expected_thrust = isLit(jet.state) ? jet_model::steadyStateThrust(p_.turbine, jet.throttle) : 0.0;
}

}  // namespace ironflight::jet_control
