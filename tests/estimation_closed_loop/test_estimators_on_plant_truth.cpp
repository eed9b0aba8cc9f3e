// The estimator goals on the Simbody plant's truth, as bench_estimators scores
// them (estimator_scoring.hpp: the plant library stepped in lockstep with the
// filters, no DDS), asserted with the goals as limits: the figures repeat bit
// for bit, so a change that breaks one fails here. Step times are the
// benchmark's, not asserted.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "estimator_scoring.hpp"

using namespace ironflight::estimation_scoring;

namespace {

std::string sourcePath(const std::string& relative) {
  const char* d = std::getenv("IRONFLIGHT_SOURCE_DIR");
  return std::string(d ? d : ".") + "/" + relative;
}

Figures plantFigures(long seed) {
  const auto jets = ironflight::jet_model::loadJetModelParameters(sourcePath("models/ironflight-mk3/jets.yaml"));
  Scenario s = plantScenario(sourcePath("models/ironflight-mk3/plant.yaml"), 10.0, seed, jets, false);
  return score(s);
}

void expectGoalsMet(const Figures& f) {
  const EstimatorGoals goal;
  EXPECT_LE(f.position, goal.position_m);
  EXPECT_LE(f.orientation_deg, goal.orientation_deg);
  EXPECT_LE(f.velocity, goal.velocity_mps);
  EXPECT_LE(f.thrust_percent, goal.thrust_percent_of_peak);
  // Per sample: no jet is off by more than the per-jet RMSE goal (2.5 N), so
  // a transient the RMSE averages away (a start-up jolt taken as FT bias,
  // a wrong efficiency reset) fails too.
  EXPECT_LE(f.thrust_max_error, goal.thrust_percent_of_peak / 100.0 * kPeakThrust)
      << "jet " << f.thrust_max_error_jet << " at t = " << f.thrust_max_error_time << " s";
  EXPECT_EQ(f.base_health, "ok");
  EXPECT_TRUE(accuracyGoalsMet(f));
}

}  // namespace

TEST(EstimatorsOnPlantTruth, MeetTheAccuracyGoals) { expectGoalsMet(plantFigures(1)); }

TEST(EstimatorsOnPlantTruth, MeetTheAccuracyGoalsWithAnotherNoiseSeed) { expectGoalsMet(plantFigures(2)); }

TEST(EstimatorsOnPlantTruth, FiguresRepeatBitForBit) {
  const Figures a = plantFigures(3), b = plantFigures(3);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.orientation_deg, b.orientation_deg);
  EXPECT_EQ(a.velocity, b.velocity);
  EXPECT_EQ(a.thrust_percent, b.thrust_percent);
  EXPECT_EQ(a.thrust_max_error, b.thrust_max_error);
}

TEST(EstimatorsOnSyntheticTruth, MeetTheAccuracyGoals) {
  ironflight::estimation::SyntheticTruthParameters truth;
  truth.duration = 20.0;
  truth.jet_model = ironflight::jet_model::loadJetModelParameters(sourcePath("models/ironflight-mk3/jets.yaml"));
  Scenario s = syntheticScenario(truth);
  expectGoalsMet(score(s));
}
