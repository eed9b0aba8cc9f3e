#include "ironflight/estimation/thrust_ukf.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ironflight::estimation {

using Eigen::Vector3d;
using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat1 = Eigen::Matrix<double, 1, 1>;

void validate(const ThrustUkfParameters& p) {
  auto fail = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument("thrust UKF parameters: " + field + " " + why);
  };
  auto positive = [&](double v, const std::string& field) {
    if (!(std::isfinite(v) && v > 0.0)) fail(field, "must be finite and > 0");
  };
  auto nonNegative = [&](double v, const std::string& field) {
    if (!(std::isfinite(v) && v >= 0.0)) fail(field, "must be finite and >= 0");
  };
  for (int j = 0; j < kJetCount; ++j) {
    const std::string jet = "jet " + std::to_string(j) + ": ";
    try {
      jet_model::validate(p.jet_models[j]);
    } catch (const std::invalid_argument& e) {
      fail(jet + "jet_models", std::string("invalid (") + e.what() + ")");
    }
    const auto& s = p.sensors[j];
    if (!s.jet_axis_sensor.allFinite() || std::abs(s.jet_axis_sensor.norm() - 1.0) > 1e-6)
      fail(jet + "sensors.jet_axis_sensor", "must be a unit vector");
    nonNegative(s.turbine_mass, jet + "sensors.turbine_mass");
    positive(s.force_std, jet + "sensors.force_std");
    nonNegative(s.vibration_std_per_newton, jet + "sensors.vibration_std_per_newton");
    positive(s.force_saturation, jet + "sensors.force_saturation");
    positive(s.rpm_std, jet + "sensors.rpm_std");
    nonNegative(s.rpm_fit_std, jet + "sensors.rpm_fit_std");
  }
  if (!p.gravity_world.allFinite()) fail("gravity_world", "must be finite");
  positive(p.thrust_acceleration_noise_density, "thrust_acceleration_noise_density");
  nonNegative(p.bias_random_walk, "bias_random_walk");
  nonNegative(p.efficiency_random_walk, "efficiency_random_walk");
  positive(p.initial_thrust_std, "initial_thrust_std");
  positive(p.initial_thrust_rate_std, "initial_thrust_rate_std");
  positive(p.initial_bias_std, "initial_bias_std");
  positive(p.initial_efficiency_std, "initial_efficiency_std");
  positive(p.efficiency_reset_window, "efficiency_reset_window");
  positive(p.efficiency_reset_spread, "efficiency_reset_spread");
  positive(p.efficiency_reset_std, "efficiency_reset_std");
  nonNegative(p.efficiency_min_thrust, "efficiency_min_thrust");
  {
    std::ostringstream range;  // jet_model's plausible efficiencies: what the flight controller accepts
    range << "[" << jet_model::kThrustEfficiencyMin << ", " << jet_model::kThrustEfficiencyMax << "]";
    if (!(p.efficiency_min >= jet_model::kThrustEfficiencyMin && p.efficiency_min < jet_model::kThrustEfficiencyMax))
      fail("efficiency_min", "must be in " + range.str() + ", below its upper end");
    if (!(p.efficiency_max > p.efficiency_min && p.efficiency_max <= jet_model::kThrustEfficiencyMax))
      fail("efficiency_max", "must be in " + range.str() + ", above efficiency_min");
  }
  positive(p.force_gate_nis, "force_gate_nis");
  positive(p.rpm_gate_nis, "rpm_gate_nis");
  positive(p.rpm_timeout, "rpm_timeout");
  positive(p.force_torque_timeout, "force_torque_timeout");
  positive(p.max_prediction_step, "max_prediction_step");
  positive(p.max_thrust_std, "max_thrust_std");
  validate(p.ukf, 4);
}

double ThrustUkf::thrustFromWrench(const JetSensorParameters& s, const Vector3d& gravity_world,
                                   const ForceTorqueSample& f, bool compensate_inertial_force) {
  Vector3d specific = gravity_world;  // g - a: what the turbine mass "weighs" in the accelerating mount
  if (compensate_inertial_force && f.turbine_acceleration_world) specific -= *f.turbine_acceleration_world;
  const Vector3d load_sensor = s.turbine_mass * (f.sensor_orientation_world.conjugate() * specific);
  return s.jet_axis_sensor.dot(f.force - load_sensor);
}

void ThrustUkf::initialize(const ThrustUkfParameters& parameters, double start_time) {
  validate(parameters);
  if (!std::isfinite(start_time)) throw std::invalid_argument("thrust UKF: start_time is not finite");
  parameters_ = parameters;
  time_ = start_time;
  output_ = ThrustEstimate();
  output_.time = start_time;
  configured_ = true;
  for (int j = 0; j < kJetCount; ++j) resetJet(j);
}

void ThrustUkf::resetJet(int j) {
  checkJet(j);
  const Vec4 sd(parameters_.initial_thrust_std, parameters_.initial_thrust_rate_std, parameters_.initial_bias_std,
                parameters_.initial_efficiency_std);
  Jet& jet = jets_[j];
  jet.throttle = 0.0;
  jet.pending_ft.reset();
  jet.pending_rpm.reset();
  jet.gated_efficiencies.clear();
  jet.ukf.initialize(parameters_.ukf, Vec4(parameters_.jet_models[j].thrust_min, 0.0, 0.0, 1.0),
                     sd.cwiseAbs2().asDiagonal());
  jet.last_ft_used = jet.last_rpm_used = time_;
  const JetCounters counters = output_.jets[j].counters;  // the run's counts survive a relight
  publish(j, time_);
  output_.jets[j].counters = counters;
}

void ThrustUkf::checkJet(int jet) const {
  if (!configured_) throw std::logic_error("thrust UKF: used before initialize");
  if (jet < 0 || jet >= kJetCount)
    throw std::out_of_range("thrust UKF: jet index " + std::to_string(jet) + " out of range 0..3");
}

void ThrustUkf::setThrottle(int jet, double throttle) {
  checkJet(jet);
  if (!std::isfinite(throttle))
    throw std::invalid_argument("thrust UKF: throttle of jet " + std::to_string(jet) + " is not finite");
  jets_[jet].throttle = std::clamp(throttle, 0.0, parameters_.jet_models[jet].throttle_max);
}

void ThrustUkf::setForceTorque(int jet, const ForceTorqueSample& sample) {
  checkJet(jet);
  jets_[jet].pending_ft = sample;
}

void ThrustUkf::setRpm(int jet, const RpmSample& sample) {
  checkJet(jet);
  jets_[jet].pending_rpm = sample;
}

void ThrustUkf::advance(double now) {
  if (!configured_) throw std::logic_error("thrust UKF: advance before initialize");
  if (!std::isfinite(now)) throw std::invalid_argument("thrust UKF: advance time is not finite");
  const auto& p = parameters_;
  const double q = p.thrust_acceleration_noise_density * p.thrust_acceleration_noise_density;
  const double qb = p.bias_random_walk * p.bias_random_walk;
  const double qe = p.efficiency_random_walk * p.efficiency_random_walk;
  for (int j = 0; j < kJetCount; ++j) {
    Jet& jet = jets_[j];
    const auto& model = p.jet_models[j];
    double t = time_;
    while (now - t > 1e-12) {
      const double dt = std::min(now - t, p.max_prediction_step);
      Filter::Covariance Q = Filter::Covariance::Zero();
      Q(0, 0) = q * dt * dt * dt / 3.0;
      Q(0, 1) = Q(1, 0) = q * dt * dt / 2.0;
      Q(1, 1) = q * dt;
      Q(2, 2) = qb * dt;
      Q(3, 3) = qe * dt;
      const double u = jet.throttle;
      jet.ukf.predict(
          [&](const Vec4& x) {
            const jet_model::JetState y = jet_model::integrate(model, {x(0), x(1)}, u, dt);
            return Vec4(y.thrust, y.thrust_rate, x(2), x(3));
          },
          Q);
      t += dt;
    }
    fuse(j);
    publish(j, now);
  }
  time_ = std::max(time_, now);
  output_.time = now;
}

void ThrustUkf::fuse(int j) {
  Jet& jet = jets_[j];
  JetEstimate& o = output_.jets[j];
  const auto& p = parameters_;
  const auto& s = p.sensors[j];
  if (jet.pending_ft) {
    const ForceTorqueSample f = *jet.pending_ft;
    jet.pending_ft.reset();
    const bool finite = std::isfinite(f.stamp) && f.force.allFinite() && f.torque.allFinite() &&
                        f.sensor_orientation_world.coeffs().allFinite() && f.sensor_orientation_world.norm() > 0.5 &&
                        (!f.turbine_acceleration_world || f.turbine_acceleration_world->allFinite());
    if (!finite) {
      ++o.counters.force_torque_rejected_non_finite;
    } else if (f.force.cwiseAbs().maxCoeff() >= s.force_saturation) {
      ++o.counters.force_torque_saturated;
      o.force_torque_saturated = true;
    } else {
      o.force_torque_saturated = false;
      ForceTorqueSample normalized = f;
      normalized.sensor_orientation_world.normalize();
      const double z = thrustFromWrench(s, p.gravity_world, normalized, p.compensate_inertial_force);
      const double sigma = s.force_std + s.vibration_std_per_newton * std::max(0.0, jet.ukf.state()(0));
      const auto r = jet.ukf.update<EuclideanSpace<1>>([](const Vec4& x) { return Mat1(x(3) * x(0) + x(2)); }, Mat1(z),
                                                       Mat1(sigma * sigma), p.force_gate_nis);
      if (r.accepted()) {
        ++o.counters.force_torque_accepted;
        jet.last_ft_used = f.stamp;
        jet.gated_efficiencies.clear();
      } else {
        ++o.counters.force_torque_gated;
        considerEfficiencyReset(j, f.stamp, z);
      }
    }
  }
  if (jet.pending_rpm) {
    const RpmSample r = *jet.pending_rpm;
    jet.pending_rpm.reset();
    const auto& model = p.jet_models[j];
    if (!std::isfinite(r.stamp) || !std::isfinite(r.krpm) || r.krpm < 0.5 * model.idle_krpm || r.krpm > 250.0) {
      ++o.counters.rpm_rejected;
    } else {
      const double z = jet_model::thrustFromKrpm(model, r.krpm);
      const auto& a = model.rpm_to_thrust;
      const double slope = (3.0 * a[0] * r.krpm + 2.0 * a[1]) * r.krpm + a[2];  // dT/dr
      const double var = slope * slope * s.rpm_std * s.rpm_std + s.rpm_fit_std * s.rpm_fit_std;
      const auto u = jet.ukf.update<EuclideanSpace<1>>([](const Vec4& x) { return Mat1(x(0)); }, Mat1(z), Mat1(var),
                                                       p.rpm_gate_nis);
      if (u.accepted()) {
        ++o.counters.rpm_accepted;
        jet.last_rpm_used = r.stamp;
      } else {
        ++o.counters.rpm_gated;
      }
    }
  }
}

// A thrust lost at once (shaft at speed) puts the force-torque samples far
// outside the gate while the RPM still agrees with the model: the filter
// would never learn the step through its slow random walk. When every sample
// of the last efficiency_reset_window was gated and their implied efficiencies
// agree (a broken sensor's do not), the efficiency restarts at their mean.
void ThrustUkf::considerEfficiencyReset(int j, double stamp, double thrust_measured) {
  Jet& jet = jets_[j];
  const auto& p = parameters_;
  const Vec4& x = jet.ukf.state();
  const bool rpm_in_use = stamp - jet.last_rpm_used <= p.rpm_timeout;
  const double implied = x(0) > 0.0 ? (thrust_measured - x(2)) / x(0) : 0.0;
  if (!rpm_in_use || x(0) < p.efficiency_min_thrust || !(implied >= p.efficiency_min && implied <= p.efficiency_max)) {
    jet.gated_efficiencies.clear();
    return;
  }
  auto& g = jet.gated_efficiencies;
  g.emplace_back(stamp, implied);
  // Samples older than the window are not needed for the decision.
  while (g.size() > 1 && g[1].first <= stamp - p.efficiency_reset_window) g.erase(g.begin());
  if (g.size() < 3 || g.front().first > stamp - p.efficiency_reset_window) return;
  double mean = 0.0;
  for (const auto& [t, e] : g) mean += e;
  mean /= static_cast<double>(g.size());
  double var = 0.0;
  for (const auto& [t, e] : g) var += (e - mean) * (e - mean);
  var /= static_cast<double>(g.size() - 1);
  if (std::sqrt(var) > p.efficiency_reset_spread) return;
  Vec4 xr = x;
  xr(3) = mean;
  Filter::Covariance P = jet.ukf.covariance();
  P.row(3).setZero();
  P.col(3).setZero();
  P(3, 3) = p.efficiency_reset_std * p.efficiency_reset_std;
  jet.ukf.setState(xr, P);
  g.clear();
  ++output_.jets[j].counters.efficiency_resets;
}

void ThrustUkf::publish(int j, double now) {
  const Jet& jet = jets_[j];
  JetEstimate& o = output_.jets[j];
  const auto& p = parameters_;
  const Vec4& x = jet.ukf.state();
  const auto& P = jet.ukf.covariance();
  // Delivered thrust e T and its rate; variances to first order.
  o.thrust = x(3) * x(0);
  o.thrust_rate = x(3) * x(1);
  o.bias = x(2);
  o.efficiency = x(3);
  o.core_thrust = x(0);
  o.thrust_variance = x(3) * x(3) * P(0, 0) + x(0) * x(0) * P(3, 3) + 2.0 * x(3) * x(0) * P(0, 3);
  o.thrust_rate_variance = x(3) * x(3) * P(1, 1) + x(1) * x(1) * P(3, 3) + 2.0 * x(3) * x(1) * P(1, 3);
  o.bias_variance = P(2, 2);
  o.efficiency_variance = P(3, 3);
  const bool ft_lost = now - jet.last_ft_used > p.force_torque_timeout;
  const bool rpm_lost = now - jet.last_rpm_used > p.rpm_timeout;
  std::ostringstream why;
  if (!x.allFinite() || !P.allFinite() || !(std::sqrt(std::max(P(0, 0), 0.0)) <= p.max_thrust_std)) {
    o.health = EstimatorHealth::Failed;
    why << "diverged: thrust std " << std::sqrt(std::abs(P(0, 0))) << " N";
  } else if (ft_lost && rpm_lost) {
    o.health = EstimatorHealth::Failed;
    why << "no usable force-torque nor RPM: model-only prediction";
  } else if (ft_lost) {
    o.health = EstimatorHealth::Degraded;
    why << (o.force_torque_saturated ? "force-torque saturated" : "force-torque lost") << " for "
        << now - jet.last_ft_used << " s: model + RPM";
  } else if (rpm_lost) {
    o.health = EstimatorHealth::Degraded;
    why << "RPM lost for " << now - jet.last_rpm_used << " s: model + force-torque";
  } else {
    o.health = EstimatorHealth::Ok;
  }
  o.reason = why.str();
}

}  // namespace ironflight::estimation
