#include "ironflight/safety/safety_rules.hpp"

#include <gtest/gtest.h>

#include <map>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <string>
#include "ironflight/testing/paths.hpp"

using namespace ironflight::safety;
namespace jm = ironflight::jet_model;
using Eigen::AngleAxisd;
using Eigen::Quaterniond;
using Eigen::Vector3d;

namespace {

using ironflight::testing::sourceDir;

SafetyParameters nominalParameters() {
  SafetyParameters p;
  p.jet_model = jm::loadJetModelParameters(sourceDir() + "/models/ironflight-mk3/jets.yaml");
  p.crane_axis_xy = {0.5, -0.2};
  return p;
}

// The generic rule checks below use orientation_error as their example; its
// other stages (warn, growing, persistent) share its measurement and would
// fire too, so they are off there, and so is its hard limit (the checks are of
// the debounce).
SafetyParameters withOrientationErrorAlone(SafetyParameters p = nominalParameters()) {
  p.orientation_error.hard_limit = std::numeric_limits<double>::infinity();
  p.orientation_error_warn.enabled = false;
  p.orientation_error_growing.enabled = false;
  p.orientation_error_persistent.enabled = false;
  return p;
}

constexpr double kDt = 0.01;  // the supervisor evaluates at 100 Hz
constexpr double kThrottle = 50.0;

// A flight where everything is nominal: hovering under the crane, estimate,
// reference and IMU agree, jets running with the thrust their command implies,
// every node active and beating. `tweak` then breaks one thing per test.
struct Scene {
  SafetyParameters p;
  SafetyMonitor monitor;
  SafetySnapshot s;
  double now = 0.0;
  std::function<void(SafetySnapshot&, double)> tweak;

  explicit Scene(SafetyParameters parameters = nominalParameters()) : p(std::move(parameters)) {
    monitor.initialize(p);
  }
  void refresh() {
    const Vector3d hover(p.crane_axis_xy.x(), p.crane_axis_xy.y(), 1.0);
    const Quaterniond level(AngleAxisd(0.3, Vector3d::UnitZ()));
    s.setImu(level, Vector3d::Zero(), now);
    s.setEstimate(hover, level, Vector3d::Zero(), true, now);
    s.setReference(hover, level, now);
    const double thrust = jm::steadyStateThrust(p.jet_model, kThrottle);
    for (std::size_t i = 0; i < kJetCount; ++i) {
      s.setJetTelemetry(i, kThrottle, 90.0, TurbineState::Running, now);
      s.setThrustEstimate(i, thrust, 4.0, 1.0, now);
    }
    s.setRopeTension(80.0, now);
    for (const auto& n : p.critical_nodes) {
      s.setNodeState(n, NodeLifecycleState::Active);
      s.setNodeHeartbeat(n, now);
    }
    s.setEmergencyStop(false, now);
    s.setControllerTiming(0.0, now);
    s.setOperatorHeartbeat(now);
    if (tweak) tweak(s, now);
  }
  Action tick() {
    now += kDt;
    refresh();
    return monitor.evaluate(s, now).action;
  }
  // Runs for `seconds`, returns the last decision.
  Action run(double seconds) {
    const double end = now + seconds - 1e-9;
    Action a = tick();
    while (now < end) a = tick();
    return a;
  }
  double measured(const std::string& rule) const {
    const RuleStatus* r = monitor.rule(rule);
    return r ? r->measured : NAN;
  }
};

using Setter = std::function<void(SafetySnapshot&, double now, double value)>;

// The same checks for every threshold rule: just below never fires, just above
// fires only after the debounce time, a blip shorter than the debounce does not.
void checkThresholdRule(ThresholdRuleParameters SafetyParameters::*member, const std::string& rule, const Setter& set) {
  SafetyParameters p = withOrientationErrorAlone();
  ThresholdRuleParameters& r = p.*member;
  r.debounce = 0.3;
  r.action = Action::Hold;
  const double eps = 0.05 * std::abs(r.threshold);
  const double below = r.threshold - eps, above = r.threshold + eps;

  {
    SCOPED_TRACE(rule + ": just below the threshold");
    Scene sc(p);
    sc.tweak = [&](SafetySnapshot& s, double now) { set(s, now, below); };
    EXPECT_EQ(sc.run(2.0), Action::None);
    EXPECT_NEAR(sc.measured(rule), below, 1e-6 * std::max(1.0, std::abs(below)));
    EXPECT_TRUE(sc.monitor.log().empty());
  }
  {
    SCOPED_TRACE(rule + ": above, debounced");
    Scene sc(p);
    sc.run(0.5);
    sc.tweak = [&](SafetySnapshot& s, double now) { set(s, now, above); };
    EXPECT_EQ(sc.run(r.debounce - 0.05), Action::None) << "fired before the debounce time";
    EXPECT_EQ(sc.run(0.1), Action::Hold);
    EXPECT_EQ(sc.monitor.decision().rule, rule);
    ASSERT_EQ(sc.monitor.log().size(), 1u);
    const SafetyRecord& rec = sc.monitor.log().back();
    EXPECT_EQ(rec.kind, RecordKind::Fired);
    EXPECT_EQ(rec.rule, rule);
    EXPECT_NEAR(rec.measured, above, 1e-6 * std::max(1.0, std::abs(above)));
    EXPECT_EQ(rec.threshold, r.threshold);
    EXPECT_EQ(rec.action, Action::Hold);
    EXPECT_EQ(rec.decision, Action::Hold);
    EXPECT_NEAR(rec.time, 0.5 + r.debounce, 0.02);
  }
  {
    SCOPED_TRACE(rule + ": short blip");
    Scene sc(p);
    sc.run(0.5);
    sc.tweak = [&](SafetySnapshot& s, double now) { set(s, now, above + 10 * eps); };
    sc.run(r.debounce - 0.1);
    const double blip_end = sc.now;
    sc.tweak = nullptr;
    EXPECT_EQ(sc.run(2.0), Action::None);
    // The closest approach stays the blip's, over a reset too.
    sc.monitor.reset(sc.now);
    sc.run(0.1);
    const RuleStatus* st = sc.monitor.rule(rule);
    ASSERT_NE(st, nullptr);
    EXPECT_NEAR(st->peak, above + 10 * eps, 1e-6 * std::max(1.0, std::abs(above + 10 * eps)));
    EXPECT_GT(st->peak_time, 0.5);
    EXPECT_LE(st->peak_time, blip_end + 1e-9);
  }
}

}  // namespace

TEST(SafetyGeometry, GeodesicAngleOnSO3) {
  const Quaterniond a(AngleAxisd(0.4, Vector3d(1, 2, 3).normalized()));
  const Quaterniond delta(AngleAxisd(0.7, Vector3d(-1, 0, 2).normalized()));
  EXPECT_NEAR(geodesicAngle(a, a * delta), 0.7, 1e-12);
  EXPECT_NEAR(geodesicAngle(a, Quaterniond(-a.coeffs())), 0.0, 1e-7) << "q and -q are the same rotation";
  EXPECT_NEAR(geodesicAngle(Quaterniond::Identity(), Quaterniond(AngleAxisd(3.0, Vector3d::UnitY()))), 3.0, 1e-12);
  // Tilt ignores yaw.
  const Quaterniond yawed = Quaterniond(AngleAxisd(1.2, Vector3d::UnitZ())) * a;
  EXPECT_NEAR(tiltAngle(a, yawed), 0.0, 1e-12);
  EXPECT_NEAR(tiltAngle(Quaterniond::Identity(), Quaterniond(AngleAxisd(0.25, Vector3d::UnitX()))), 0.25, 1e-12);
}

TEST(SafetyRules, NominalFlightFiresNothing) {
  Scene sc;
  EXPECT_EQ(sc.run(3.0), Action::None);
  EXPECT_TRUE(sc.monitor.log().empty());
  for (const auto& r : sc.monitor.rules()) {
    EXPECT_TRUE(r.available) << r.name;
    EXPECT_FALSE(r.fired) << r.name;
    EXPECT_LT(r.peak, r.threshold) << r.name << ": closest approach";
    EXPECT_GT(r.peak_time, 0.0) << r.name;
  }
  SafetyMonitor never;
  never.initialize(nominalParameters());
  EXPECT_EQ(never.rules().front().peak, -std::numeric_limits<double>::infinity()) << "never available";
  EXPECT_EQ(never.rules().front().peak_time, kNever);
}

TEST(SafetyRules, OrientationError) {
  checkThresholdRule(
      &SafetyParameters::orientation_error, "orientation_error", [](SafetySnapshot& s, double, double v) {
        s.reference.attitude = s.estimate.attitude * Quaterniond(AngleAxisd(v, Vector3d(1, 1, 0).normalized()));
      });
}

TEST(SafetyRules, AltitudeCeiling) {
  checkThresholdRule(&SafetyParameters::altitude_ceiling, "altitude_ceiling",
                     [](SafetySnapshot& s, double, double v) { s.estimate.position.z() = v; });
}

TEST(SafetyRules, CraneDistance) {
  checkThresholdRule(&SafetyParameters::crane_distance, "crane_distance", [](SafetySnapshot& s, double, double v) {
    const Eigen::Vector2d axis(0.5, -0.2);  // nominalParameters().crane_axis_xy
    s.estimate.position.head<2>() = axis + v * Eigen::Vector2d(0.6, -0.8);
  });
}

TEST(SafetyRules, RopeTension) {
  checkThresholdRule(&SafetyParameters::rope_tension, "rope_tension",
                     [](SafetySnapshot& s, double now, double v) { s.setRopeTension(v, now); });
}

TEST(SafetyRules, EstimatorStale) {
  checkThresholdRule(&SafetyParameters::estimator_stale, "estimator_stale",
                     [](SafetySnapshot& s, double now, double v) { s.estimate.stamp = now - v; });
}

TEST(SafetyRules, ImuEstimateDisagreement) {
  checkThresholdRule(&SafetyParameters::imu_estimate_disagreement, "imu_estimate_disagreement",
                     [](SafetySnapshot& s, double, double v) {
                       s.imu.attitude = s.estimate.attitude * Quaterniond(AngleAxisd(v, Vector3d::UnitY()));
                     });
}

TEST(SafetyRules, ThrustMismatch) {
  for (std::size_t jet = 0; jet < kJetCount; jet += 3) {
    checkThresholdRule(&SafetyParameters::thrust_mismatch, "thrust_mismatch[" + std::to_string(jet) + "]",
                       [jet](SafetySnapshot& s, double now, double deficit) {
                         const auto model = nominalParameters().jet_model;
                         const double expected = jm::steadyStateThrust(model, kThrottle);
                         s.setThrustEstimate(jet, expected * (1.0 - deficit), 0.0, 1.0, now);
                       });
  }
}

TEST(SafetyRules, ThrustEfficiencyLoss) {
  for (std::size_t jet = 1; jet < kJetCount; jet += 2) {
    checkThresholdRule(&SafetyParameters::thrust_efficiency_loss, "thrust_efficiency_loss[" + std::to_string(jet) + "]",
                       [jet](SafetySnapshot& s, double, double loss) { s.jets[jet].thrust_efficiency = 1.0 - loss; });
  }
}

TEST(SafetyRules, ThrustEfficiencyLossOnlyWarnsAndLooksOnlyAtAJetThatPushes) {
  Scene damaged;  // 30 % thrust loss on jet 0, flown around by the controller
  damaged.tweak = [](SafetySnapshot& s, double) { s.jets[0].thrust_efficiency = 0.7; };
  EXPECT_EQ(damaged.run(damaged.p.thrust_efficiency_loss.debounce + 0.1), Action::Warn);
  EXPECT_EQ(damaged.monitor.decision().rule, "thrust_efficiency_loss[0]");
  damaged.tweak = nullptr;  // the estimate recovers (e.g. a sensor glitch): a warning clears by itself
  EXPECT_EQ(damaged.run(0.1), Action::None);

  Scene idle;  // an idle jet's efficiency is barely observable: not judged
  const double idle_thrust = jm::steadyStateThrust(idle.p.jet_model, 0.0);
  ASSERT_LT(idle_thrust, idle.p.thrust_efficiency_min_thrust);
  idle.tweak = [&](SafetySnapshot& s, double now) {
    s.setJetTelemetry(2, 0.0, 35.0, TurbineState::Idle, now);
    s.setThrustEstimate(2, idle_thrust, 4.0, 0.5, now);
  };
  EXPECT_EQ(idle.run(2.0), Action::None);
  EXPECT_FALSE(idle.monitor.rule("thrust_efficiency_loss[2]")->available);

  Scene garbage;  // a non-finite efficiency is a bad input, not a loss
  garbage.tweak = [](SafetySnapshot& s, double) { s.jets[1].thrust_efficiency = std::nan(""); };
  EXPECT_EQ(garbage.run(0.2), garbage.p.non_finite_input.action);
  EXPECT_EQ(garbage.monitor.decision().rule, "non_finite_input");
}

TEST(SafetyRules, NodeHeartbeatTimeout) {
  checkThresholdRule(&SafetyParameters::node_heartbeat, "node_heartbeat[jet_control]",
                     [](SafetySnapshot& s, double now, double age) { s.setNodeHeartbeat("jet_control", now - age); });
}

TEST(SafetyRules, ControllerDeadline) {
  checkThresholdRule(&SafetyParameters::controller_deadline, "controller_deadline",
                     [](SafetySnapshot& s, double now, double ratio) { s.setControllerTiming(ratio, now); });
}

// The defaults: a controller late on a third of its cycles lands after 1 s;
// one late now and then (5 %) never does; a ratio that is no number is a bad input.
TEST(SafetyRules, ControllerLateOnAThirdOfItsCyclesLandsAfterASecond) {
  Scene late;
  late.run(0.5);
  late.tweak = [](SafetySnapshot& s, double now) { s.setControllerTiming(0.33, now); };
  EXPECT_EQ(late.run(0.95), Action::None);
  EXPECT_EQ(late.run(0.1), Action::Land);
  EXPECT_EQ(late.monitor.decision().rule, "controller_deadline");
  Scene sporadic;
  sporadic.tweak = [](SafetySnapshot& s, double now) { s.setControllerTiming(0.05, now); };
  EXPECT_EQ(sporadic.run(5.0), Action::None);
  Scene garbage;
  garbage.tweak = [](SafetySnapshot& s, double now) { s.setControllerTiming(std::nan(""), now); };
  EXPECT_EQ(garbage.run(0.1), garbage.p.non_finite_input.action);
  EXPECT_EQ(garbage.monitor.decision().rule, "non_finite_input");
}

TEST(SafetyRules, OperatorHeartbeat) {
  checkThresholdRule(&SafetyParameters::operator_heartbeat, "operator_heartbeat",
                     [](SafetySnapshot& s, double now, double age) { s.setOperatorHeartbeat(now - age); });
}

// No operator ever heard (a test rig, a robot flown without a control room):
// nothing to lose. Heard, then silent: land 2 s after the last heartbeat.
TEST(SafetyRules, TheOperatorLinkIsWatchedOnceItWasHeard) {
  Scene never;
  never.tweak = [](SafetySnapshot& s, double) { s.operator_heartbeat = kNever; };
  EXPECT_EQ(never.run(10.0), Action::None);
  EXPECT_FALSE(never.monitor.rule("operator_heartbeat")->available);
  Scene lost;
  lost.run(1.0);
  const double last = lost.now;
  lost.tweak = [last](SafetySnapshot& s, double) { s.setOperatorHeartbeat(last); };
  EXPECT_EQ(lost.run(1.95), Action::None);
  EXPECT_EQ(lost.run(0.1), Action::Land);
  EXPECT_EQ(lost.monitor.decision().rule, "operator_heartbeat");
}

TEST(SafetyRules, ImuYawDriftIsNotADisagreementInTiltMode) {
  Scene tilt_only;
  tilt_only.tweak = [](SafetySnapshot& s, double) {
    s.imu.attitude = Quaterniond(AngleAxisd(0.8, Vector3d::UnitZ())) * s.estimate.attitude;
  };
  EXPECT_EQ(tilt_only.run(2.0), Action::None);

  SafetyParameters p = nominalParameters();
  p.imu_disagreement_tilt_only = false;
  Scene full(p);
  full.tweak = tilt_only.tweak;
  EXPECT_EQ(full.run(2.0), p.imu_estimate_disagreement.action);
  EXPECT_NEAR(full.measured("imu_estimate_disagreement"), 0.8, 1e-9);
}

TEST(SafetyRules, ImuMountingIsAppliedBeforeComparing) {
  SafetyParameters p = nominalParameters();
  p.imu_to_base = Quaterniond(AngleAxisd(0.5, Vector3d::UnitX()));
  Scene sc(p);
  // IMU frame rotated by -0.5 about x relative to the base: mapped back, it agrees.
  sc.tweak = [&](SafetySnapshot& s, double) { s.imu.attitude = s.estimate.attitude * p.imu_to_base.conjugate(); };
  EXPECT_EQ(sc.run(2.0), Action::None);
  EXPECT_NEAR(sc.measured("imu_estimate_disagreement"), 0.0, 1e-9);
}

TEST(SafetyRules, ThrustMismatchDetectsFlameoutAtIdleAndRespectsVariance) {
  const auto model = nominalParameters().jet_model;
  Scene flameout;
  flameout.tweak = [](SafetySnapshot& s, double now) {
    s.setJetTelemetry(2, 0.0, 20.0, TurbineState::Idle, now);  // idle: still expected to push thrust_min
    s.setThrustEstimate(2, 0.0, 0.25, 1.0, now);
  };
  EXPECT_EQ(flameout.run(1.5), Action::JetsShutdown);
  EXPECT_EQ(flameout.monitor.decision().rule, "thrust_mismatch[2]");

  Scene uncertain;  // same low estimate, but the estimator is not sure at all
  uncertain.tweak = [&](SafetySnapshot& s, double now) {
    const double expected = jm::steadyStateThrust(model, kThrottle);
    s.setThrustEstimate(1, 0.2 * expected, std::pow(0.5 * expected, 2), 1.0, now);
  };
  EXPECT_EQ(uncertain.run(3.0), Action::None);

  Scene off;  // a jet that is not commanded to run is not checked
  off.tweak = [](SafetySnapshot& s, double now) {
    s.setJetTelemetry(0, kThrottle, 0.0, TurbineState::ShuttingDown, now);
    s.setThrustEstimate(0, 0.0, 0.0, 1.0, now);
  };
  EXPECT_EQ(off.run(3.0), Action::None);
  EXPECT_FALSE(off.monitor.rule("thrust_mismatch[0]")->available);
}

TEST(SafetyRules, ThrustMismatchExpectsOnlyASettledCommand) {
  const auto model = nominalParameters().jet_model;
  Scene sc;
  double command = 10.0;
  sc.tweak = [&](SafetySnapshot& s, double now) {
    s.setJetTelemetry(0, command, 60.0, TurbineState::Running, now);
    s.setThrustEstimate(0, jm::steadyStateThrust(model, 10.0), 0.0, 1.0, now);  // never follows the step
  };
  sc.run(3.0);
  command = 90.0;
  const double settle = sc.p.thrust_settle_time, debounce = sc.p.thrust_mismatch.debounce;
  EXPECT_EQ(sc.run(settle - 0.05), Action::None) << "the turbine is allowed its spool-up time";
  EXPECT_LT(sc.measured("thrust_mismatch[0]"), 0.01);
  EXPECT_EQ(sc.run(debounce + 0.1), Action::JetsShutdown);
  EXPECT_EQ(sc.monitor.decision().rule, "thrust_mismatch[0]");
  // Going down never raises the expectation.
  Scene down;
  command = 90.0;
  down.tweak = [&](SafetySnapshot& s, double now) {
    s.setJetTelemetry(0, command, 60.0, TurbineState::Running, now);
    s.setThrustEstimate(0, jm::steadyStateThrust(model, 90.0), 0.0, 1.0, now);
  };
  down.run(3.0);
  command = 10.0;
  EXPECT_EQ(down.run(5.0), Action::None);
}

TEST(SafetyRules, JetFaultReportedByJetControlFires) {
  Scene sc;
  sc.run(0.5);
  sc.tweak = [](SafetySnapshot& s, double now) { s.setJetTelemetry(2, 0.0, 20.0, TurbineState::Fault, now); };
  EXPECT_EQ(sc.tick(), Action::JetsShutdown);
  EXPECT_EQ(sc.monitor.decision().rule, "jet_fault[2]");
  EXPECT_FALSE(sc.monitor.rule("jet_fault[1]")->fired);
}

// Jet control stops a lit turbine on its own fault verdict (e.g. the ECU does
// not follow the throttle command): the ECU then reports STOPPING, not FAULT,
// so the stop command itself is the report. Only when the supervisor has not
// ordered the shutdown, and only from a lit turbine.
TEST(SafetyRules, JetControlStoppingALitTurbineIsAJetFault) {
  {
    SCOPED_TRACE("a running jet commanded to stop by jet control");
    Scene sc;
    sc.run(0.5);
    sc.tweak = [](SafetySnapshot& s, double now) {
      for (std::size_t i = 0; i < kJetCount; ++i) s.setJetCommand(i, false, now);
    };
    EXPECT_EQ(sc.run(0.5), Action::None) << "commands without stop are nominal";
    sc.tweak = [](SafetySnapshot& s, double now) {
      for (std::size_t i = 0; i < kJetCount; ++i) s.setJetCommand(i, i == 1, now);
    };
    EXPECT_EQ(sc.tick(), Action::JetsShutdown) << "no debounce";
    EXPECT_EQ(sc.monitor.decision().rule, "jet_fault[1]");
    EXPECT_FALSE(sc.monitor.rule("jet_fault[0]")->fired);
    EXPECT_NE(sc.monitor.log().back().detail.find("jet control stopped"), std::string::npos);
  }
  {
    SCOPED_TRACE("the ECU already reports stopping when the stop command is first seen (same-tick race)");
    Scene sc;
    sc.run(0.5);
    sc.tweak = [](SafetySnapshot& s, double now) {
      s.setJetCommand(2, true, now);
      s.setJetTelemetry(2, 0.0, 80.0, TurbineState::ShuttingDown, now);
    };
    EXPECT_EQ(sc.tick(), Action::JetsShutdown);
    EXPECT_EQ(sc.monitor.decision().rule, "jet_fault[2]");
  }
  {
    SCOPED_TRACE("the supervisor's own shutdown, then an operator reset while the jets spool down");
    Scene sc;
    sc.run(0.5);
    sc.tweak = [](SafetySnapshot& s, double now) { s.setEmergencyStop(true, now); };
    EXPECT_EQ(sc.tick(), Action::JetsShutdown);
    // Jet control obeys: stop commands while the ECUs still report running, then stopping.
    sc.tweak = [](SafetySnapshot& s, double now) {
      s.setEmergencyStop(true, now);
      for (std::size_t i = 0; i < kJetCount; ++i) s.setJetCommand(i, true, now);
    };
    sc.run(0.1);
    sc.tweak = [](SafetySnapshot& s, double now) {
      for (std::size_t i = 0; i < kJetCount; ++i) {
        s.setJetCommand(i, true, now);
        s.setJetTelemetry(i, 0.0, 60.0, TurbineState::ShuttingDown, now);
      }
    };
    sc.run(0.5);
    for (std::size_t i = 0; i < kJetCount; ++i)
      EXPECT_FALSE(sc.monitor.rule("jet_fault[" + std::to_string(i) + "]")->fired) << "the supervisor's own order";
    sc.monitor.reset(sc.now);
    EXPECT_EQ(sc.run(1.0), Action::None) << "still stopping after the reset: not a new fault";
  }
  {
    SCOPED_TRACE("stop commanded to a turbine that is off (jet control's boot-time fault)");
    Scene sc;
    sc.tweak = [](SafetySnapshot& s, double now) {
      for (std::size_t i = 0; i < kJetCount; ++i) {
        s.setJetCommand(i, true, now);
        s.setJetTelemetry(i, 0.0, 0.0, TurbineState::Off, now);
      }
    };
    EXPECT_EQ(sc.run(1.0), Action::None);
  }
}

TEST(SafetyRules, EstimatorUnhealthy) {
  Scene sc;
  sc.run(0.5);
  sc.tweak = [](SafetySnapshot& s, double) { s.estimate.healthy = false; };
  EXPECT_EQ(sc.run(sc.p.estimator_unhealthy.debounce - 0.03), Action::None);
  EXPECT_EQ(sc.run(0.06), sc.p.estimator_unhealthy.action);
  EXPECT_EQ(sc.monitor.decision().rule, "estimator_unhealthy");
}

// DEGRADED (no position aiding, IMU only) is healthy for estimator_degraded_timeout only:
// a camera dropout shorter than that fires nothing, a lost camera fires after it.
TEST(SafetyRules, EstimatorDegradedLongerThanTheTimeoutIsUnhealthy) {
  const SafetyParameters p = nominalParameters();
  ASSERT_EQ(p.estimator_degraded_timeout, 1.0);
  const double fire_after = p.estimator_degraded_timeout + p.estimator_unhealthy.debounce;
  {
    SCOPED_TRACE("dropouts shorter than the timeout, again and again");
    Scene sc(p);
    sc.run(0.5);
    for (int i = 0; i < 5; ++i) {
      sc.tweak = [](SafetySnapshot& s, double) { s.setEstimatorHealth(true, true); };
      EXPECT_EQ(sc.run(p.estimator_degraded_timeout - 0.05), Action::None);
      sc.tweak = [](SafetySnapshot& s, double) { s.setEstimatorHealth(true, false); };
      EXPECT_EQ(sc.run(0.05), Action::None);  // one OK health message resets the timer
    }
    EXPECT_TRUE(sc.monitor.log().empty());
  }
  {
    SCOPED_TRACE("degraded for good");
    Scene sc(p);
    sc.run(0.5);
    sc.tweak = [](SafetySnapshot& s, double) { s.setEstimatorHealth(true, true); };
    EXPECT_EQ(sc.run(fire_after - 0.03), Action::None) << "fired before timeout + debounce";
    EXPECT_EQ(sc.run(0.06), p.estimator_unhealthy.action);
    EXPECT_EQ(sc.monitor.decision().rule, "estimator_unhealthy");
    ASSERT_EQ(sc.monitor.log().size(), 1u);
    EXPECT_NEAR(sc.monitor.log().back().time, 0.5 + fire_after, 0.02);
    EXPECT_NE(sc.monitor.log().back().detail.find("estimator_degraded_timeout"), std::string::npos)
        << sc.monitor.log().back().detail;
  }
  {
    SCOPED_TRACE("a longer timeout from YAML");
    SafetyParameters q = p;
    const SafetyParameters y = safetyParametersFromYaml(YAML::Load("estimator_degraded_timeout: 3.0\n"), "t.yaml");
    q.estimator_degraded_timeout = y.estimator_degraded_timeout;
    Scene sc(q);
    sc.run(0.5);
    sc.tweak = [](SafetySnapshot& s, double) { s.setEstimatorHealth(true, true); };
    EXPECT_EQ(sc.run(2.9), Action::None);
    EXPECT_EQ(sc.run(0.3), p.estimator_unhealthy.action);
  }
  {
    SCOPED_TRACE("setEstimate keeps the degraded flag of the health topic");
    SafetySnapshot s;
    s.setEstimatorHealth(true, true);
    s.setEstimate(Vector3d::Zero(), Quaterniond::Identity(), Vector3d::Zero(), true, 1.0);
    EXPECT_TRUE(s.estimate.degraded);
    EXPECT_EQ(s.estimate.stamp, 1.0);
    s.setEstimatorHealth(false, true);  // failed is not "degraded"
    EXPECT_FALSE(s.estimate.degraded);
  }
}

// A snagged rope bounces the robot: the tension crosses the threshold and falls
// below the clear level sooner than the debounce. Above hard_limit the rule
// fires at once; below it the debounce still filters the bounces.
TEST(SafetyRules, RopeTensionAboveTheHardLimitFiresWithoutDebounce) {
  const SafetyParameters p = nominalParameters();
  ASSERT_EQ(p.rope_tension.hard_limit, 900.0);
  auto bounce = [](double high) {
    return [high](SafetySnapshot& s, double now) {
      // 0.1 s above, 0.1 s slack, as the snag cell's trace shows (0.05-0.18 s above 450 N).
      const bool up = std::fmod(now + 1e-9, 0.2) < 0.1;
      s.setRopeTension(up ? high : 300.0, now);
    };
  };
  {
    SCOPED_TRACE("bouncing to 700 N, below the hard limit: the debounce filters it");
    Scene sc(p);
    sc.run(0.5);
    sc.tweak = bounce(700.0);
    EXPECT_EQ(sc.run(3.0), Action::None);
  }
  {
    SCOPED_TRACE("bouncing to 1900 N: fires at the first sample above 900 N");
    Scene sc(p);
    sc.run(0.55);
    sc.tweak = bounce(1900.0);
    double first_above = -1.0;
    Action a = Action::None;
    for (int i = 0; i < 100 && a == Action::None; ++i) {
      a = sc.tick();
      if (first_above < 0.0 && sc.s.rope_tension > 900.0) first_above = sc.now;
    }
    EXPECT_EQ(a, p.rope_tension.action);
    EXPECT_EQ(sc.monitor.decision().rule, "rope_tension");
    ASSERT_EQ(sc.monitor.log().size(), 1u);
    const SafetyRecord& rec = sc.monitor.log().back();
    EXPECT_EQ(rec.time, first_above) << "no debounce above the hard limit";
    EXPECT_EQ(rec.threshold, 900.0);
    EXPECT_EQ(rec.measured, 1900.0);
  }
  {
    SCOPED_TRACE("hard_limit below the threshold is refused; .inf from YAML disables it");
    SafetyParameters q = p;
    q.rope_tension.hard_limit = 400.0;
    try {
      validate(q);
      FAIL() << "hard_limit < threshold accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'rope_tension.hard_limit'"), std::string::npos) << e.what();
    }
    const SafetyParameters y =
        safetyParametersFromYaml(YAML::Load("rules:\n  rope_tension: {hard_limit: .inf}\n"), "t.yaml");
    EXPECT_TRUE(std::isinf(y.rope_tension.hard_limit));
    q.rope_tension.hard_limit = y.rope_tension.hard_limit;
    Scene sc(q);
    sc.run(0.5);
    sc.tweak = bounce(1900.0);
    EXPECT_EQ(sc.run(3.0), Action::None) << "without a hard limit, the bounces never fire (the old gap)";
  }
}

TEST(SafetyRules, NodeLeavingActiveFires) {
  Scene sc;
  sc.run(0.5);
  sc.tweak = [](SafetySnapshot& s, double) { s.setNodeState("flight_controller", NodeLifecycleState::Inactive); };
  EXPECT_EQ(sc.run(sc.p.node_inactive.debounce - 0.05), Action::None);
  EXPECT_EQ(sc.run(0.1), Action::JetsShutdown);
  EXPECT_EQ(sc.monitor.decision().rule, "node_inactive[flight_controller]");
  EXPECT_EQ(sc.monitor.log().back().rule, "node_inactive[flight_controller]");
}

TEST(SafetyRules, CriticalNodeNeverHeardFromTimesOutOnItsHeartbeat) {
  Scene sc;
  sc.tweak = [](SafetySnapshot& s, double) { s.nodes.erase("thrust_estimator"); };
  sc.run(sc.p.node_inactive.debounce + 0.1);
  // Never active is not "left the active state"; the heartbeat rule covers it.
  EXPECT_FALSE(sc.monitor.rule("node_inactive[thrust_estimator]")->fired);
  sc.run(sc.p.node_heartbeat.threshold);
  EXPECT_TRUE(sc.monitor.rule("node_heartbeat[thrust_estimator]")->fired);
}

TEST(SafetyRules, NodeNotYetActiveIsNoFaultUntilItLeavesActive) {
  // The flight controller is activated after the supervisor (take-off sequence).
  Scene sc;
  bool fc_active = false;
  sc.tweak = [&](SafetySnapshot& s, double) {
    s.setNodeState("flight_controller", fc_active ? NodeLifecycleState::Active : NodeLifecycleState::Inactive);
  };
  EXPECT_EQ(sc.run(1.0), Action::None);
  EXPECT_FALSE(sc.monitor.rule("node_inactive[flight_controller]")->fired);
  fc_active = true;
  EXPECT_EQ(sc.run(0.5), Action::None);
  fc_active = false;
  EXPECT_EQ(sc.run(sc.p.node_inactive.debounce + 0.1), Action::JetsShutdown);
  EXPECT_EQ(sc.monitor.decision().rule, "node_inactive[flight_controller]");
}

TEST(SafetyRules, EmergencyStopFiresImmediately) {
  Scene sc;
  sc.run(0.2);
  sc.tweak = [](SafetySnapshot& s, double now) { s.setEmergencyStop(true, now); };
  EXPECT_EQ(sc.tick(), Action::JetsShutdown);
  EXPECT_EQ(sc.monitor.decision().rule, "emergency_stop");
}

TEST(SafetyRules, NonFiniteInputsFireAndNameTheField) {
  struct Case {
    const char* field;
    std::function<void(SafetySnapshot&, double)> corrupt;
  };
  const std::vector<Case> cases = {
      {"estimate.position", [](SafetySnapshot& s, double) { s.estimate.position.z() = NAN; }},
      {"imu.angular_rate", [](SafetySnapshot& s, double) { s.imu.angular_rate.x() = INFINITY; }},
      {"reference.attitude", [](SafetySnapshot& s, double) { s.reference.attitude.w() = NAN; }},
      {"imu.attitude (zero quaternion)", [](SafetySnapshot& s, double) { s.imu.attitude.coeffs().setZero(); }},
      {"jets[3].thrust_variance", [](SafetySnapshot& s, double) { s.jets[3].thrust_variance = NAN; }},
      {"rope_tension", [](SafetySnapshot& s, double) { s.rope_tension = -INFINITY; }},
      {"nodes[jet_control].last_heartbeat", [](SafetySnapshot& s, double) { s.setNodeHeartbeat("jet_control", NAN); }},
      {"estimate.stamp", [](SafetySnapshot& s, double) { s.estimate.stamp = NAN; }},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.field);
    Scene sc;
    sc.run(0.3);
    sc.tweak = c.corrupt;
    EXPECT_EQ(sc.tick(), Action::JetsShutdown);
    EXPECT_EQ(sc.monitor.decision().rule, "non_finite_input");
    ASSERT_FALSE(sc.monitor.log().empty());
    EXPECT_NE(sc.monitor.log().front().detail.find(c.field), std::string::npos) << sc.monitor.log().front().detail;
    // The bad input is not used by the other rules (a NaN is not a huge error).
    for (const auto& rec : sc.monitor.log()) EXPECT_EQ(rec.rule, "non_finite_input");
  }
}

TEST(SafetyRules, InputsNeverReceivedAreNotNonFinite) {
  SafetyParameters p = nominalParameters();
  p.critical_nodes.clear();
  SafetyMonitor m;
  m.initialize(p);
  SafetySnapshot s;  // nothing received yet
  s.setEstimate(Vector3d(0.5, -0.2, 1.0), Quaterniond::Identity(), Vector3d::Zero(), true, 0.0);
  EXPECT_EQ(m.evaluate(s, 0.0).action, Action::None);
  EXPECT_FALSE(m.rule("non_finite_input")->fired);
  EXPECT_FALSE(m.rule("orientation_error")->available) << "no reference yet";
  EXPECT_FALSE(m.rule("rope_tension")->available);
}

TEST(SafetyRules, NonFiniteTimeFiresAtOnce) {
  Scene sc;
  sc.run(0.3);
  EXPECT_EQ(sc.monitor.evaluate(sc.s, NAN).action, Action::JetsShutdown);
  EXPECT_EQ(sc.monitor.decision().rule, "non_finite_input");
  EXPECT_EQ(sc.monitor.log().back().detail, "now");
}

TEST(SafetyRules, WarnLevelClearsWithHysteresis) {
  SafetyParameters p = withOrientationErrorAlone();
  p.orientation_error.action = Action::Warn;
  p.orientation_error.debounce = 0.0;
  const double fire = p.orientation_error.threshold, clear = p.orientation_error.clear_threshold;
  Scene sc(p);
  double angle = 0.0;
  sc.tweak = [&](SafetySnapshot& s, double) {
    s.reference.attitude = s.estimate.attitude * Quaterniond(AngleAxisd(angle, Vector3d::UnitX()));
  };
  angle = fire + 0.02;
  EXPECT_EQ(sc.run(0.1), Action::Warn);
  angle = 0.5 * (fire + clear);  // between the thresholds: stays on
  EXPECT_EQ(sc.run(1.0), Action::Warn);
  angle = clear + 0.01;
  EXPECT_EQ(sc.run(1.0), Action::Warn);
  angle = clear - 0.01;
  EXPECT_EQ(sc.tick(), Action::None);
  EXPECT_EQ(sc.monitor.log().back().kind, RecordKind::Cleared);
  EXPECT_EQ(sc.monitor.log().back().threshold, clear);
  // Going back between the thresholds does not fire again: only above `threshold`.
  angle = 0.5 * (fire + clear);
  EXPECT_EQ(sc.run(1.0), Action::None);
}

TEST(SafetyRules, HysteresisKeepsTheDebounceRunning) {
  SafetyParameters p = withOrientationErrorAlone();
  const auto& r = p.orientation_error;
  Scene sc(p);
  double angle = r.threshold + 0.02;
  sc.tweak = [&](SafetySnapshot& s, double) {
    s.reference.attitude = s.estimate.attitude * Quaterniond(AngleAxisd(angle, Vector3d::UnitZ()));
  };
  sc.run(0.1);
  angle = 0.5 * (r.threshold + r.clear_threshold);  // dips below threshold, not below clear
  EXPECT_EQ(sc.run(r.debounce - 0.15), Action::None);
  EXPECT_EQ(sc.run(0.1), r.action) << "the condition held throughout the debounce";
}

TEST(SafetyRules, LatchedActionStaysAfterTheConditionClears) {
  Scene sc;
  sc.run(0.2);
  sc.tweak = [](SafetySnapshot& s, double) { s.estimate.position.z() = 3.0; };
  EXPECT_EQ(sc.run(0.5), Action::Land);
  sc.tweak = nullptr;
  EXPECT_EQ(sc.run(2.0), Action::Land);
  EXPECT_FALSE(sc.monitor.rule("altitude_ceiling")->condition);
  EXPECT_TRUE(sc.monitor.rule("altitude_ceiling")->fired);
}

TEST(SafetyRules, PrecedenceTakesTheHighestAction) {
  SafetyParameters p = nominalParameters();
  p.rope_tension.action = Action::Warn;
  p.altitude_ceiling.action = Action::Hold;
  Scene sc(p);
  sc.tweak = [](SafetySnapshot& s, double now) { s.setRopeTension(500.0, now); };
  EXPECT_EQ(sc.run(0.5), Action::Warn);
  sc.tweak = [](SafetySnapshot& s, double now) {
    s.setRopeTension(500.0, now);
    s.estimate.position.z() = 2.5;
  };
  EXPECT_EQ(sc.run(0.5), Action::Hold);
  EXPECT_EQ(sc.monitor.decision().rule, "altitude_ceiling");
  sc.tweak = [](SafetySnapshot& s, double now) {
    s.setRopeTension(500.0, now);
    s.estimate.position.z() = 2.5;
    s.reference.attitude = s.estimate.attitude * Quaterniond(AngleAxisd(1.0, Vector3d::UnitX()));
  };
  EXPECT_EQ(sc.run(0.5), Action::Land);
  sc.tweak = [](SafetySnapshot& s, double now) { s.setEmergencyStop(true, now); };
  EXPECT_EQ(sc.tick(), Action::JetsShutdown);
  EXPECT_EQ(sc.monitor.decision().rule, "emergency_stop");
  // The warning cleared with its condition; hold and land stay latched.
  EXPECT_EQ(sc.monitor.decision().fired_rules,
            (std::vector<std::string>{"emergency_stop", "orientation_error", "altitude_ceiling"}));
  // A lower rule firing later does not lower the decision.
  sc.tweak = [](SafetySnapshot& s, double) { s.estimate.healthy = false; };
  EXPECT_EQ(sc.run(0.5), Action::JetsShutdown);
}

TEST(SafetyRules, ResetUnlatchesAndReFiresAfterDebounceIfStillTrue) {
  Scene sc(withOrientationErrorAlone());
  sc.run(0.2);
  sc.tweak = [](SafetySnapshot& s, double now) { s.setEmergencyStop(true, now); };
  EXPECT_EQ(sc.tick(), Action::JetsShutdown);
  sc.tweak = nullptr;  // released: still latched
  EXPECT_EQ(sc.run(1.0), Action::JetsShutdown);
  sc.monitor.reset(sc.now);
  EXPECT_EQ(sc.monitor.decision().action, Action::None);
  EXPECT_EQ(sc.monitor.log().back().kind, RecordKind::Reset);
  EXPECT_EQ(sc.monitor.log().back().action, Action::JetsShutdown);
  EXPECT_EQ(sc.run(1.0), Action::None);

  // Reset while the condition still holds: fires again once debounced.
  const double debounce = sc.p.orientation_error.debounce;
  sc.tweak = [](SafetySnapshot& s, double) {
    s.reference.attitude = s.estimate.attitude * Quaterniond(AngleAxisd(1.0, Vector3d::UnitY()));
  };
  EXPECT_EQ(sc.run(debounce + 0.05), Action::Land);
  sc.monitor.reset(sc.now);
  EXPECT_EQ(sc.run(debounce - 0.05), Action::None);
  EXPECT_EQ(sc.run(0.1), Action::Land);
}

TEST(SafetyRules, RecordsTrackEveryDecisionChange) {
  SafetyParameters p = nominalParameters();
  p.rope_tension.action = Action::Warn;
  p.rope_tension.debounce = 0.0;
  Scene sc(p);
  sc.tweak = [](SafetySnapshot& s, double now) { s.setRopeTension(470.0, now); };
  sc.run(0.1);
  sc.tweak = nullptr;
  sc.run(0.1);
  sc.tweak = [](SafetySnapshot& s, double now) { s.setEmergencyStop(true, now); };
  sc.tick();
  sc.monitor.reset(sc.now);
  const auto records = sc.monitor.takeRecords();
  ASSERT_EQ(records.size(), 4u);
  EXPECT_EQ(records[0].rule, "rope_tension");
  EXPECT_EQ(records[0].kind, RecordKind::Fired);
  EXPECT_NEAR(records[0].measured, 470.0, 1e-9);
  EXPECT_EQ(records[0].decision, Action::Warn);
  EXPECT_EQ(records[1].kind, RecordKind::Cleared);
  EXPECT_EQ(records[1].decision, Action::None);
  EXPECT_EQ(records[2].rule, "emergency_stop");
  EXPECT_EQ(records[2].decision, Action::JetsShutdown);
  EXPECT_EQ(records[3].kind, RecordKind::Reset);
  EXPECT_EQ(records[3].decision, Action::None);
  for (std::size_t i = 1; i < records.size(); ++i) EXPECT_GE(records[i].time, records[i - 1].time);
  EXPECT_TRUE(sc.monitor.takeRecords().empty());
  EXPECT_EQ(sc.monitor.log().size(), 4u);
}

TEST(SafetyRules, DisabledRuleNeverFires) {
  SafetyParameters p = nominalParameters();
  p.emergency_stop.enabled = false;
  Scene sc(p);
  sc.tweak = [](SafetySnapshot& s, double now) { s.setEmergencyStop(true, now); };
  EXPECT_EQ(sc.run(1.0), Action::None);
}

TEST(SafetyParameters, ValidationNamesTheField) {
  auto expectField = [](const SafetyParameters& p, const std::string& field) {
    try {
      validate(p);
      FAIL() << "no error for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'" + field + "'"), std::string::npos) << e.what();
    }
  };
  EXPECT_NO_THROW(validate(nominalParameters()));
  auto p = nominalParameters();
  p.orientation_error.clear_threshold = 1.0;
  expectField(p, "orientation_error.clear_threshold");
  p = nominalParameters();
  p.rope_tension.debounce = -0.1;
  expectField(p, "rope_tension.debounce");
  p = nominalParameters();
  p.thrust_mismatch.threshold = 1.5;
  expectField(p, "thrust_mismatch.threshold");
  p = nominalParameters();
  p.jet_model = {};
  expectField(p, "jet_model");
  p.thrust_mismatch.enabled = false;
  EXPECT_NO_THROW(validate(p)) << "no jet model needed without the thrust rule";
  p = nominalParameters();
  p.critical_nodes.push_back("jet_control");
  expectField(p, "critical_nodes[4]");
  p = nominalParameters();
  p.imu_to_base.coeffs() << 0, 0, 0, 2;
  expectField(p, "imu_to_base");
}

TEST(SafetyRules, EvaluateBeforeInitializeIsRefused) {
  SafetyMonitor m;
  SafetySnapshot s;
  s.setEmergencyStop(true, 0.0);
  EXPECT_NO_THROW(m.evaluate(s, 0.0));
  const SafetyDecision& d = m.evaluate(s, 0.1);
  EXPECT_EQ(d.status, EvaluationStatus::NotInitialized);
  EXPECT_NE(d.status_message.find("before initialize"), std::string::npos) << d.status_message;
  EXPECT_EQ(d.action, Action::None) << "nothing was evaluated";
  EXPECT_TRUE(d.fired_rules.empty());
  EXPECT_TRUE(m.takeRecords().empty());
  EXPECT_TRUE(m.rules().empty());
  m.initialize(nominalParameters());
  const SafetyDecision& after = m.evaluate(s, 0.2);
  EXPECT_EQ(after.status, EvaluationStatus::Ok);
  EXPECT_TRUE(after.status_message.empty());
  EXPECT_EQ(after.action, Action::JetsShutdown);
  EXPECT_EQ(after.rule, "emergency_stop");
}

TEST(SafetyParameters, YamlRoundTripAndErrors) {
  const YAML::Node good = YAML::Load(R"(
crane_axis_xy: [1.5, -2.0]
imu_to_base: [0.0, 1.0, 0.0, 0.0]
imu_disagreement_tilt_only: false
critical_nodes: [flight_controller, jet_control]
rules:
  orientation_error: {threshold: 0.5, clear_threshold: 0.4, debounce: 0.1, action: hold}
  emergency_stop: {action: land}
  rope_tension: {enabled: false}
)");
  const SafetyParameters p = safetyParametersFromYaml(good, "good.yaml");
  EXPECT_EQ(p.crane_axis_xy, Eigen::Vector2d(1.5, -2.0));
  EXPECT_NEAR(p.imu_to_base.x(), 1.0, 1e-12);
  EXPECT_FALSE(p.imu_disagreement_tilt_only);
  EXPECT_EQ(p.critical_nodes.size(), 2u);
  EXPECT_EQ(p.orientation_error.threshold, 0.5);
  EXPECT_EQ(p.orientation_error.action, Action::Hold);
  EXPECT_EQ(p.emergency_stop.action, Action::Land);
  EXPECT_FALSE(p.rope_tension.enabled);
  EXPECT_EQ(p.altitude_ceiling.threshold, SafetyParameters{}.altitude_ceiling.threshold) << "defaults kept";

  auto expectError = [](const std::string& text, const std::string& part) {
    try {
      safetyParametersFromYaml(YAML::Load(text), "bad.yaml");
      FAIL() << "no error for: " << text;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
    }
  };
  expectError("rules:\n  orientation_eror: {threshold: 0.5}\n", "unknown key 'orientation_eror' in rules");
  expectError("rules:\n  rope_tension: {threshold: lots}\n", "'rules.rope_tension.threshold' must be a number");
  expectError("rules:\n  rope_tension: {action: explode}\n", "'rules.rope_tension.action'");
  expectError("rules:\n  rope_tension: {threshold: 100, clear_threshold: 200}\n", "rope_tension.clear_threshold");
  expectError("crane_axis_xy: [1.0]\n", "'crane_axis_xy' must be a list of 2 numbers");
  expectError("rules:\n  estimator_unhealthy: {threshold: 1}\n",
              "unknown key 'threshold' in rules.estimator_unhealthy");
}

TEST(SafetyParameters, DefaultsFileMatchesTheCompiledDefaults) {
  const SafetyParameters file = loadSafetyParameters(sourceDir() + "/safety/rules/config/safety_defaults.yaml");
  const SafetyParameters d;
  auto same = [](const ThresholdRuleParameters& a, const ThresholdRuleParameters& b) {
    return a.enabled == b.enabled && a.threshold == b.threshold && a.clear_threshold == b.clear_threshold &&
           a.debounce == b.debounce && a.action == b.action && a.hard_limit == b.hard_limit;
  };
  auto sameEvent = [](const EventRuleParameters& a, const EventRuleParameters& b) {
    return a.enabled == b.enabled && a.debounce == b.debounce && a.action == b.action;
  };
  EXPECT_EQ(file.crane_axis_xy, d.crane_axis_xy);
  EXPECT_TRUE(file.imu_to_base.coeffs() == d.imu_to_base.coeffs());
  EXPECT_EQ(file.imu_disagreement_tilt_only, d.imu_disagreement_tilt_only);
  EXPECT_EQ(file.thrust_mismatch_sigma, d.thrust_mismatch_sigma);
  EXPECT_EQ(file.thrust_settle_time, d.thrust_settle_time);
  EXPECT_EQ(file.estimator_degraded_timeout, d.estimator_degraded_timeout);
  EXPECT_EQ(file.critical_nodes, d.critical_nodes);
  EXPECT_EQ(file.log_capacity, d.log_capacity);
  EXPECT_TRUE(sameEvent(file.emergency_stop, d.emergency_stop));
  EXPECT_TRUE(sameEvent(file.non_finite_input, d.non_finite_input));
  EXPECT_TRUE(same(file.orientation_error_warn, d.orientation_error_warn));
  EXPECT_TRUE(same(file.orientation_error, d.orientation_error));
  EXPECT_TRUE(same(file.orientation_error_growing, d.orientation_error_growing));
  EXPECT_TRUE(same(file.orientation_error_persistent, d.orientation_error_persistent));
  EXPECT_TRUE(same(file.altitude_ceiling, d.altitude_ceiling));
  EXPECT_TRUE(same(file.crane_distance, d.crane_distance));
  EXPECT_TRUE(same(file.rope_tension, d.rope_tension));
  EXPECT_TRUE(same(file.estimator_stale, d.estimator_stale));
  EXPECT_TRUE(sameEvent(file.estimator_unhealthy, d.estimator_unhealthy));
  EXPECT_TRUE(same(file.imu_estimate_disagreement, d.imu_estimate_disagreement));
  EXPECT_TRUE(same(file.thrust_mismatch, d.thrust_mismatch));
  EXPECT_TRUE(sameEvent(file.jet_fault, d.jet_fault));
  EXPECT_TRUE(sameEvent(file.node_inactive, d.node_inactive));
  EXPECT_TRUE(same(file.node_heartbeat, d.node_heartbeat));
  EXPECT_TRUE(same(file.controller_deadline, d.controller_deadline));
  EXPECT_TRUE(same(file.operator_heartbeat, d.operator_heartbeat));
  EXPECT_EQ(file.operator_nodes, d.operator_nodes);
}

// The orientation error staged as the hazard grows: a steadily diverging
// attitude warns at 20 deg, lands at 35 deg and shuts the jets down at 60 deg,
// each after its debounce; an error that stays at 40 deg (a landing that never
// recovers it) shuts them down after 2 s.
TEST(SafetyRules, OrientationErrorWarnsThenLandsThenShutsTheJetsDown) {
  const double rate = 0.5;  // [rad/s] divergence
  Scene sc;
  sc.run(0.2);
  const double start = sc.now;
  sc.tweak = [&](SafetySnapshot& s, double now) {
    s.reference.attitude = s.estimate.attitude * Quaterniond(AngleAxisd(rate * (now - start), Vector3d::UnitX()));
  };
  std::map<std::string, double> fired_at;
  for (int k = 0; k < 400 && sc.monitor.decision().action != Action::JetsShutdown; ++k) {
    sc.tick();
    for (const auto& r : sc.monitor.rules())
      if (r.fired && !fired_at.count(r.name)) fired_at[r.name] = sc.now - start;
  }
  EXPECT_EQ(sc.monitor.decision().action, Action::JetsShutdown);
  EXPECT_EQ(sc.monitor.decision().rule, "orientation_error_growing");
  ASSERT_TRUE(fired_at.count("orientation_error_warn"));
  ASSERT_TRUE(fired_at.count("orientation_error"));
  ASSERT_TRUE(fired_at.count("orientation_error_growing"));
  const SafetyParameters& p = sc.p;
  // Each stage fires its debounce after the error crossed its threshold (to a tick).
  EXPECT_NEAR(fired_at["orientation_error_warn"],
              p.orientation_error_warn.threshold / rate + p.orientation_error_warn.debounce, 2 * kDt);
  EXPECT_NEAR(fired_at["orientation_error"], p.orientation_error.threshold / rate + p.orientation_error.debounce,
              2 * kDt);
  EXPECT_NEAR(fired_at["orientation_error_growing"],
              p.orientation_error_growing.threshold / rate + p.orientation_error_growing.debounce, 2 * kDt);
  EXPECT_LT(fired_at["orientation_error_warn"], fired_at["orientation_error"]);
  EXPECT_LT(fired_at["orientation_error"], fired_at["orientation_error_growing"]);

  Scene held;
  held.run(0.2);
  held.tweak = [](SafetySnapshot& s, double) {
    s.reference.attitude = s.estimate.attitude * Quaterniond(AngleAxisd(0.7, Vector3d::UnitY()));  // 40 deg
  };
  EXPECT_EQ(held.run(1.0), Action::Land);
  EXPECT_EQ(held.monitor.decision().rule, "orientation_error");
  EXPECT_EQ(held.run(1.1), Action::JetsShutdown);
  EXPECT_EQ(held.monitor.decision().rule, "orientation_error_persistent");

  // Below the warning: nothing.
  Scene small;
  small.tweak = [](SafetySnapshot& s, double) {
    s.reference.attitude = s.estimate.attitude * Quaterniond(AngleAxisd(0.3, Vector3d::UnitZ()));
  };
  EXPECT_EQ(small.run(5.0), Action::None);
}
