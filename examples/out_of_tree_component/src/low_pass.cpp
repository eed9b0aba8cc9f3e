#include "altitude_filter/low_pass.hpp"

#include <cmath>
#include <stdexcept>

namespace altitude_filter {

LowPassFilter::LowPassFilter(double time_constant_s) : tau_(time_constant_s) {
  if (!(time_constant_s > 0.0)) throw std::invalid_argument("time constant must be > 0");
}

LowPassOutput LowPassFilter::update(double t_s, double x) {
  if (!initialized_) {
    initialized_ = true;
    t_ = t_s;
    out_ = {x, 0.0};
    return out_;
  }
  const double dt = t_s - t_;
  if (dt <= 0.0) return out_;
  // Exact discretisation of dy/dt = (x - y) / tau for a sample held over dt (any dt is stable).
  const double alpha = 1.0 - std::exp(-dt / tau_);
  const double previous = out_.value;
  out_.value += alpha * (x - out_.value);
  out_.rate = (out_.value - previous) / dt;
  t_ = t_s;
  return out_;
}

void LowPassFilter::reset() {
  initialized_ = false;
  out_ = {};
}

}  // namespace altitude_filter
