// A first-order low-pass filter on a stream of timestamped samples: the math of
// example/AltitudeFilter, plain C++ that knows nothing of DDS or nodes (tested
// and reused on its own, as the project's libs/ are).
#pragma once

namespace altitude_filter {

struct LowPassOutput {
  double value = 0.0;  // filtered sample
  double rate = 0.0;   // d(value)/dt [unit/s]
};

class LowPassFilter {
 public:
  // time_constant_s > 0: the filter's step response reaches 63 % after that long.
  explicit LowPassFilter(double time_constant_s);
  // Takes the sample `x` taken at `t_s` [s]; the first sample initialises the filter. A sample not newer than the
  // previous one changes nothing.
  LowPassOutput update(double t_s, double x);
  // Forgets every sample.
  void reset();

 private:
  double tau_;
  bool initialized_ = false;
  double t_ = 0.0;
  LowPassOutput out_;
};

}  // namespace altitude_filter
