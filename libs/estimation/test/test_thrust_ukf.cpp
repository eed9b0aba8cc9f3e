// Thrust UKF on the jet_model truth: accuracy on a take-off throttle profile,
// wrench compensation, force-torque saturation, RPM dropout, NaN rejection.
#include "estimation_test_helpers.hpp"
#include "ironflight/estimation/thrust_ukf.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cmath>
#include <functional>
#include <random>

using namespace ironflight::estimation;
using namespace ironflight::estimation::testing;

namespace {

constexpr double kPeakThrust = 250.0;  // [N] P250 rating: the 1% reference

struct ThrustRunStats {
  std::array<double, kJetCount> rmse{};
  double overall_rmse = 0.0;
  double max_error = 0.0;
  double rate_rmse = 0.0;
  ThrustEstimate last;
};

ThrustRunStats runThrust(const SyntheticTruthParameters& truth, const ThrustUkfParameters& parameters,
                         const std::function<void(TruthFrame&)>& tamper = {},
                         const std::function<void(const TruthFrame&, const ThrustEstimate&)>& observe = {},
                         double settle_time = 0.5) {
  SyntheticTruthSource source(truth);
  ThrustUkf ukf;
  ukf.initialize(parameters, 0.0);
  TruthFrame f;
  ThrustRunStats s;
  std::array<double, kJetCount> sum{};
  double rate_sum = 0.0;
  long n = 0;
  while (source.next(f)) {
    if (tamper) tamper(f);
    for (int j = 0; j < kJetCount; ++j) {
      if (f.force_torque[j]) ukf.setForceTorque(j, *f.force_torque[j]);
      if (f.rpm[j]) ukf.setRpm(j, *f.rpm[j]);
    }
    ukf.advance(f.time);
    for (int j = 0; j < kJetCount; ++j) ukf.setThrottle(j, f.throttle[j]);
    const ThrustEstimate& o = ukf.getOutput();
    if (observe) observe(f, o);
    if (f.time < settle_time) continue;
    ++n;
    for (int j = 0; j < kJetCount; ++j) {
      const double e = o.jets[j].thrust - f.jets[j].thrust;
      sum[j] += e * e;
      s.max_error = std::max(s.max_error, std::abs(e));
      const double er = o.jets[j].thrust_rate - f.jets[j].thrust_rate;
      rate_sum += er * er;
    }
  }
  double total = 0.0;
  for (int j = 0; j < kJetCount; ++j) {
    s.rmse[j] = std::sqrt(sum[j] / n);
    total += sum[j];
  }
  s.overall_rmse = std::sqrt(total / (n * kJetCount));
  s.rate_rmse = std::sqrt(rate_sum / (n * kJetCount));
  s.last = ukf.getOutput();
  return s;
}

}  // namespace

TEST(ThrustUkf, WrenchCompensationRecoversThrust) {
  JetSensorParameters s;
  s.turbine_mass = 2.8;
  s.jet_axis_sensor = Eigen::Vector3d(0.0, 0.6, 0.8);
  const Eigen::Vector3d g(0.0, 0.0, -9.80665);
  ForceTorqueSample f;
  f.sensor_orientation_world = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Vector3d a(1.0, -2.0, 3.0);
  f.turbine_acceleration_world = a;
  const double thrust = 123.0;
  f.force = thrust * s.jet_axis_sensor + s.turbine_mass * (f.sensor_orientation_world.conjugate() * (g - a));
  EXPECT_NEAR(ThrustUkf::thrustFromWrench(s, g, f, true), thrust, 1e-9);
  // Ignoring the inertial force leaves m a along the axis as an error.
  const double expected_error = -s.turbine_mass * s.jet_axis_sensor.dot(f.sensor_orientation_world.conjugate() * a);
  EXPECT_NEAR(ThrustUkf::thrustFromWrench(s, g, f, false) - thrust, expected_error, 1e-9);
}

TEST(ThrustUkf, TakeOffProfileRmseBelowOnePercentOfPeak) {
  const auto truth = defaultTruth(20.0);
  int not_ok = 0;
  double max_normalized = 0.0;
  const auto s = runThrust(truth, thrustParametersFor(truth), {}, [&](const TruthFrame& f, const ThrustEstimate& o) {
    for (int j = 0; j < kJetCount; ++j) {
      not_ok += o.jets[j].health != EstimatorHealth::Ok;
      if (f.time > 0.5)
        max_normalized = std::max(max_normalized,
                                  std::abs(o.jets[j].thrust - f.jets[j].thrust) / std::sqrt(o.jets[j].thrust_variance));
    }
  });
  std::printf("thrust rmse per jet [N]: %.3f %.3f %.3f %.3f, max error %.3f N, rate rmse %.3f N/s\n", s.rmse[0],
              s.rmse[1], s.rmse[2], s.rmse[3], s.max_error, s.rate_rmse);
  for (int j = 0; j < kJetCount; ++j) EXPECT_LT(s.rmse[j], 0.01 * kPeakThrust) << "jet " << j;
  EXPECT_LT(s.max_error, 0.04 * kPeakThrust);
  EXPECT_LT(s.rate_rmse, 15.0);  // [N/s] thrust rate is tracked too
  EXPECT_EQ(not_ok, 0);
  EXPECT_LT(max_normalized, 6.0) << "reported variance far too small";
  // The force-torque bias is observable thanks to the RPM.
  for (int j = 0; j < kJetCount; ++j)
    EXPECT_NEAR(s.last.jets[j].bias, truth.sensors.force_bias_along_axis[j], 1.0) << "jet " << j;
}

// The simulated turbines respond 8% more strongly to the throttle than the
// estimator's model: the measurements must carry the estimate.
TEST(ThrustUkf, ToleratesJetModelError) {
  auto truth = defaultTruth(20.0);
  truth.jet_model_input_gain_error = 0.08;
  const auto s = runThrust(truth, thrustParametersFor(truth));
  std::printf("thrust rmse with 8%% model gain error: %.3f N\n", s.overall_rmse);
  for (int j = 0; j < kJetCount; ++j) EXPECT_LT(s.rmse[j], 0.01 * kPeakThrust) << "jet " << j;
  // Without the RPM the force-torque bias cannot be told from thrust: worse.
  SyntheticTruthParameters no_rpm = defaultTruth(20.0);
  no_rpm.jet_model_input_gain_error = 0.08;
  for (int j = 0; j < kJetCount; ++j) no_rpm.sensors.rpm_dropouts.push_back({j, {0.0, 100.0}});
  const auto r = runThrust(no_rpm, thrustParametersFor(no_rpm));
  EXPECT_GT(r.overall_rmse, s.overall_rmse) << "RPM must help";
}

TEST(ThrustUkf, SaturatedForceTorqueIsFlaggedAndNotUsed) {
  auto truth = defaultTruth(16.0);
  truth.sensors.force_range = 150.0;  // below the jetpack's hover thrust: readings clip
  const auto flagged_parameters = thrustParametersFor(truth);
  auto blind_parameters = flagged_parameters;
  for (auto& s : blind_parameters.sensors) s.force_saturation = 1e6;  // trusts clipped readings
  bool saturated_reported = false;
  std::string reason;
  const auto flagged = runThrust(truth, flagged_parameters, {}, [&](const TruthFrame&, const ThrustEstimate& o) {
    if (o.jets[2].force_torque_saturated && o.jets[2].health == EstimatorHealth::Degraded) {
      saturated_reported = true;
      reason = o.jets[2].reason;
    }
  });
  const auto blind = runThrust(truth, blind_parameters);
  std::printf("jet 2 rmse: saturation flagged %.3f N, clipped readings trusted %.3f N (%ld saturated samples)\n",
              flagged.rmse[2], blind.rmse[2], flagged.last.jets[2].counters.force_torque_saturated);
  EXPECT_GT(flagged.last.jets[2].counters.force_torque_saturated, 100);
  EXPECT_TRUE(saturated_reported);
  EXPECT_NE(reason.find("saturated"), std::string::npos) << reason;
  EXPECT_LT(flagged.rmse[2], 0.01 * kPeakThrust);
  EXPECT_LT(flagged.rmse[2], blind.rmse[2]);
}

TEST(ThrustUkf, RpmDropoutFallsBackOnModelAndForceTorque) {
  auto truth = defaultTruth(16.0);
  truth.sensors.rpm_dropouts = {{1, {8.0, 13.0}}};
  bool degraded_seen = false;
  std::string reason;
  EstimatorHealth health_after = EstimatorHealth::Failed;
  double max_error_dropout = 0.0;
  const auto s = runThrust(truth, thrustParametersFor(truth), {}, [&](const TruthFrame& f, const ThrustEstimate& o) {
    if (f.time > 8.2 && f.time < 13.0) {
      degraded_seen |= o.jets[1].health == EstimatorHealth::Degraded;
      reason = o.jets[1].reason;
      max_error_dropout = std::max(max_error_dropout, std::abs(o.jets[1].thrust - f.jets[1].thrust));
      EXPECT_EQ(o.jets[0].health, EstimatorHealth::Ok);
    }
    if (f.time > 13.5) health_after = o.jets[1].health;
  });
  EXPECT_TRUE(degraded_seen);
  EXPECT_NE(reason.find("RPM lost"), std::string::npos) << reason;
  EXPECT_EQ(health_after, EstimatorHealth::Ok);
  EXPECT_LT(max_error_dropout, 0.04 * kPeakThrust);
  EXPECT_LT(s.rmse[1], 0.01 * kPeakThrust);
}

TEST(ThrustUkf, RejectsNonFiniteSamplesAndFailsWithoutMeasurements) {
  auto truth = defaultTruth(6.0);
  long injected = 0;
  EstimatorHealth health3 = EstimatorHealth::Ok;
  std::string reason3;
  const auto s = runThrust(
      truth, thrustParametersFor(truth),
      [&](TruthFrame& f) {
        const long k = std::lround(f.time * 400.0);
        if (k % 50 == 0 && f.force_torque[0]) {
          f.force_torque[0]->force.z() = std::nan("");
          if (f.rpm[0]) f.rpm[0]->krpm = INFINITY;
          ++injected;
        }
        if (f.time > 4.0) {  // jet 3 loses both sensors
          f.force_torque[3].reset();
          f.rpm[3].reset();
        }
      },
      [&](const TruthFrame&, const ThrustEstimate& o) {
        health3 = o.jets[3].health;
        reason3 = o.jets[3].reason;
      });
  EXPECT_EQ(s.last.jets[0].counters.force_torque_rejected_non_finite, injected);
  EXPECT_EQ(s.last.jets[0].counters.rpm_rejected, injected);
  EXPECT_LT(s.rmse[0], 0.01 * kPeakThrust);
  EXPECT_EQ(health3, EstimatorHealth::Failed);
  EXPECT_NE(reason3.find("model-only"), std::string::npos) << reason3;
  EXPECT_GT(s.last.jets[3].thrust_variance, s.last.jets[2].thrust_variance);
}

TEST(ThrustUkf, ValidatesInputsAndParameters) {
  auto truth = defaultTruth(1.0);
  auto p = thrustParametersFor(truth);
  p.sensors[2].jet_axis_sensor = Eigen::Vector3d(0.0, 0.0, 2.0);
  try {
    validate(p);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("jet 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("jet_axis_sensor"), std::string::npos) << e.what();
  }
  // The reset range must lie within the efficiencies the flight controller accepts.
  auto wide = thrustParametersFor(truth);
  wide.efficiency_max = ironflight::jet_model::kThrustEfficiencyMax + 0.3;
  try {
    validate(wide);
    FAIL() << "efficiency_max beyond the plausible range was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("efficiency_max"), std::string::npos) << e.what();
  }
  ThrustUkf ukf;
  ukf.initialize(thrustParametersFor(truth));
  EXPECT_THROW(ukf.setThrottle(4, 10.0), std::out_of_range);
  EXPECT_THROW(ukf.setThrottle(0, std::nan("")), std::invalid_argument);
}

TEST(ThrustUkf, ResetJetStartsThatJetAfreshAtIdleAndKeepsTheOthers) {
  // A jet whose force-torque readings were 12 N low for 10 s (a turbine still
  // spooling up reads nearly nothing while the model already expects idle)
  // has learned a bias; resetJet forgets it, the other jets keep theirs.
  auto truth = defaultTruth(10.0);
  const auto parameters = thrustParametersFor(truth);
  SyntheticTruthSource source(truth);
  ThrustUkf ukf;
  ukf.initialize(parameters, 0.0);
  TruthFrame f;
  while (source.next(f)) {
    for (int j = 0; j < kJetCount; ++j) {
      if (f.force_torque[j]) {
        auto s = *f.force_torque[j];
        s.force += 12.0 * parameters.sensors[j].jet_axis_sensor * -1.0;
        ukf.setForceTorque(j, s);
      }
    }
    ukf.advance(f.time);
    for (int j = 0; j < kJetCount; ++j) ukf.setThrottle(j, f.throttle[j]);
  }
  const ThrustEstimate before = ukf.getOutput();
  ASSERT_LT(before.jets[0].bias, -3.0) << "no bias was learned: the test shows nothing";
  ukf.resetJet(0);
  const ThrustEstimate& after = ukf.getOutput();
  EXPECT_DOUBLE_EQ(after.jets[0].thrust, parameters.jet_models[0].thrust_min);
  EXPECT_DOUBLE_EQ(after.jets[0].bias, 0.0);
  EXPECT_DOUBLE_EQ(after.jets[0].thrust_rate, 0.0);
  EXPECT_NEAR(std::sqrt(after.jets[0].bias_variance), parameters.initial_bias_std, 1e-12);
  EXPECT_EQ(after.jets[0].counters.force_torque_accepted, before.jets[0].counters.force_torque_accepted);
  EXPECT_DOUBLE_EQ(after.jets[1].bias, before.jets[1].bias);
  EXPECT_DOUBLE_EQ(after.jets[1].thrust, before.jets[1].thrust);
  EXPECT_THROW(ukf.resetJet(4), std::out_of_range);
}

namespace {
// A thrust lost at once on jet 0 with its shaft at speed (a damaged nozzle):
// from t_loss on the force-torque sensor sees (1 - loss_factor) of the thrust
// fade away with the plant's 0.1 s time constant; the RPM still reads the core.
struct ThrustLossTamper {
  double t_loss = 10.0;
  double efficiency = 0.7;
  Eigen::Vector3d axis_sensor = Eigen::Vector3d::UnitZ();
  double factorAt(double t) const {
    return t < t_loss ? 1.0 : efficiency + (1.0 - efficiency) * std::exp(-(t - t_loss) / 0.1);
  }
  void operator()(TruthFrame& f) const {
    const double e = factorAt(f.time);
    if (e == 1.0) return;
    if (f.force_torque[0]) f.force_torque[0]->force -= (1.0 - e) * f.jets[0].thrust * axis_sensor;
    f.jets[0].thrust *= e;  // the truth the estimate is judged against: the delivered thrust
    f.jets[0].thrust_rate *= e;
  }
};
}  // namespace

TEST(ThrustUkf, ThrustLossWithTheShaftAtSpeedIsLearnedAsAnEfficiency) {
  const auto truth = defaultTruth(20.0);
  ThrustLossTamper loss;
  loss.axis_sensor = truth.sensors.jet_axis_sensor.normalized();
  double t_converged = -1.0;
  const auto s =
      runThrust(truth, thrustParametersFor(truth), std::ref(loss), [&](const TruthFrame& f, const ThrustEstimate& o) {
        if (f.time < loss.t_loss) {
          for (int j = 0; j < kJetCount; ++j)
            EXPECT_NEAR(o.jets[j].efficiency, 1.0, 0.02) << "jet " << j << " t=" << f.time;
          return;
        }
        const bool close = std::abs(o.jets[0].thrust - f.jets[0].thrust) < 0.03 * f.jets[0].thrust;
        if (close && t_converged < 0.0) t_converged = f.time;
        if (!close) t_converged = -1.0;
      });
  std::printf(
      "30%% thrust loss on jet 0: efficiency %.4f (std %.4f), %ld reset(s), within 3%% of the delivered "
      "thrust from %.3f s after the loss on; rmse per jet [N]: %.3f %.3f %.3f %.3f\n",
      s.last.jets[0].efficiency, std::sqrt(s.last.jets[0].efficiency_variance),
      s.last.jets[0].counters.efficiency_resets, t_converged - loss.t_loss, s.rmse[0], s.rmse[1], s.rmse[2], s.rmse[3]);
  EXPECT_NEAR(s.last.jets[0].efficiency, loss.efficiency, 0.02);
  EXPECT_GE(s.last.jets[0].counters.efficiency_resets, 1);
  ASSERT_GT(t_converged, 0.0) << "the estimate never settled on the delivered thrust";
  EXPECT_LT(t_converged - loss.t_loss, 0.6) << "within 0.6 s of the loss";
  EXPECT_NEAR(s.last.jets[0].core_thrust / s.last.jets[0].thrust, 1.0 / loss.efficiency, 0.03);
  for (int j = 1; j < kJetCount; ++j) {
    EXPECT_EQ(s.last.jets[j].counters.efficiency_resets, 0) << "jet " << j;
    EXPECT_NEAR(s.last.jets[j].efficiency, 1.0, 0.02) << "jet " << j;
    EXPECT_LT(s.rmse[j], 0.01 * kPeakThrust) << "jet " << j;
  }
  EXPECT_EQ(s.last.jets[0].health, EstimatorHealth::Ok);
}

TEST(ThrustUkf, GarbageForceTorqueDoesNotResetTheEfficiency) {
  // A broken sensor's readings do not agree with each other: no efficiency
  // reset, the RPM carries the estimate.
  const auto truth = defaultTruth(16.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> garbage(-400.0, 400.0);
  const auto s = runThrust(truth, thrustParametersFor(truth), [&](TruthFrame& f) {
    if (f.time >= 8.0 && f.force_torque[0])
      f.force_torque[0]->force = Eigen::Vector3d(garbage(rng), garbage(rng), garbage(rng));
  });
  EXPECT_EQ(s.last.jets[0].counters.efficiency_resets, 0);
  EXPECT_NEAR(s.last.jets[0].efficiency, 1.0, 0.05);
  EXPECT_LT(s.rmse[0], 0.02 * kPeakThrust);
}
