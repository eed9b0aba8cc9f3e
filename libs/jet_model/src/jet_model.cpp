#include "ironflight/jet_model/jet_model.hpp"

#include "ironflight/config/yaml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

namespace ironflight::jet_model {

void validate(const JetModelParameters& p) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("jet model: " + what); };
  const std::pair<const char*, double> all[] = {{"K_T", p.K_T},
                                                {"K_TT", p.K_TT},
                                                {"K_D", p.K_D},
                                                {"K_DD", p.K_DD},
                                                {"K_TD", p.K_TD},
                                                {"B_U", p.B_U},
                                                {"B_T", p.B_T},
                                                {"B_D", p.B_D},
                                                {"B_UU", p.B_UU},
                                                {"c", p.c},
                                                {"thrust_min", p.thrust_min},
                                                {"thrust_max", p.thrust_max},
                                                {"throttle_max", p.throttle_max}};
  for (const auto& [name, v] : all) {
    if (!std::isfinite(v)) fail(std::string(name) + " is not finite");
  }
  if (p.thrust_min < 0.0) fail("thrust_min must be >= 0");
  if (p.thrust_max <= p.thrust_min) fail("thrust_max must exceed thrust_min");
  if (p.throttle_max <= 0.0) fail("throttle_max must be > 0");
  if (p.B_U + p.B_T * p.thrust_max <= 0.0) fail("throttle must increase thrust (B_U + B_T*T_max <= 0)");
}

double thrustAcceleration(const JetModelParameters& p, const JetState& x, double u) {
  const double T = x.thrust, D = x.thrust_rate;
  return p.K_T * T + p.K_TT * T * T + p.K_D * D + p.K_DD * D * D + p.K_TD * T * D + p.c +
         (p.B_U + p.B_T * T + p.B_D * D) * (u + p.B_UU * u * u);
}

JetModelJacobian linearize(const JetModelParameters& p, const JetState& x, double u) {
  const double T = x.thrust, D = x.thrust_rate;
  const double input = u + p.B_UU * u * u;
  JetModelJacobian j;
  j.d_thrust = p.K_T + 2.0 * p.K_TT * T + p.K_TD * D + p.B_T * input;
  j.d_thrust_rate = p.K_D + 2.0 * p.K_DD * D + p.K_TD * T + p.B_D * input;
  j.d_throttle = (p.B_U + p.B_T * T + p.B_D * D) * (1.0 + 2.0 * p.B_UU * u);
  j.thrust_acceleration = thrustAcceleration(p, x, u);
  return j;
}

double steadyStateThrottle(const JetModelParameters& p, double T) {
  // Solve (B_U + B_T T)(u + B_UU u^2) = -(K_T T + K_TT T^2 + c) for u >= 0.
  const double gain = p.B_U + p.B_T * T;
  const double rhs = -(p.K_T * T + p.K_TT * T * T + p.c) / gain;
  double u;
  if (std::abs(p.B_UU) < 1e-12) {
    u = rhs;
  } else {
    const double disc = 1.0 + 4.0 * p.B_UU * rhs;
    u = disc <= 0.0 ? -1.0 / (2.0 * p.B_UU) : (-1.0 + std::sqrt(disc)) / (2.0 * p.B_UU);
  }
  return std::clamp(u, 0.0, p.throttle_max);
}

double steadyStateThrust(const JetModelParameters& p, double u) {
  u = std::clamp(u, 0.0, p.throttle_max);
  // steadyStateThrottle is monotone on [thrust_min, thrust_max]: bisection.
  double lo = p.thrust_min, hi = p.thrust_max;
  if (steadyStateThrottle(p, lo) >= u) return lo;
  if (steadyStateThrottle(p, hi) <= u) return hi;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (steadyStateThrottle(p, mid) < u ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double thrustFromKrpm(const JetModelParameters& p, double r) {
  const auto& a = p.rpm_to_thrust;
  return ((a[0] * r + a[1]) * r + a[2]) * r + a[3];
}

double krpmFromThrust(const JetModelParameters& p, double T) {
  // The fit is increasing from idle upwards; bisection on [idle/2, 250 kRPM].
  double lo = 0.5 * p.idle_krpm, hi = 250.0;
  if (thrustFromKrpm(p, lo) >= T) return lo;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (thrustFromKrpm(p, mid) < T ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

namespace {
JetState derivative(const JetModelParameters& p, const JetState& x, double u) {
  return {x.thrust_rate, thrustAcceleration(p, x, u)};
}
JetState applyLimits(const JetModelParameters& p, JetState x) {
  if (x.thrust <= p.thrust_min) {
    x.thrust = p.thrust_min;
    x.thrust_rate = std::max(0.0, x.thrust_rate);
  } else if (x.thrust >= p.thrust_max) {
    x.thrust = p.thrust_max;
    x.thrust_rate = std::min(0.0, x.thrust_rate);
  }
  return x;
}
}  // namespace

JetState integrate(const JetModelParameters& p, const JetState& x0, double u, double dt, double max_substep) {
  if (dt <= 0.0) return x0;
  const int n = std::max(1, static_cast<int>(std::ceil(dt / max_substep)));
  const double h = dt / n;
  JetState x = x0;
  for (int i = 0; i < n; ++i) {
    const JetState k1 = derivative(p, x, u);
    const JetState k2 = derivative(p, {x.thrust + 0.5 * h * k1.thrust, x.thrust_rate + 0.5 * h * k1.thrust_rate}, u);
    const JetState k3 = derivative(p, {x.thrust + 0.5 * h * k2.thrust, x.thrust_rate + 0.5 * h * k2.thrust_rate}, u);
    const JetState k4 = derivative(p, {x.thrust + h * k3.thrust, x.thrust_rate + h * k3.thrust_rate}, u);
    x.thrust += h / 6.0 * (k1.thrust + 2 * k2.thrust + 2 * k3.thrust + k4.thrust);
    x.thrust_rate += h / 6.0 * (k1.thrust_rate + 2 * k2.thrust_rate + 2 * k3.thrust_rate + k4.thrust_rate);
    x = applyLimits(p, x);
  }
  return x;
}

JetModelParameters loadJetModelParameters(const std::string& file) {
  const config::YamlReader<> r{file};
  const YAML::Node root = r.load();
  auto num = [&](const YAML::Node& parent, const char* key) {
    return r.number(r.need(parent, key, "the jet model"), key);
  };
  JetModelParameters p;
  const YAML::Node c = r.need(root, "coefficients", "the jet model");
  p.K_T = num(c, "K_T");
  p.K_TT = num(c, "K_TT");
  p.K_D = num(c, "K_D");
  p.K_DD = num(c, "K_DD");
  p.K_TD = num(c, "K_TD");
  p.B_U = num(c, "B_U");
  p.B_T = num(c, "B_T");
  p.B_D = num(c, "B_D");
  p.B_UU = num(c, "B_UU");
  p.c = num(c, "c");
  p.thrust_min = num(root, "thrust_min");
  p.thrust_max = num(root, "thrust_max");
  r.read(root, "throttle_max", "throttle_max", p.throttle_max, "a number");
  r.read(root, "idle_krpm", "idle_krpm", p.idle_krpm, "a number");
  const std::vector<double> fit = r.numbers(r.need(root, "rpm_to_thrust", "the jet model"), "rpm_to_thrust", 4);
  std::copy(fit.begin(), fit.end(), p.rpm_to_thrust.begin());
  try {
    validate(p);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
  return p;
}

}  // namespace ironflight::jet_model
