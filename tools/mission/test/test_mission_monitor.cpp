// MissionMonitor statistics and conditions from synthetic time-stamped samples
// delivered out of order (ground truth ahead of the reference), as on the graph.
#include <gtest/gtest.h>

#include <cmath>

#include "ironflight/mission/mission_monitor.hpp"
#include "ironflight/mission/mission_summary.hpp"
#include "ironflight/jet_model/turbine_state.hpp"

using namespace ironflight::mission;

namespace {

using ironflight::jet_model::TurbineState;
// The telemetry byte of a turbine state.
constexpr std::uint8_t jetByte(TurbineState s) { return ironflight::jet_model::toTelemetryByte(s); }

// Reference: linear in time (so interpolation between its 200 Hz samples is exact).
Eigen::Vector3d refCom(double t) { return {0.05 * t, -0.02 * t, 0.60 + 0.08 * t}; }
Eigen::Quaterniond refQ(double t) { return Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * t, Eigen::Vector3d::UnitZ())); }
// Ground truth = reference + known errors.
Eigen::Vector3d comError(double t) { return {0.01, 0.004 * std::sin(3.0 * t), 0.03 * std::sin(1.3 * t)}; }
double tiltRad(double t) { return (4.0 * M_PI / 180.0) * std::sin(0.7 * t) * std::sin(0.7 * t); }
Eigen::Vector3d gtCom(double t) { return refCom(t) + comError(t); }
Eigen::Quaterniond gtQ(double t) {
  return refQ(t) * Eigen::Quaterniond(Eigen::AngleAxisd(tiltRad(t), Eigen::Vector3d::UnitX()));
}

constexpr int kEndMs = 10000;  // 10 s
constexpr int kRefLagMs = 12;  // the reference arrives 12 ms after the ground truth of the same time

void feed(MissionMonitor& m) {
  m.addReference(0.0, refCom(0.0), refQ(0.0), 0.0, 2);
  for (int k = 0; k <= kEndMs; ++k) {
    const double t = k * 1e-3;
    m.setClock(t);
    m.addGroundTruthCom(t, gtCom(t));
    m.addGroundTruthBase(t, gtQ(t));
    const int r = k - kRefLagMs;
    if (r > 0 && r % 5 == 0) m.addReference(r * 1e-3, refCom(r * 1e-3), refQ(r * 1e-3), r * 1e-4, 3);
  }
  for (int r = kEndMs - kRefLagMs + 1; r <= kEndMs; ++r)
    if (r % 5 == 0) m.addReference(r * 1e-3, refCom(r * 1e-3), refQ(r * 1e-3), 1.0, 5);
}

}  // namespace

TEST(MissionMonitor, TrackingErrorsAgainstTheInterpolatedReference) {
  MissionMonitor m(0.05);
  feed(m);
  const FlightStatistics s = m.statistics();

  // Expected figures straight from the error model.
  Eigen::Vector3d sq = Eigen::Vector3d::Zero(), mx = Eigen::Vector3d::Zero();
  double max_tilt = 0.0, airborne = 0.0;
  const double z0 = gtCom(0.0).z();
  for (int k = 0; k <= kEndMs; ++k) {
    const Eigen::Vector3d e = comError(k * 1e-3);
    sq += e.cwiseProduct(e);
    mx = mx.cwiseMax(e.cwiseAbs());
    max_tilt = std::max(max_tilt, tiltRad(k * 1e-3) * 180.0 / M_PI);
    if (k > 0 && gtCom(k * 1e-3).z() > z0 + 0.05 && gtCom((k - 1) * 1e-3).z() > z0 + 0.05) airborne += 1e-3;
  }
  const Eigen::Vector3d rmse = (sq / (kEndMs + 1)).cwiseSqrt();

  EXPECT_EQ(s.tracked_samples, static_cast<std::size_t>(kEndMs + 1));
  EXPECT_EQ(s.attitude_samples, static_cast<std::size_t>(kEndMs + 1));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(s.com_rmse[i], rmse[i], 1e-9) << "axis " << i;
    EXPECT_NEAR(s.com_max_error[i], mx[i], 1e-9) << "axis " << i;
  }
  EXPECT_NEAR(s.max_attitude_error_deg, max_tilt, 1e-6);
  EXPECT_GT(s.max_attitude_error_deg, 3.9);  // the model's 4 deg peak is inside the run
  EXPECT_NEAR(s.time_airborne_s, airborne, 1e-9);
  EXPECT_GT(s.time_airborne_s, 1.0);
  EXPECT_NEAR(s.initial_com_z, z0, 1e-12);
  double zmax = 0.0;
  for (int k = 0; k <= kEndMs; ++k) zmax = std::max(zmax, gtCom(k * 1e-3).z());
  EXPECT_NEAR(s.max_com_z, zmax, 1e-12);
  EXPECT_DOUBLE_EQ(s.sim_start_s, 0.0);
  EXPECT_DOUBLE_EQ(s.sim_end_s, 10.0);
}

TEST(MissionMonitor, GroundTruthBeforeTheFirstReferenceIsNotScored) {
  MissionMonitor m;
  for (int k = 0; k < 100; ++k) m.addGroundTruthCom(k * 1e-3, {1.0, 0.0, 0.5});  // controller not active yet
  m.addReference(0.1, {0.0, 0.0, 0.5}, Eigen::Quaterniond::Identity(), 0.0, 1);
  m.addGroundTruthCom(0.1, {0.0, 0.0, 0.52});
  const auto s = m.statistics();
  EXPECT_EQ(s.tracked_samples, 1u);
  EXPECT_NEAR(s.com_max_error.x(), 0.0, 1e-12);
  EXPECT_NEAR(s.com_rmse.z(), 0.02, 1e-12);
  EXPECT_TRUE(s.has_ground_truth);
  EXPECT_DOUBLE_EQ(s.time_airborne_s, 0.0);  // never 5 cm above the start
}

TEST(MissionMonitor, ConditionsAndAbortReasons) {
  MissionMonitor m;
  EXPECT_FALSE(m.holds(WaitCondition::JetsLit));
  EXPECT_FALSE(m.holds(WaitCondition::JetsOff));  // no telemetry yet
  m.setJetStates(1.0, {0, 0, 0, 0});
  EXPECT_TRUE(m.holds(WaitCondition::JetsOff));
  m.setJetStates(2.0, {2, 3, 1, 3});
  EXPECT_FALSE(m.holds(WaitCondition::JetsLit));
  EXPECT_FALSE(m.holds(WaitCondition::JetsOff));
  EXPECT_FALSE(m.holds(WaitCondition::JetsStopped));
  m.setJetStates(2.5, {jetByte(TurbineState::Fault), jetByte(TurbineState::Off), jetByte(TurbineState::Off),
                       jetByte(TurbineState::Off)});
  EXPECT_TRUE(m.holds(WaitCondition::JetsStopped));  // a failed turbine stays FAULT
  EXPECT_FALSE(m.holds(WaitCondition::JetsOff));
  m.setJetStates(2.6, {jetByte(TurbineState::Fault), jetByte(TurbineState::ShuttingDown), jetByte(TurbineState::Off),
                       jetByte(TurbineState::Off)});
  EXPECT_FALSE(m.holds(WaitCondition::JetsStopped));
  m.setJetStates(3.0, {2, 3, 3, 2});
  EXPECT_TRUE(m.holds(WaitCondition::JetsLit));
  EXPECT_FALSE(m.holds(WaitCondition::Armed));
  EXPECT_FALSE(m.holds(WaitCondition::Disarmed));  // no status yet
  m.setSafetyStatus(3.0, true, 0, {});
  EXPECT_TRUE(m.holds(WaitCondition::Armed));
  EXPECT_FALSE(m.holds(WaitCondition::Landed));
  m.addReference(4.0, {0, 0, 0.6}, Eigen::Quaterniond::Identity(), 0.0, codes::kPhaseLanded);
  EXPECT_TRUE(m.holds(WaitCondition::Landed));

  const std::vector<AbortCondition> all = {AbortCondition::JetsShutdown, AbortCondition::Land,
                                           AbortCondition::ControllerFailed, AbortCondition::JetFault};
  EXPECT_FALSE(m.abortReason(all));
  m.setSafetyStatus(5.0, true, codes::kActionLand, {"thrust_low"});
  EXPECT_FALSE(m.abortReason({AbortCondition::JetsShutdown}));
  ASSERT_TRUE(m.abortReason({AbortCondition::Land}));
  EXPECT_EQ(*m.abortReason({AbortCondition::Land}), "safety action LAND (rules: thrust_low)");
  m.setSafetyStatus(5.5, false, codes::kActionJetsShutdown, {"orientation_error"});
  EXPECT_EQ(*m.abortReason({AbortCondition::JetsShutdown}), "safety action JETS_SHUTDOWN (rules: orientation_error)");
  m.setControllerStatus(6.0, codes::kControllerFailed, 0.0);
  EXPECT_EQ(*m.abortReason({AbortCondition::ControllerFailed}), "flight controller status FAILED");
  m.setJetStates(6.0, {3, 5, 3, 3});
  EXPECT_EQ(*m.abortReason({AbortCondition::JetFault}), "jet 1 in FAULT");
}

TEST(MissionMonitor, TippedOverOnlyWithTheFeetOnTheGround) {
  MissionMonitor m;
  m.setTipOverThreshold(10.0);
  const Eigen::Quaterniond upright = Eigen::Quaterniond::Identity();
  auto tilted = [](double deg) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitY()));
  };
  // In flight (hover) a 15 deg error is the supervisor's business, not a tip-over.
  m.addReference(10.0, {0, 0, 1.6}, upright, 1.0, 5);
  m.addGroundTruthBase(10.0, tilted(15.0));
  m.addReference(10.005, {0, 0, 1.6}, upright, 1.0, 5);
  EXPECT_FALSE(m.abortReason({AbortCondition::TippedOver}));
  // In the landing ramp, 8 deg is within the threshold, 12 deg is not.
  m.addReference(20.0, {0, 0, 0.64}, upright, 0.6, codes::kPhaseLanding);
  m.addGroundTruthBase(20.0, tilted(8.0));
  m.addReference(20.005, {0, 0, 0.64}, upright, 0.6, codes::kPhaseLanding);
  EXPECT_FALSE(m.abortReason({AbortCondition::TippedOver}));
  m.addGroundTruthBase(21.0, tilted(12.0));
  m.addReference(21.005, {0, 0, 0.64}, upright, 0.5, codes::kPhaseLanding);
  const auto why = m.abortReason({AbortCondition::TippedOver});
  ASSERT_TRUE(why);
  EXPECT_EQ(*why, "tipped over: attitude error 12.0 deg > tip_over_deg 10.0 in phase landing at t=21.0 s");
  // Latched: standing back up does not clear it (the mission already failed).
  m.addGroundTruthBase(22.0, upright);
  m.addReference(22.005, {0, 0, 0.64}, upright, 0.4, codes::kPhaseLanding);
  EXPECT_TRUE(m.abortReason({AbortCondition::TippedOver}));
}

TEST(MissionMonitor, JetsShutdownEventAbortsEvenIfTheStatusWasMissed) {
  MissionMonitor m;
  m.setSafetyStatus(1.0, true, 0, {});
  m.addSafetyEvent({2.5, "orientation_error", codes::kActionJetsShutdown, "fired", 0.8, 0.61});
  const auto r = m.abortReason({AbortCondition::JetsShutdown});
  ASSERT_TRUE(r);
  // Same words as when the status carries the action: the reason must not
  // depend on which of the two messages arrived first.
  EXPECT_EQ(*r, "safety action JETS_SHUTDOWN (rules: orientation_error)");
  EXPECT_EQ(m.statistics().safety_events.size(), 1u);
}

TEST(MissionMonitor, FiredSinceMatchesActionRuleAndTime) {
  MissionMonitor m;
  m.addSafetyEvent({1.0, "estimator_unhealthy", codes::kActionJetsShutdown, "fired", 1, 0});  // before the fault
  m.addSafetyEvent({2.1, "crane_distance", codes::kActionLand, "fired", 1.1, 1.0});           // too mild
  m.addSafetyEvent({2.2, "jet_fault[1]", codes::kActionJetsShutdown, "cleared", 0, 0});       // not fired
  m.addSafetyEvent({2.3, "jet_fault[0]", codes::kActionJetsShutdown, "fired", 1, 0});
  std::vector<SafetyEventRecord> others;
  auto e = m.firedSince(2.0, codes::kActionJetsShutdown, {"jet_fault"}, &others);
  ASSERT_TRUE(e);  // a name without [..] matches every instance
  EXPECT_EQ(e->rule, "jet_fault[0]");
  EXPECT_DOUBLE_EQ(e->t, 2.3);
  ASSERT_EQ(others.size(), 1u);  // what fired before it since the fault, for the failure message
  EXPECT_EQ(others[0].rule, "crane_distance");
  EXPECT_FALSE(m.firedSince(2.0, codes::kActionJetsShutdown, {"jet_fault[1]"}));         // exact instance
  EXPECT_FALSE(m.firedSince(2.0, codes::kActionJetsShutdown, {"estimator_unhealthy"}));  // only before 2.0
  EXPECT_TRUE(m.firedSince(0.5, codes::kActionJetsShutdown, {"estimator_unhealthy"}));
  auto land = m.firedSince(2.0, codes::kActionLand, {});  // any rule, LAND or worse
  ASSERT_TRUE(land);
  EXPECT_EQ(land->rule, "crane_distance");
  EXPECT_FALSE(m.firedSince(2.4, codes::kActionLand, {}));
}

TEST(MissionMonitor, ProgressLine) {
  MissionMonitor m;
  m.setClock(12.34);
  m.addReference(12.3, {0, 0, 0.64}, Eigen::Quaterniond::Identity(), 0.42, 2);
  m.addGroundTruthCom(12.3, {0, 0, 0.66});
  m.addGroundTruthBase(12.3, Eigen::Quaterniond(Eigen::AngleAxisd(1.2 * M_PI / 180, Eigen::Vector3d::UnitY())));
  m.setJetStates(12.3, {3, 3, 3, 3});
  m.setSafetyStatus(12.3, true, 0, {});
  EXPECT_EQ(m.progressLine(),
            "[mission] t=12.3 s  phase takeoff  alpha 0.42  z 0.66 m (ref 0.64)  att.err 1.2 deg  jets RUNNING x4  "
            "safety NONE armed");
  m.setJetStates(12.4, {3, 2, 3, 3});
  EXPECT_NE(m.progressLine().find("jets RUNNING/IDLE/RUNNING/RUNNING"), std::string::npos) << m.progressLine();
}

TEST(MissionMonitor, BaseEstimateAgainstInterpolatedGroundTruth) {
  // Ground truth base at 1 kHz moving linearly; estimates at 400 Hz (stamps between
  // ground-truth ticks), offset by a known error, some arriving before the ground truth.
  MissionMonitor m;
  auto gtP = [](double t) { return Eigen::Vector3d(0.2 * t, 0.0, 0.64 + 0.05 * t); };
  auto estErr = [](double t) { return Eigen::Vector3d(0.003, -0.004 * std::cos(2.0 * t), 0.0); };
  const double tilt = 2.0 * M_PI / 180.0;
  double sq = 0.0, mx = 0.0;
  int n = 0;
  for (int k = 0; k <= 3000; ++k) {
    const double t = k * 1e-3;
    if (k % 5 == 2) {  // an estimate stamped 0.5 ms after this tick, published before the next ground truth
      const double te = t + 0.0005;
      const Eigen::Vector3d e = estErr(te);
      m.addEstimatedBase(te, gtP(te) + e,
                         refQ(te) * Eigen::Quaterniond(Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY())));
      sq += e.squaredNorm();
      mx = std::max(mx, e.norm());
      ++n;
    }
    m.addGroundTruthBase(t, refQ(t), gtP(t));
  }
  const auto s = m.statistics();
  EXPECT_EQ(s.estimate_samples, static_cast<std::size_t>(n));
  EXPECT_NEAR(s.estimate_position_rmse, std::sqrt(sq / n), 1e-9);
  EXPECT_NEAR(s.estimate_position_max_error, mx, 1e-9);
  EXPECT_NEAR(s.estimate_orientation_max_error_deg, 2.0, 1e-6);
}

TEST(MissionSummary, TextAndYamlCarryTheFigures) {
  MissionMonitor m;
  feed(m);
  m.addSafetyEvent({3.25, "orientation_error", codes::kActionJetsShutdown, "fired", 0.8, 0.61});
  const auto stats = m.statistics();
  MissionSummary s = makeSummary("t", "t.yaml", false, "timeout: wait jets_lit", 4.0, stats, {}, "recordings/x");
  EXPECT_NEAR(s.real_time_factor, 2.5, 1e-12);  // 10 s simulated in 4 s
  const std::string text = formatSummary(s);
  EXPECT_NE(text.find("result: FAILED: timeout: wait jets_lit"), std::string::npos) << text;
  EXPECT_NE(text.find("safety events: 1"), std::string::npos) << text;
  EXPECT_NE(text.find("orientation_error action JETS_SHUTDOWN"), std::string::npos) << text;
  EXPECT_NE(text.find("recording: recordings/x"), std::string::npos) << text;
  const YAML::Node y = YAML::Load(summaryToYaml(s));
  EXPECT_EQ(y["result"].as<std::string>(), "FAILED");
  EXPECT_NEAR(y["tracking"]["com_rmse_m"]["x"].as<double>(), stats.com_rmse.x(), 1e-9);
  EXPECT_NEAR(y["tracking"]["max_attitude_error_deg"].as<double>(), stats.max_attitude_error_deg, 1e-9);
  EXPECT_NEAR(y["flight"]["time_airborne_s"].as<double>(), stats.time_airborne_s, 1e-9);
  EXPECT_EQ(y["safety_events"]["count"].as<int>(), 1);
  EXPECT_EQ(y["safety_events"]["events"][0]["rule"].as<std::string>(), "orientation_error");
  EXPECT_EQ(y["bag"].as<std::string>(), "recordings/x");
}
