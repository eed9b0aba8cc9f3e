// The fault schedule: fault kinds, injectFault's checks, and the effects of
// the active faults on the jets, cables and wind (updateFaults) and on the
// sensor channels (effectFor).
#include "plant_impl.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace ironflight::plant {

const char* toString(FaultKind kind) {
  switch (kind) {
    case FaultKind::Off: return "off";
    case FaultKind::Stuck: return "stuck";
    case FaultKind::Garbage: return "garbage";
    case FaultKind::Wrong: return "wrong";
    case FaultKind::Delayed: return "delayed";
    case FaultKind::Intermittent: return "intermittent";
    case FaultKind::Flameout: return "flameout";
    case FaultKind::StuckThrottle: return "stuck_throttle";
    case FaultKind::ThrustLoss: return "thrust_loss";
    case FaultKind::StartFailure: return "start_failure";
    case FaultKind::Gust: return "gust";
    case FaultKind::Snag: return "snag";
    case FaultKind::Slow: return "slow";
    case FaultKind::SlowSpool: return "slow_spool";
  }
  return "?";
}

FaultKind faultKindFromString(const std::string& name) {
  for (int k = 0; k <= static_cast<int>(FaultKind::SlowSpool); ++k) {
    if (name == toString(static_cast<FaultKind>(k))) return static_cast<FaultKind>(k);
  }
  throw std::invalid_argument("unknown fault kind '" + name + "'");
}

// ---------------------------------------------------------------------------
Plant::Impl::SensorEffect Plant::Impl::effectFor(int kind, int index) const {
  SensorEffect e;
  const double t = now();
  for (const auto& f : faults) {
    const auto& r = f.request;
    if (f.index != kind * 1000 + index) continue;
    if (t < r.start_time || (r.duration > 0.0 && t >= r.start_time + r.duration)) continue;
    switch (r.kind) {
      case FaultKind::Off: e.off = true; break;
      case FaultKind::Stuck: e.stuck = true; break;
      case FaultKind::Garbage: e.garbage = true; break;
      case FaultKind::Wrong:
        e.wrong = true;
        e.scale *= r.scale;
        e.bias += r.magnitude;
        break;
      case FaultKind::Delayed: e.extra_delay += r.magnitude; break;
      case FaultKind::Intermittent: e.drop_probability = std::max(e.drop_probability, r.magnitude); break;
      case FaultKind::Slow: e.slow_rate = e.slow_rate > 0.0 ? std::min(e.slow_rate, r.magnitude) : r.magnitude; break;
      default: break;
    }
  }
  return e;
}

void Plant::Impl::updateFaults() {
  const double t = now() + 1e-12;
  gust_fault_force.setZero();
  for (auto& jet : jets) {
    jet.throttle_stuck = false;
    jet.loss_target = 1.0;
    jet.spool_slowdown = 1.0;
  }
  for (auto& c : cables) c.released = false;
  for (auto& f : faults) {
    const auto& r = f.request;
    const int kind = f.index / 1000, index = f.index % 1000;
    const bool started = t >= r.start_time;
    const bool active = started && (r.duration <= 0.0 || t < r.start_time + r.duration);
    const bool first = started && !f.triggered;
    if (first) f.triggered = true;
    if (kind == kJet) {
      auto& jet = jets[static_cast<size_t>(index)];
      if (r.kind == FaultKind::Flameout && first) {
        if (jet.status != TurbineStatus::Off) jet.status = TurbineStatus::Failed;
        jet.start_will_fail = true;  // a flamed-out turbine does not restart
      }
      if (r.kind == FaultKind::Off && first && jet.status != TurbineStatus::Off &&
          jet.status != TurbineStatus::Failed) {
        jet.status = TurbineStatus::ShuttingDown;
      }
      if (r.kind == FaultKind::StartFailure && first) jet.start_will_fail = true;
      if (r.kind == FaultKind::StuckThrottle && active) jet.throttle_stuck = true;
      if (r.kind == FaultKind::ThrustLoss && active) jet.loss_target *= std::clamp(1.0 - r.magnitude, 0.0, 1.0);
      if (r.kind == FaultKind::SlowSpool && active) jet.spool_slowdown *= r.magnitude;
    } else if (kind == kTether) {
      auto& cable = cables[static_cast<size_t>(index)];
      if (r.kind == FaultKind::Off && active) cable.released = true;
      if (r.kind == FaultKind::Snag) {
        if (first) {
          system->realize(state, SimTK::Stage::Position);
          const double length =
              (cable.anchor - mobod(cable.body).findStationLocationInGround(state, cable.station)).norm();
          cable.rest_length = std::max(0.01, std::min(cable.rest_length, length) - r.magnitude);
        }
        if (!active && started && !f.ended) {
          f.ended = true;
          cable.rest_length = cable.nominal_rest_length;
        }
      }
    } else if (kind == kWind) {
      if (r.kind == FaultKind::Gust && active) gust_fault_force += r.magnitude * r.direction.normalized();
    }
  }
}

void Plant::injectFault(const FaultRequest& fault) {
  detail::requireInitialized(impl_.get());
  auto& impl = *impl_;
  const std::string& t = fault.target;
  auto jetIndex = [&](const std::string& key) -> int {
    for (size_t i = 0; i < impl.jets.size(); ++i) {
      if (impl.jets[i].name == key || std::to_string(i) == key) return static_cast<int>(i);
    }
    throw std::invalid_argument("injectFault: target '" + t + "' names no jet (use 0.." +
                                std::to_string(static_cast<int>(impl.jets.size()) - 1) + " or a jet frame name)");
  };
  auto startsWith = [&](const char* prefix) { return t.rfind(prefix, 0) == 0; };
  int kind = -1, index = 0;
  if (t == "imu") kind = kImu;
  else if (t == "camera") kind = kCamera;
  else if (t == "joints") kind = kJoints;
  else if (startsWith("ft_")) {
    kind = kFt;
    index = jetIndex(t.substr(3));
  } else if (startsWith("rpm_")) {
    kind = kRpm;
    index = jetIndex(t.substr(4));
  } else if (startsWith("jet_")) {
    kind = kJet;
    index = jetIndex(t.substr(4));
  } else if (t == "tether" || startsWith("cable_")) {
    kind = kTether;
    index = t == "tether" ? 0 : std::atoi(t.substr(6).c_str());
    if (index < 0 || index >= static_cast<int>(impl.cables.size())) {
      throw std::invalid_argument("injectFault: no cable for target '" + t + "'");
    }
  } else if (t == "wind") kind = kWind;
  else throw std::invalid_argument("injectFault: unknown target '" + t + "'");

  const FaultKind k = fault.kind;
  const bool sensor_kind = k == FaultKind::Off || k == FaultKind::Stuck || k == FaultKind::Garbage ||
                           k == FaultKind::Wrong || k == FaultKind::Delayed || k == FaultKind::Intermittent ||
                           k == FaultKind::Slow;
  bool ok = false;
  if (kind <= kRpm) ok = sensor_kind;
  else if (kind == kJet)
    ok = k == FaultKind::Off || k == FaultKind::Flameout || k == FaultKind::StuckThrottle ||
         k == FaultKind::ThrustLoss || k == FaultKind::StartFailure || k == FaultKind::SlowSpool;
  else if (kind == kTether) ok = k == FaultKind::Off || k == FaultKind::Snag;
  else if (kind == kWind) ok = k == FaultKind::Gust;
  if (!ok) {
    throw std::invalid_argument(std::string("injectFault: kind '") + toString(k) + "' does not apply to target '" + t +
                                "'");
  }
  if (!(fault.start_time >= 0.0) || !(fault.duration >= 0.0) || !std::isfinite(fault.magnitude)) {
    throw std::invalid_argument("injectFault: start_time and duration must be >= 0 and magnitude finite");
  }
  if (k == FaultKind::Gust && fault.direction.norm() < 1e-9) {
    throw std::invalid_argument("injectFault: gust direction is zero");
  }
  if (k == FaultKind::Slow && !(fault.magnitude > 0.0)) {
    throw std::invalid_argument("injectFault: slow: magnitude is the reduced rate [Hz] and must be > 0");
  }
  if (k == FaultKind::SlowSpool && !(fault.magnitude >= 1.0)) {
    throw std::invalid_argument("injectFault: slow_spool: magnitude is the slow-down factor and must be >= 1");
  }
  Impl::ScheduledFault f;
  f.request = fault;
  f.index = kind * 1000 + index;
  impl.faults.push_back(f);
}

}  // namespace ironflight::plant
