// Timing of a periodic control loop on the robot's clock: deadline misses of
// each cycle and the end-to-end latency from a sensor sample to the command
// it produced (median and 99th percentile).
//
// Inputs: recordCycle(scheduled, ended) once per cycle (the time the cycle
// was due and the time its commands went out, node clock [s]);
// recordLatency(latency) once per command (command time minus the stamp of
// the oldest sensor sample behind it [s]).
// Output: CycleTimingOutput (counts since initialize(), miss ratio over the
// last `miss_window` seconds of cycles, latency percentiles over the last
// `latency_window` commands).
//
// A cycle misses its deadline when it ends later than one period after it was
// due: the next cycle could not start on time. On simulated time in lockstep
// the clock stands still while a node works, so no cycle ever misses there;
// the figures mean something in wall-clock mode (lockstep off), as on the
// robot.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>

namespace ironflight::flight_control {

struct CycleTimingParameters {
  double period = 0.005;             // [s] the loop's period: the deadline after the due time
  double miss_window = 1.0;          // [s] of due times the miss ratio looks at
  std::size_t latency_window = 600;  // commands the latency percentiles look at
};
// Throws std::invalid_argument naming the bad field.
void validate(const CycleTimingParameters& p);

struct CycleTimingOutput {
  std::uint64_t cycles = 0;
  std::uint64_t deadline_misses = 0;
  double last_lateness = 0.0;  // [s] ended - scheduled of the last cycle
  double max_lateness = 0.0;   // [s] since initialize()
  double miss_ratio = 0.0;     // [-] missed / cycles over the last miss_window
  std::uint64_t latency_samples = 0;
  double last_latency = 0.0;    // [s]
  double latency_median = 0.0;  // [s] over the window (0 before the first sample)
  double latency_p99 = 0.0;     // [s]
  double latency_max = 0.0;     // [s] since initialize()
};

class CycleTiming {
 public:
  // Validates (throws std::invalid_argument naming the field) and clears every count and window.
  void initialize(const CycleTimingParameters& parameters);
  // Non-finite or negative-duration inputs are counted as they come: a cycle
  // that ended before it was due has lateness 0.
  void recordCycle(double scheduled, double ended);
  // One command's latency [s]; a non-finite one is ignored.
  void recordLatency(double latency);
  // The figures so far (all zero before the first record) and the parameters of initialize().
  const CycleTimingOutput& getOutput() const { return output_; }
  const CycleTimingParameters& parameters() const { return parameters_; }

 private:
  CycleTimingParameters parameters_;
  CycleTimingOutput output_;
  std::deque<std::pair<double, bool>> cycles_;  // (scheduled, missed) within miss_window
  std::size_t window_misses_ = 0;
  std::deque<double> latencies_;
};

// The q-quantile (0..1) of `values` by the nearest-rank method; 0 when empty.
double nearestRankQuantile(std::deque<double> values, double q);

}  // namespace ironflight::flight_control
