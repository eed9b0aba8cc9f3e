// Wind: a steady force plus gusts (a first-order random process per axis)
// plus the gust faults, applied at the wind link's origin.
#include "plant_impl.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace ironflight::plant {

void Plant::Impl::buildWind() {
  wind_frame = frameRef(p.wind.link, "wind.link");
  wind_period = detail::periodSteps(p.wind.update_rate, h, "wind.update_rate");
}

void Plant::Impl::windTick() {
  const auto& w = p.wind;
  if (w.gust_std <= 0.0) return;
  const double dt = static_cast<double>(wind_period) * h;
  const double a = std::exp(-dt / std::max(w.gust_time_constant, 1e-6));
  const double b = std::sqrt(1.0 - a * a);
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d sigma(w.gust_std, w.gust_std, w.gust_std * w.vertical_ratio);
  for (int i = 0; i < 3; ++i) gust(i) = a * gust(i) + b * sigma(i) * n(wind_rng);
}

void Plant::Impl::applyWindForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>* body_forces,
                                 Interaction* out) const {
  // Wind: steady + gusts + gust faults at the wind link origin.
  const Eigen::Vector3d wind = p.wind.steady_force + gust + gust_fault_force;
  if (out) out->wind = wind;
  if (body_forces && wind.squaredNorm() > 0.0) {
    mobod(wind_frame.body).applyForceToBodyPoint(s, wind_frame.body_from_frame.p(), toSimTK(wind), *body_forces);
  }
}

}  // namespace ironflight::plant
