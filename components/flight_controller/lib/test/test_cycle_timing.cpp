#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "ironflight/flight_control/cycle_timing.hpp"

using namespace ironflight::flight_control;

TEST(CycleTiming, ACycleEndingAfterTheNextDueTimeMissesItsDeadline) {
  CycleTiming t;
  t.initialize({0.005, 1.0, 100});
  t.recordCycle(0.000, 0.002);   // on time
  t.recordCycle(0.005, 0.010);   // exactly one period: still on time
  t.recordCycle(0.010, 0.0161);  // 6.1 ms late: missed
  EXPECT_EQ(t.getOutput().cycles, 3u);
  EXPECT_EQ(t.getOutput().deadline_misses, 1u);
  EXPECT_NEAR(t.getOutput().last_lateness, 0.0061, 1e-12);
  EXPECT_NEAR(t.getOutput().miss_ratio, 1.0 / 3.0, 1e-12);
}

TEST(CycleTiming, TheMissRatioForgetsCyclesOlderThanItsWindow) {
  CycleTiming t;
  t.initialize({0.005, 0.1, 100});                                          // 20 cycles
  for (int k = 0; k < 20; ++k) t.recordCycle(0.005 * k, 0.005 * k + 0.02);  // all late
  EXPECT_DOUBLE_EQ(t.getOutput().miss_ratio, 1.0);
  for (int k = 20; k < 30; ++k) t.recordCycle(0.005 * k, 0.005 * k);  // 10 on time
  EXPECT_NEAR(t.getOutput().miss_ratio, 0.5, 1e-12);
  for (int k = 30; k < 40; ++k) t.recordCycle(0.005 * k, 0.005 * k);
  EXPECT_DOUBLE_EQ(t.getOutput().miss_ratio, 0.0);
  EXPECT_EQ(t.getOutput().deadline_misses, 20u);  // the count is since initialize()
  EXPECT_NEAR(t.getOutput().max_lateness, 0.02, 1e-12);
}

TEST(CycleTiming, LatencyPercentilesAreNearestRankOverTheWindow) {
  CycleTiming t;
  t.initialize({0.005, 1.0, 100});
  for (int k = 1; k <= 100; ++k) t.recordLatency(0.001 * k);  // 1..100 ms
  EXPECT_NEAR(t.getOutput().latency_median, 0.050, 1e-12);
  EXPECT_NEAR(t.getOutput().latency_p99, 0.099, 1e-12);
  EXPECT_NEAR(t.getOutput().latency_max, 0.100, 1e-12);
  for (int k = 0; k < 100; ++k) t.recordLatency(0.002);  // the window now holds only these
  EXPECT_NEAR(t.getOutput().latency_median, 0.002, 1e-12);
  EXPECT_NEAR(t.getOutput().latency_p99, 0.002, 1e-12);
  EXPECT_NEAR(t.getOutput().latency_max, 0.100, 1e-12);
  t.recordLatency(std::nan(""));  // not a sample
  EXPECT_EQ(t.getOutput().latency_samples, 200u);
}

TEST(CycleTiming, BadParametersAreRefusedByName) {
  CycleTiming t;
  EXPECT_THROW(t.initialize({0.0, 1.0, 10}), std::invalid_argument);
  EXPECT_THROW(t.initialize({0.005, 0.001, 10}), std::invalid_argument);
  EXPECT_THROW(t.initialize({0.005, 1.0, 0}), std::invalid_argument);
  EXPECT_DOUBLE_EQ(nearestRankQuantile({}, 0.5), 0.0);
}
