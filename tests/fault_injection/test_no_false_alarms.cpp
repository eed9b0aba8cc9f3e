// No false alarms (issue 6): the nominal short flight (launch_configs/
// takeoff_hover_short.yaml: spool-up, 10 s alpha ramp, 5 s climb, then
// kHoverSeconds of the hover) flown with plant noise seeds other than the
// launch config's, one after the other in forked children (fault_rig.hpp),
// must fire no supervisor action and never have jet control shut the jets
// down. 20 seeds, in four ctest shards (tests/fault_injection/CMakeLists.txt).
// Each seed prints every rule's closest approach to its threshold
// (safety::RuleStatus::peak). The matrix's `nominal` cells fly seed 1.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "fault_rig.hpp"

using namespace ironflight::fault_injection;

namespace {

constexpr double kHoverSeconds = 1.5;  // [s] of hover after the climb

Scenario nominalFlight() {
  for (auto s : matrix()) {
    if (s.name != "nominal@hover") continue;
    s.offset = 0.0;  // the "fault" (none) at the hover start: nothing may fire from t = 0 on
    s.observe = kHoverSeconds;
    return s;
  }
  throw std::runtime_error("no nominal@hover cell in the matrix");
}

class NoFalseAlarm : public ::testing::TestWithParam<long> {};

}  // namespace

TEST_P(NoFalseAlarm, NominalFlightFiresNothing) {
  const long seed = GetParam();
  const Scenario s = nominalFlight();
  RigOptions o;
  o.seed = seed;
  const Result r = runScenarioIsolated(s, o);
  std::cout << "seed " << seed << ": " << tableRow(r, s) << "\n"
            << r.log << "\nwall " << r.wall_seconds << " s, simulated " << r.sim_end << " s; ground truth: base max "
            << std::setprecision(3) << r.max_horizontal << " m from the crane axis, max height " << r.max_height
            << " m, max rope tension " << r.max_tension << " N" << std::endl;
  // Closest approach of each rule to its threshold, nearest first.
  auto approaches = r.approaches;
  const auto ratio = [](const Result::Approach& a) {
    return a.threshold > 0 && std::isfinite(a.peak) ? a.peak / a.threshold : -1.0;
  };
  std::stable_sort(approaches.begin(), approaches.end(),
                   [&](const auto& a, const auto& b) { return ratio(a) > ratio(b); });
  for (const auto& a : approaches) {
    std::ostringstream line;
    line << std::fixed << std::setprecision(3) << "[ figure ] seed " << seed << " " << a.rule << ": peak " << a.peak
         << " / threshold " << a.threshold;
    if (ratio(a) >= 0) line << " (" << std::setprecision(0) << 100.0 * ratio(a) << " %)";
    if (std::isfinite(a.peak)) line << std::setprecision(3) << " at t=" << a.peak_time << " s";
    std::cout << line.str() << "\n";
  }
  std::cout << std::flush;

  ASSERT_TRUE(r.ran) << r.not_run;
  for (const auto& f : r.failures) ADD_FAILURE() << "seed " << seed << ": " << f;
  EXPECT_TRUE(r.response.empty()) << "false alarm: " << r.response << " (" << r.response_action << ")";
  EXPECT_TRUE(r.fired.empty()) << "a rule fired: " << r.fired.front();
  EXPECT_EQ(r.end_state, "flying");
  EXPECT_TRUE(r.pass);
  // The flight got through the climb into the hover (the window ran to its end).
  EXPECT_GE(r.fault_time, 0.0);
  EXPECT_GE(r.sim_end, r.fault_time + kHoverSeconds - 0.05);
  // The margins above come from the supervisor of this run.
  ASSERT_FALSE(r.approaches.empty()) << "no rule states from the supervisor";
  bool orientation = false;
  for (const auto& a : r.approaches)
    orientation = orientation || (a.rule == "orientation_error" && std::isfinite(a.peak));
  EXPECT_TRUE(orientation) << "orientation_error was never evaluated";
}

// 20 seeds (2..21): the launch config's seed 1 is the matrix's nominal cells.
INSTANTIATE_TEST_SUITE_P(Seeds, NoFalseAlarm, ::testing::Range(2L, 22L),
                         [](const ::testing::TestParamInfo<long>& info) {
                           return "seed" + std::to_string(info.param);
                         });
