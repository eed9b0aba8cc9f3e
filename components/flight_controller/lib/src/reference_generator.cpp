// Mission reference: smooth (quintic) transitions between hold points.
#include "ironflight/flight_control/reference_generator.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ironflight::flight_control {

const char* toString(FlightPhase phase) {
  switch (phase) {
    case FlightPhase::Takeoff: return "takeoff";
    case FlightPhase::Climb: return "climb";
    case FlightPhase::Square: return "square";
    case FlightPhase::Hover: return "hover";
    case FlightPhase::Descent: return "descent";
    case FlightPhase::Landing: return "landing";
    case FlightPhase::Finished: return "finished";
  }
  return "unknown";
}

void validate(const ReferenceParameters& p) {
  auto check = [](const char* field, double v, bool allow_zero) {
    if (!std::isfinite(v) || v < 0.0 || (!allow_zero && v == 0.0)) {
      std::ostringstream s;
      s << "ReferenceParameters." << field << " must be " << (allow_zero ? ">= 0" : "> 0") << " (got " << v << ")";
      throw std::invalid_argument(s.str());
    }
  };
  check("takeoff_duration", p.takeoff_duration, false);
  check("climb_height", p.climb_height, true);
  check("climb_duration", p.climb_duration, false);
  check("square_side", p.square_side, true);
  check("square_leg_duration", p.square_leg_duration, false);
  check("hover_duration", p.hover_duration, true);
  check("descent_duration", p.descent_duration, false);
  check("landing_duration", p.landing_duration, false);
}

namespace {
// Quintic smoothstep on [0, 1] and its derivative.
double smooth(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return std::clamp(s * s * s * (10.0 + s * (-15.0 + 6.0 * s)), 0.0, 1.0);
}
double smoothRate(double s) {
  if (s <= 0.0 || s >= 1.0) return 0.0;
  return 30.0 * s * s * (1.0 - s) * (1.0 - s);
}
}  // namespace

void ReferenceGenerator::initialize(const ReferenceParameters& parameters) {
  validate(parameters);
  p_ = parameters;
  started_ = false;
  landing_requested_ = false;
  held_ = false;
}

void ReferenceGenerator::start(double time, const Eigen::Vector3d& initial_com, const Eigen::Vector3d& initial_rpy) {
  t0_ = time;
  com0_ = initial_com;
  rpy0_ = initial_rpy;
  started_ = true;
  landing_requested_ = false;
  held_ = false;
}

// Held: the mission clock stopped at hold_time_ (a landing requested later runs on).
bool ReferenceGenerator::heldAt(double time) const {
  return held_ && time > hold_time_ && !(landing_requested_ && time >= land_t0_);
}

bool ReferenceGenerator::hold(double time) {
  if (!started_) throw std::logic_error("ReferenceGenerator::hold before start()");
  if (held_) return false;
  hold_time_ = time;
  held_ = true;
  return true;
}

bool ReferenceGenerator::land(double time) {
  if (!started_) throw std::logic_error("ReferenceGenerator::land before start()");
  if (landing_requested_) return false;
  const FlightPhase ph = phase(time);
  if (ph == FlightPhase::Descent || ph == FlightPhase::Landing || ph == FlightPhase::Finished) return false;
  const ReferencePoint now = evaluate(time);
  land_t0_ = time;
  land_from_ = now.com_position;
  land_alpha0_ = now.alpha;
  // Still on the ground (alpha ramp not finished): no descent, only the ramp back down.
  land_descent_ = ph == FlightPhase::Takeoff ? 0.0 : p_.descent_duration;
  landing_requested_ = true;
  return true;
}

double ReferenceGenerator::phaseStart(FlightPhase phase) const {
  const double square = p_.square_side > 0.0 ? 4.0 * p_.square_leg_duration : 0.0;
  double t = t0_;
  const double durations[] = {p_.takeoff_duration, p_.climb_duration,   square,
                              p_.hover_duration,   p_.descent_duration, p_.landing_duration};
  for (int i = 0; i < static_cast<int>(phase); ++i) t += durations[i];
  return t;
}

FlightPhase ReferenceGenerator::phase(double time) const {
  if (heldAt(time)) time = hold_time_;
  if (landing_requested_ && time >= land_t0_) {
    if (time < land_t0_ + land_descent_) return FlightPhase::Descent;
    if (time < land_t0_ + land_descent_ + p_.landing_duration) return FlightPhase::Landing;
    return FlightPhase::Finished;
  }
  // Latest phase already begun; a phase of zero duration is skipped.
  for (int i = static_cast<int>(FlightPhase::Finished); i > 0; --i) {
    if (time >= phaseStart(static_cast<FlightPhase>(i))) return static_cast<FlightPhase>(i);
  }
  return FlightPhase::Takeoff;
}

ReferencePoint ReferenceGenerator::evaluate(double time) const {
  if (!started_) throw std::logic_error("ReferenceGenerator::evaluate before start()");
  if (heldAt(time)) {
    ReferencePoint r = evaluate(hold_time_);
    r.com_velocity.setZero();
    return r;
  }
  ReferencePoint r;
  r.rpy = rpy0_;
  r.com_position = com0_;
  if (landing_requested_ && time >= land_t0_) {
    // Land where the robot is: down to the initial altitude, then alpha back to 0.
    const Eigen::Vector3d ground(land_from_.x(), land_from_.y(), com0_.z());
    const double local = time - land_t0_;
    if (local < land_descent_) {
      const double s = local / land_descent_;
      r.alpha = 1.0;
      r.com_position = land_from_ + smooth(s) * (ground - land_from_);
      r.com_velocity = smoothRate(s) / land_descent_ * (ground - land_from_);
    } else {
      r.com_position = ground;
      r.alpha = land_alpha0_ * (1.0 - smooth((local - land_descent_) / p_.landing_duration));
    }
    return r;
  }
  const Eigen::Vector3d up(0.0, 0.0, p_.climb_height);
  const FlightPhase ph = phase(time);
  const double local = time - phaseStart(ph);
  switch (ph) {
    case FlightPhase::Takeoff: r.alpha = smooth(std::max(0.0, local) / p_.takeoff_duration); break;
    case FlightPhase::Climb: {
      const double s = local / p_.climb_duration;
      r.alpha = 1.0;
      r.com_position = com0_ + smooth(s) * up;
      r.com_velocity = smoothRate(s) / p_.climb_duration * up;
      break;
    }
    case FlightPhase::Square: {
      const Eigen::Vector3d corners[5] = {
          {0, 0, 0}, {p_.square_side, 0, 0}, {p_.square_side, p_.square_side, 0}, {0, p_.square_side, 0}, {0, 0, 0}};
      const int leg = std::min(3, static_cast<int>(local / p_.square_leg_duration));
      const double s = (local - leg * p_.square_leg_duration) / p_.square_leg_duration;
      const Eigen::Vector3d d = corners[leg + 1] - corners[leg];
      r.alpha = 1.0;
      r.com_position = com0_ + up + corners[leg] + smooth(s) * d;
      r.com_velocity = smoothRate(s) / p_.square_leg_duration * d;
      break;
    }
    case FlightPhase::Hover:
      r.alpha = 1.0;
      r.com_position = com0_ + up;
      break;
    case FlightPhase::Descent: {
      const double s = local / p_.descent_duration;
      r.alpha = 1.0;
      r.com_position = com0_ + (1.0 - smooth(s)) * up;
      r.com_velocity = -smoothRate(s) / p_.descent_duration * up;
      break;
    }
    case FlightPhase::Landing: r.alpha = 1.0 - smooth(local / p_.landing_duration); break;
    case FlightPhase::Finished: r.alpha = 0.0; break;
  }
  return r;
}

std::vector<ReferencePoint> ReferenceGenerator::sample(double time, const std::vector<double>& offsets) const {
  std::vector<ReferencePoint> out;
  out.reserve(offsets.size());
  for (double o : offsets) out.push_back(evaluate(time + o));
  return out;
}

}  // namespace ironflight::flight_control
