// Jet control and the safety rules together on four simulated P250 turbines
// (libs/jet_model dynamics; start-up and spool-down sequences as the ECU runs
// them). Checks that the default thrust_mismatch parameters do not fire on the
// turbines' real transients under aggressive throttle profiles, and that a
// flameout is caught by both.
#include "ironflight/jet_control/jet_control.hpp"
#include "ironflight/safety/safety_rules.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include "ironflight/testing/paths.hpp"

namespace jc = ironflight::jet_control;
namespace jm = ironflight::jet_model;
namespace sf = ironflight::safety;

namespace {

using ironflight::testing::sourceDir;

// One turbine as its ECU runs it: start sequence (starter + ignition, RPM
// ramps to idle over start_duration), then the identified thrust dynamics,
// spool-down with the fuel cut, and a flameout that can be injected.
struct SimTurbine {
  jm::JetModelParameters m;
  enum class Phase { Off, Starting, Lit, SpoolingDown } phase = Phase::Off;
  double start_duration = 6.0;  // [s]
  double krpm = 0.0;
  jm::JetState x{0.0, 0.0};
  bool flamed_out = false;

  void step(double dt, jc::TurbineCommand command, double throttle) {
    if (command == jc::TurbineCommand::Stop && (phase == Phase::Starting || phase == Phase::Lit))
      phase = Phase::SpoolingDown;
    if (flamed_out && phase == Phase::Lit) phase = Phase::SpoolingDown;
    switch (phase) {
      case Phase::Off:
        krpm = 0.0;
        x = {0.0, 0.0};
        if (command == jc::TurbineCommand::Start) phase = Phase::Starting;
        break;
      case Phase::Starting:
        krpm += m.idle_krpm / start_duration * dt;
        // Near idle speed the fit gives the thrust of the spinning turbine.
        x = {krpm > 0.5 * m.idle_krpm ? std::max(0.0, jm::thrustFromKrpm(m, krpm)) : 0.0, 0.0};
        if (krpm >= m.idle_krpm) {
          phase = Phase::Lit;
          x = {m.thrust_min, 0.0};
        }
        break;
      case Phase::Lit:
        x = jm::integrate(m, x, throttle, dt);
        krpm = jm::krpmFromThrust(m, x.thrust);
        break;
      case Phase::SpoolingDown:
        krpm *= std::exp(-dt / 2.0);
        x.thrust *= std::exp(-dt / 0.4);
        x.thrust_rate = 0.0;
        if (krpm < 1.0) phase = Phase::Off;
        break;
    }
  }
  jm::TurbineState status() const {
    switch (phase) {
      case Phase::Off: return jm::TurbineState::Off;
      case Phase::Starting: return jm::TurbineState::Starting;
      case Phase::Lit: return jm::TurbineState::Running;
      case Phase::SpoolingDown: return jm::TurbineState::ShuttingDown;
    }
    return jm::TurbineState::Fault;
  }
};

struct Bench {
  jm::JetModelParameters model = jm::loadJetModelParameters(sourceDir() + "/models/ironflight-mk3/jets.yaml");
  jc::JetController control;
  sf::SafetyMonitor monitor;
  sf::SafetySnapshot snapshot;
  std::array<SimTurbine, jc::kJetCount> turbines;
  jc::JetControlInput in;
  double now = 0.0;
  double max_deficit = 0.0;  // largest thrust_mismatch measured value seen
  double max_deficit_time = 0.0;
  std::function<void(sf::SafetySnapshot&, double)> corrupt;  // applied before each evaluation

  Bench() {
    jc::JetControlParameters jp;
    jp.turbine = model;
    control.initialize(jp);
    sf::SafetyParameters sp;
    sp.jet_model = model;
    sp.critical_nodes.clear();  // this bench has no nodes
    sp.estimator_stale.enabled = false;
    monitor.initialize(sp);
    for (auto& t : turbines) t.m = model;
    in.supervisor = {true, true, false};
  }

  // Plant and safety at 100 Hz, jet control at its 10 Hz.
  void run(double seconds, const std::function<double(double)>& setpoint) {
    const int steps = static_cast<int>(std::lround(seconds / 0.01));
    for (int k = 0; k < steps; ++k) {
      const bool control_tick = std::lround(now / 0.01) % 10 == 0;
      if (control_tick) {
        in.now = now;
        in.throttle_setpoint.fill(setpoint(now));
        in.setpoint_stamp = now;
        in.supervisor_heartbeat = now;
        for (std::size_t i = 0; i < jc::kJetCount; ++i)
          in.telemetry[i] = {turbines[i].krpm, turbines[i].x.thrust, turbines[i].status(), now};
        control.step(in);
      }
      const auto& out = control.getOutput();
      for (std::size_t i = 0; i < jc::kJetCount; ++i) {
        turbines[i].step(0.01, out.jets[i].command, out.jets[i].throttle);
        snapshot.setJetTelemetry(i, out.jets[i].throttle, turbines[i].krpm, out.jets[i].state, now);
        snapshot.setThrustEstimate(i, turbines[i].x.thrust, 4.0, 1.0, now);  // estimator with 2 N sigma
      }
      now += 0.01;
      if (corrupt) corrupt(snapshot, now);
      monitor.evaluate(snapshot, now);
      for (std::size_t i = 0; i < jc::kJetCount; ++i) {
        const auto* r = monitor.rule("thrust_mismatch[" + std::to_string(i) + "]");
        if (r->available && r->measured > max_deficit) {
          max_deficit = r->measured;
          max_deficit_time = now;
        }
      }
    }
  }
};

}  // namespace

TEST(SafetyWithJetControl, AggressiveThrottleProfileRaisesNoFalseAlarm) {
  Bench b;
  b.run(8.0, [](double) { return 0.0; });  // start-up to idle
  for (const auto& j : b.control.getOutput().jets) ASSERT_EQ(j.state, jc::TurbineState::Idle);
  // Square wave 10 <-> 90 % every 4 s, then full-range steps: the slew limits
  // of jet control shape the command, the turbines lag behind it.
  b.run(24.0, [](double t) { return std::fmod(t, 8.0) < 4.0 ? 90.0 : 10.0; });
  b.run(12.0, [](double t) { return std::fmod(t, 6.0) < 3.0 ? 100.0 : 0.0; });
  std::printf("largest relative thrust deficit seen in nominal flight: %.3f at t = %.2f s (threshold %.2f)\n",
              b.max_deficit, b.max_deficit_time, b.monitor.parameters().thrust_mismatch.threshold);
  EXPECT_EQ(b.monitor.decision().action, sf::Action::None)
      << "fired: " << (b.monitor.log().empty() ? "" : b.monitor.log().front().rule);
  EXPECT_GT(b.max_deficit, 0.0) << "the transients were exercised";
  EXPECT_LT(b.max_deficit, b.monitor.parameters().thrust_mismatch.threshold);
}

TEST(SafetyWithJetControl, FlameoutIsCaughtByJetControlAndTheSupervisor) {
  Bench b;
  b.run(8.0, [](double) { return 0.0; });
  b.run(5.0, [](double) { return 60.0; });
  ASSERT_EQ(b.monitor.decision().action, sf::Action::None);
  const double t_flameout = b.now;
  b.turbines[1].flamed_out = true;
  double t_fault = -1.0, t_decision = -1.0;
  for (int k = 0; k < 300 && (t_fault < 0 || t_decision < 0); ++k) {
    b.run(0.01, [](double) { return 60.0; });
    if (t_fault < 0 && b.control.getOutput().jets[1].state == jc::TurbineState::Fault) t_fault = b.now;
    if (t_decision < 0 && b.monitor.decision().action == sf::Action::JetsShutdown) t_decision = b.now;
  }
  std::printf("flameout: jet control fault after %.2f s, supervisor jets_shutdown after %.2f s (%s)\n",
              t_fault - t_flameout, t_decision - t_flameout, b.monitor.decision().rule.c_str());
  ASSERT_GT(t_fault, 0.0);
  ASSERT_GT(t_decision, 0.0);
  EXPECT_LT(t_decision - t_flameout, 3.0);
  EXPECT_EQ(b.control.getOutput().jets[1].command, jc::TurbineCommand::Stop);
  EXPECT_EQ(b.control.getOutput().jets[0].state, jc::TurbineState::Running) << "others untouched by jet control";
}

TEST(SafetyWithJetControl, ThrustLossWithHealthyRpmIsCaughtByThrustMismatch) {
  // A failure jet control cannot see (shaft still at speed, thrust gone, e.g.
  // a nozzle/mount failure): only the thrust estimate reveals it.
  Bench b;
  b.run(8.0, [](double) { return 0.0; });
  b.run(5.0, [](double) { return 60.0; });
  const double t0 = b.now;
  b.corrupt = [](sf::SafetySnapshot& s, double now) { s.setThrustEstimate(3, 5.0, 4.0, 1.0, now); };
  double t_decision = -1.0;
  for (int k = 0; k < 300 && t_decision < 0; ++k) {
    b.run(0.01, [](double) { return 60.0; });
    if (b.monitor.decision().action == sf::Action::JetsShutdown) t_decision = b.now;
  }
  ASSERT_GT(t_decision, 0.0);
  EXPECT_EQ(b.monitor.decision().rule, "thrust_mismatch[3]");
  const double debounce = b.monitor.parameters().thrust_mismatch.debounce;
  EXPECT_NEAR(t_decision - t0, debounce, 0.05);
}
