// Scores the base pose UKF and the thrust UKF against a truth source, with no
// DDS: the Simbody plant library stepped in lockstep with the filters, or the
// synthetic generator. Shared by bench_estimators (figures and step times)
// and test_estimators_on_plant_truth (the accuracy goals as test limits), so
// both measure the same thing.
//
// Inputs:  a Scenario (truth source + the estimator parameters that match it).
// Output:  Figures: RMSEs after a settling time, the largest thrust error and
//          where it was, the median wall time of one estimator step.
//
// Plant scenario: the robot stands on the ground with the four jets running
// (start_running forced on) and modulated open loop (about 60-80 % of its
// weight carried by the jets): from 0.5 s the thrust ramps in 1 s to 110 N per
// jet, is modulated +-20 N (arms and chest in antiphase at 0.4 Hz) and the
// arm/chest split steps by +-15 N at 6 s. Sensors as plant.yaml says; the
// estimators get the sensor placement from the model (extrinsics, FT frames,
// turbine masses) and plant.yaml's noise figures; the FT sensor orientation
// in world is the model's kinematics. Lockstep makes the figures (not the
// step times) repeatable bit for bit.
#pragma once

#include <memory>
#include <string>

#include "ironflight/estimation/base_pose_ukf.hpp"
#include "ironflight/estimation/synthetic_truth.hpp"
#include "ironflight/estimation/thrust_ukf.hpp"
#include "ironflight/jet_model/jet_model.hpp"

namespace ironflight::estimation_scoring {

// The estimator goals (docs/estimation.md): RMSEs and the step budget.
struct EstimatorGoals {
  double position_m = 0.01;
  double orientation_deg = 0.5;
  double velocity_mps = 0.02;
  double thrust_percent_of_peak = 1.0;  // of kPeakThrust
  double step_us = 20.0;
};
constexpr double kPeakThrust = 250.0;  // [N] JetCat P250 rating

// One scored run: a truth source and the estimator parameters that match it.
struct Scenario {
  std::unique_ptr<estimation::TruthSource> source;
  estimation::BasePoseUkfParameters base;
  estimation::ThrustUkfParameters thrust;
  double duration = 0.0;
};

struct Figures {
  double position = 0.0, orientation_deg = 0.0, velocity = 0.0, thrust_percent = 0.0;  // RMSEs
  double thrust_max_error = 0.0, thrust_max_error_time = 0.0;  // [N], [s]: largest per-jet error
  int thrust_max_error_jet = 0;
  double base_step = 0.0, base_step_camera = 0.0, base_step_imu_only = 0.0, thrust_step = 0.0;  // [us] medians
  std::string base_health;                                                                      // at the end of the run
};

// Figures leave out the first base_settle (1 s) and thrust_settle (0.5 s).
Figures score(Scenario& scenario);

bool accuracyGoalsMet(const Figures& f, const EstimatorGoals& goals = {});
bool stepGoalsMet(const Figures& f, const EstimatorGoals& goals = {});

// The plant scenario above. `config`: a plant.yaml; seed < 0 keeps the file's.
// held_throttle: give the thrust UKF the throttle the ECUs hold (sampled at
// 10 Hz) instead of the command, to measure what the sample-and-hold costs.
Scenario plantScenario(const std::string& config, double duration, long seed,
                       const jet_model::JetModelParameters& jet_model, bool held_throttle);

Scenario syntheticScenario(const estimation::SyntheticTruthParameters& truth);

}  // namespace ironflight::estimation_scoring
