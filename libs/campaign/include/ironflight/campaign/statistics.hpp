// Statistics of a campaign's results: a pass rate's confidence interval
// (Wilson score interval), percentiles (linear interpolation between closest
// ranks, numpy's default method) and the summary of one figure over the
// samples. Plain C++, no dependency.
#pragma once

#include <cstddef>
#include <vector>

namespace ironflight::campaign {

// z of a two-sided 95 % confidence interval of the normal distribution.
constexpr double kZ95 = 1.959963984540054;

struct Interval {
  double low = 0.0, high = 0.0;
};

// Wilson score interval of a binomial proportion: `successes` of `trials` at
// the confidence given by z (kZ95: 95 %). [0, 1] for zero trials.
Interval wilsonInterval(std::size_t successes, std::size_t trials, double z = kZ95);

// The p-th percentile (p in [0, 100]) of `sorted` (ascending, not empty):
// rank h = (n - 1) p / 100, value sorted[floor h] + (h - floor h)(sorted[floor h + 1] - sorted[floor h])
// (numpy.percentile's default, method="linear").
double percentileOfSorted(const std::vector<double>& sorted, double p);

// percentileOfSorted of a sorted copy of `values` (not empty).
double percentile(std::vector<double> values, double p);

struct FigureSummary {
  std::size_t count = 0;       // finite values summarised
  std::size_t non_finite = 0;  // NaN or infinite values left out
  double mean = 0.0;
  double std = 0.0;  // sample standard deviation (n - 1 in the denominator; 0 for one value)
  double min = 0.0, p50 = 0.0, p90 = 0.0, p99 = 0.0, max = 0.0;
};

// Count, mean, standard deviation, min, p50, p90, p99 and max of the finite
// values (all zero when there is none).
FigureSummary summarizeFigure(const std::vector<double>& values);

}  // namespace ironflight::campaign
