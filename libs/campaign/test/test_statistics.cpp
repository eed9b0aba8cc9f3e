// Campaign statistics against hand-computed values: Wilson score intervals
// (as published tables and statsmodels' proportion_confint(method="wilson")
// give them), percentiles as numpy.percentile's default (linear) gives them.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ironflight/campaign/statistics.hpp"

using namespace ironflight::campaign;

TEST(Wilson, EightOfTen) {
  // p = 0.8, z = 1.96: centre (0.8 + 0.19208) / 1.38416 = 0.71678, half 0.22647.
  const Interval i = wilsonInterval(8, 10);
  EXPECT_NEAR(i.low, 0.4901625, 1e-6);
  EXPECT_NEAR(i.high, 0.9433178, 1e-6);
}

TEST(Wilson, HalfOfHundred) {
  const Interval i = wilsonInterval(50, 100);
  EXPECT_NEAR(i.low, 0.4038315, 1e-6);
  EXPECT_NEAR(i.high, 0.5961685, 1e-6);
}

TEST(Wilson, AllAndNone) {
  // k = 0: [0, z^2 / (n + z^2)]; k = n: [n / (n + z^2), 1].
  const double z2 = kZ95 * kZ95;
  const Interval none = wilsonInterval(0, 10);
  EXPECT_DOUBLE_EQ(none.low, 0.0);
  EXPECT_NEAR(none.high, z2 / (10 + z2), 1e-12);  // 0.2775328
  EXPECT_NEAR(none.high, 0.2775328, 1e-6);
  const Interval all = wilsonInterval(10, 10);
  EXPECT_NEAR(all.low, 10 / (10 + z2), 1e-12);  // 0.7224672
  EXPECT_DOUBLE_EQ(all.high, 1.0);
}

TEST(Wilson, ZeroTrialsAndBadInput) {
  const Interval i = wilsonInterval(0, 0);
  EXPECT_EQ(i.low, 0.0);
  EXPECT_EQ(i.high, 1.0);
  EXPECT_THROW(wilsonInterval(3, 2), std::invalid_argument);
}

TEST(Percentile, LinearBetweenClosestRanks) {
  // numpy.percentile([3, 1, 4, 1, 5, 9, 2, 6], q): sorted 1 1 2 3 4 5 6 9, rank h = 7 q / 100.
  const std::vector<double> v = {3, 1, 4, 1, 5, 9, 2, 6};
  EXPECT_DOUBLE_EQ(percentile(v, 0), 1.0);
  EXPECT_DOUBLE_EQ(percentile(v, 25), 1.75);    // h = 1.75: 1 + 0.75 (2 - 1)
  EXPECT_DOUBLE_EQ(percentile(v, 50), 3.5);     // h = 3.5
  EXPECT_NEAR(percentile(v, 90), 6.9, 1e-12);   // h = 6.3: 6 + 0.3 (9 - 6)
  EXPECT_NEAR(percentile(v, 99), 8.79, 1e-12);  // h = 6.93
  EXPECT_DOUBLE_EQ(percentile(v, 100), 9.0);
  const std::vector<double> ten = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  EXPECT_DOUBLE_EQ(percentile(ten, 50), 5.5);
  EXPECT_NEAR(percentile(ten, 90), 9.1, 1e-12);
  EXPECT_NEAR(percentile(ten, 99), 9.91, 1e-12);
  EXPECT_DOUBLE_EQ(percentile({42.0}, 99), 42.0);
  EXPECT_THROW(percentile({}, 50), std::invalid_argument);
  EXPECT_THROW(percentile(ten, 101), std::invalid_argument);
}

TEST(FigureSummary, KnownList) {
  // Mean 5; squares 32, so the sample standard deviation is sqrt(32 / 7).
  const FigureSummary s = summarizeFigure({2, 4, 4, 4, 5, 5, 7, 9, std::numeric_limits<double>::quiet_NaN()});
  EXPECT_EQ(s.count, 8u);
  EXPECT_EQ(s.non_finite, 1u);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.std, std::sqrt(32.0 / 7.0), 1e-12);
  EXPECT_DOUBLE_EQ(s.min, 2.0);
  EXPECT_DOUBLE_EQ(s.max, 9.0);
  EXPECT_DOUBLE_EQ(s.p50, 4.5);     // h = 3.5 between 4 and 5
  EXPECT_NEAR(s.p90, 7.6, 1e-12);   // h = 6.3: 7 + 0.3 (9 - 7)
  EXPECT_NEAR(s.p99, 8.86, 1e-12);  // h = 6.93
}

TEST(FigureSummary, OneValueAndNone) {
  const FigureSummary one = summarizeFigure({1.5});
  EXPECT_EQ(one.count, 1u);
  EXPECT_EQ(one.std, 0.0);
  EXPECT_EQ(one.p99, 1.5);
  const FigureSummary none = summarizeFigure({});
  EXPECT_EQ(none.count, 0u);
  EXPECT_EQ(none.mean, 0.0);
}
