#include "ironflight/flight_control/cycle_timing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ironflight::flight_control {

void validate(const CycleTimingParameters& p) {
  if (!(p.period > 0.0) || !std::isfinite(p.period))
    throw std::invalid_argument("cycle timing: period must be > 0 s, got " + std::to_string(p.period));
  if (!(p.miss_window >= p.period) || !std::isfinite(p.miss_window))
    throw std::invalid_argument("cycle timing: miss_window must be >= period, got " + std::to_string(p.miss_window));
  if (p.latency_window == 0) throw std::invalid_argument("cycle timing: latency_window must be >= 1");
}

void CycleTiming::initialize(const CycleTimingParameters& parameters) {
  validate(parameters);
  parameters_ = parameters;
  output_ = {};
  cycles_.clear();
  window_misses_ = 0;
  latencies_.clear();
}

void CycleTiming::recordCycle(double scheduled, double ended) {
  const double lateness = std::isfinite(ended - scheduled) ? std::max(0.0, ended - scheduled) : 0.0;
  // Within a microsecond of the deadline is on time: the clock's own rounding.
  const bool missed = lateness > parameters_.period + 1e-6;
  ++output_.cycles;
  if (missed) ++output_.deadline_misses;
  output_.last_lateness = lateness;
  output_.max_lateness = std::max(output_.max_lateness, lateness);
  cycles_.emplace_back(scheduled, missed);
  if (missed) ++window_misses_;
  while (!cycles_.empty() &&
         cycles_.front().first <= scheduled - parameters_.miss_window +
                                      1e-9) {  // 1 ns: due times are multiples of a period in floating point
    if (cycles_.front().second) --window_misses_;
    cycles_.pop_front();
  }
  output_.miss_ratio = static_cast<double>(window_misses_) / static_cast<double>(cycles_.size());
}

void CycleTiming::recordLatency(double latency) {
  if (!std::isfinite(latency)) return;
  ++output_.latency_samples;
  output_.last_latency = latency;
  output_.latency_max = std::max(output_.latency_max, latency);
  latencies_.push_back(latency);
  while (latencies_.size() > parameters_.latency_window) latencies_.pop_front();
  output_.latency_median = nearestRankQuantile(latencies_, 0.5);
  output_.latency_p99 = nearestRankQuantile(latencies_, 0.99);
}

double nearestRankQuantile(std::deque<double> values, double q) {
  if (values.empty()) return 0.0;
  const auto n = values.size();
  const auto rank = static_cast<std::size_t>(std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(n)));
  const std::size_t index = rank == 0 ? 0 : rank - 1;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(index), values.end());
  return values[index];
}

}  // namespace ironflight::flight_control
