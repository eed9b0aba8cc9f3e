#include "ironflight/jet_control/jet_control.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <deque>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>
#include "ironflight/testing/paths.hpp"

using namespace ironflight::jet_control;
namespace jm = ironflight::jet_model;

namespace {

using ironflight::testing::sourceDir;

JetControlParameters defaults() {
  JetControlParameters p;
  p.turbine = jm::loadJetModelParameters(sourceDir() + "/models/ironflight-mk3/jets.yaml");
  return p;
}

// Drives a JetController at 10 Hz with hand-written telemetry: every jet's RPM
// and ECU status are set by the test, stamps are fresh unless frozen.
struct Rig {
  JetControlParameters p = defaults();
  JetController jc;
  JetControlInput in;
  bool telemetry_live = true;
  bool heartbeat_live = true;
  bool setpoints_live = true;

  Rig() {
    jc.initialize(p);
    in.now = 0.0;
    setKrpm(0.0);
  }
  void setKrpm(double krpm) {
    for (auto& t : in.telemetry) t.krpm = krpm;
  }
  void setSetpoint(double u) { in.throttle_setpoint.fill(u); }
  void arm(bool armed = true) {
    in.supervisor.active = true;
    in.supervisor.jets_armed = armed;
  }
  const JetControlOutput& step() {
    if (telemetry_live)
      for (auto& t : in.telemetry) t.stamp = in.now;
    if (heartbeat_live) in.supervisor_heartbeat = in.now;
    if (setpoints_live) in.setpoint_stamp = in.now;
    const JetControlOutput& out = jc.step(in);
    in.now += p.period;
    return out;
  }
  // Steps (with `next`, by default step()) for the given time, returns the last output.
  template <class Next>
  const JetControlOutput& runFor(double seconds, Next next) {
    const double end = in.now + seconds - 1e-9;
    const JetControlOutput* out = &next();
    while (in.now < end) out = &next();
    return *out;
  }
  const JetControlOutput& runFor(double seconds) {
    return runFor(seconds, [this]() -> const JetControlOutput& { return step(); });
  }
  // Arms and spools every jet up to idle.
  void bringToIdle() {
    arm();
    setKrpm(0.0);
    ASSERT_EQ(step().jets[0].state, TurbineState::Starting);
    setKrpm(20.0);
    runFor(2.0);
    setKrpm(36.0);
    ASSERT_EQ(step().jets[0].state, TurbineState::Idle);
  }
  void bringToRunning(double throttle) {
    bringToIdle();
    setKrpm(80.0);
    setSetpoint(throttle);
    runFor(5.0);
    ASSERT_EQ(jc.getOutput().jets[0].state, TurbineState::Running);
    ASSERT_NEAR(jc.getOutput().jets[0].throttle, throttle, 1e-9);
  }
};

bool hasEvent(const JetController& jc, const std::string& what, const std::string& reason_part = "") {
  for (const auto& e : jc.events())
    if (e.what == what && e.reason.find(reason_part) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(JetControlParameters, ValidationNamesTheField) {
  auto expectField = [](JetControlParameters p, const std::string& field) {
    try {
      validate(p);
      FAIL() << "no error for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'" + field + "'"), std::string::npos) << e.what();
    }
  };
  EXPECT_NO_THROW(validate(defaults()));
  auto p = defaults();
  p.slew_rate_up = -1.0;
  expectField(p, "slew_rate_up");
  p = defaults();
  p.throttle_max = 120.0;
  expectField(p, "throttle_max");
  p = defaults();
  p.flameout_krpm = 40.0;
  expectField(p, "flameout_krpm");
  p = defaults();
  p.setpoint_ramp_after = 0.1;
  expectField(p, "setpoint_ramp_after");
  p = defaults();
  p.heartbeat_timeout = std::nan("");
  expectField(p, "heartbeat_timeout");
  p = defaults();
  p.turbine.thrust_max = 0.0;
  expectField(p, "turbine");
}

TEST(JetControlStepStatus, StepBeforeInitializeIsRefusedWithJetsOff) {
  JetController jc;
  JetControlInput in;
  in.supervisor = {true, true, false};
  in.supervisor_heartbeat = in.setpoint_stamp = 0.0;
  in.throttle_setpoint.fill(50.0);
  EXPECT_NO_THROW(jc.step(in));
  const JetControlOutput& out = jc.step(in);
  EXPECT_EQ(out.status, StepStatus::NotInitialized);
  EXPECT_NE(out.status_message.find("before initialize"), std::string::npos) << out.status_message;
  for (const auto& j : out.jets) {
    EXPECT_EQ(j.state, TurbineState::Off);
    EXPECT_EQ(j.command, TurbineCommand::None);
    EXPECT_EQ(j.throttle, 0.0);
  }
  EXPECT_TRUE(jc.takeEvents().empty());
  jc.initialize(defaults());
  EXPECT_EQ(jc.step(in).status, StepStatus::Ok);
  EXPECT_TRUE(jc.step(in).status_message.empty());
}

TEST(JetControlStepStatus, NonFiniteTimeIsRefusedAndChangesNothing) {
  Rig r;
  r.bringToRunning(60.0);
  const JetControlOutput before = r.jc.getOutput();
  const std::size_t events = r.jc.events().size();
  const double next = r.in.now;
  const double inf = std::numeric_limits<double>::infinity();
  for (double bad : {std::nan(""), inf, -inf}) {
    r.in.now = bad;
    r.setSetpoint(0.0);
    r.in.supervisor.shutdown_requested = true;  // would act at once if the step ran
    const JetControlOutput* out = nullptr;
    EXPECT_NO_THROW(out = &r.jc.step(r.in));
    ASSERT_NE(out, nullptr);
    EXPECT_EQ(out->status, StepStatus::NonFiniteTime);
    EXPECT_NE(out->status_message.find("'now'"), std::string::npos) << out->status_message;
    EXPECT_EQ(out->stamp, before.stamp);
    EXPECT_FALSE(out->shutdown_latched);
    for (std::size_t i = 0; i < kJetCount; ++i) {
      EXPECT_EQ(out->jets[i].state, before.jets[i].state);
      EXPECT_EQ(out->jets[i].command, before.jets[i].command);
      EXPECT_EQ(out->jets[i].throttle, before.jets[i].throttle);
    }
  }
  EXPECT_EQ(r.jc.events().size(), events) << "a refused step logs nothing";
  // The next good step runs from where the last good one left off.
  r.in.now = next;
  r.in.supervisor.shutdown_requested = false;
  r.setSetpoint(60.0);
  const JetControlOutput& out = r.step();
  EXPECT_EQ(out.status, StepStatus::Ok);
  EXPECT_TRUE(out.status_message.empty());
  EXPECT_EQ(out.jets[0].state, TurbineState::Running);
  EXPECT_NEAR(out.jets[0].throttle, 60.0, 1e-9);
}

TEST(JetControlStateMachine, OffStaysOffUntilArmed) {
  Rig r;
  r.in.supervisor.active = true;
  r.setSetpoint(50.0);
  const auto& out = r.runFor(3.0);
  for (const auto& j : out.jets) {
    EXPECT_EQ(j.state, TurbineState::Off);
    EXPECT_EQ(j.command, TurbineCommand::None);
    EXPECT_EQ(j.throttle, 0.0);
    EXPECT_EQ(j.expected_thrust, 0.0);
  }
}

TEST(JetControlStateMachine, StartSpoolsUpToIdleWithNonZeroIdleThrust) {
  Rig r;
  r.arm();
  const auto& starting = r.step();
  for (const auto& j : starting.jets) {
    EXPECT_EQ(j.state, TurbineState::Starting);
    EXPECT_EQ(j.command, TurbineCommand::Start);
    EXPECT_EQ(j.throttle, 0.0);
  }
  r.setKrpm(25.0);  // spooling up, still below idle
  EXPECT_EQ(r.runFor(5.0).jets[0].state, TurbineState::Starting);
  r.setKrpm(r.p.idle_reached_krpm + 1.0);
  const auto& idle = r.step();
  for (const auto& j : idle.jets) {
    EXPECT_EQ(j.state, TurbineState::Idle);
    EXPECT_EQ(j.command, TurbineCommand::None);
    EXPECT_EQ(j.throttle, r.p.idle_throttle);
    EXPECT_NEAR(j.expected_thrust, r.p.turbine.thrust_min, 1e-6);
    EXPECT_GT(j.expected_thrust, 0.0);
  }
  EXPECT_TRUE(hasEvent(r.jc, "state", "idle reached"));
}

TEST(JetControlStateMachine, StartTimeoutFaults) {
  Rig r;
  r.arm();
  r.step();
  r.setKrpm(20.0);  // turning, but never reaches idle
  const double started = 0.0;
  while (r.in.now < started + r.p.start_timeout - 0.05) {
    ASSERT_EQ(r.step().jets[0].state, TurbineState::Starting) << "t=" << r.in.now;
  }
  r.runFor(0.2);
  const auto& out = r.jc.getOutput();
  EXPECT_EQ(out.jets[0].state, TurbineState::Fault);
  EXPECT_EQ(out.jets[0].command, TurbineCommand::Stop);
  EXPECT_TRUE(hasEvent(r.jc, "state", "start_timeout"));
}

TEST(JetControlStateMachine, StartFaultsWhenRpmDoesNotRise) {
  Rig r;
  r.arm();
  r.setKrpm(r.p.start_rpm_min_krpm - 1.0);
  EXPECT_EQ(r.runFor(r.p.start_rpm_check_time - 0.2).jets[2].state, TurbineState::Starting);
  EXPECT_EQ(r.runFor(0.4).jets[2].state, TurbineState::Fault);
  EXPECT_TRUE(hasEvent(r.jc, "state", "RPM did not rise"));
}

TEST(JetControlStateMachine, IdleRunningIdle) {
  Rig r;
  r.bringToIdle();
  r.setKrpm(60.0);
  r.setSetpoint(40.0);
  EXPECT_EQ(r.step().jets[1].state, TurbineState::Running);
  const auto& up = r.runFor(3.0);
  EXPECT_NEAR(up.jets[1].throttle, 40.0, 1e-9);
  EXPECT_GT(up.jets[1].expected_thrust, r.p.turbine.thrust_min);
  EXPECT_NEAR(up.jets[1].expected_thrust, jm::steadyStateThrust(r.p.turbine, 40.0), 1e-9);
  r.setSetpoint(0.0);
  const auto& down = r.runFor(2.0);
  EXPECT_EQ(down.jets[1].state, TurbineState::Idle);
  EXPECT_EQ(down.jets[1].throttle, r.p.idle_throttle);
}

TEST(JetControlStateMachine, FlameoutFromRunningAndIdleFaults) {
  Rig r;
  r.bringToRunning(50.0);
  r.in.telemetry[3].krpm = r.p.flameout_krpm - 1.0;  // jet 3 flames out
  const auto& out = r.step();
  EXPECT_EQ(out.jets[3].state, TurbineState::Fault);
  EXPECT_EQ(out.jets[3].command, TurbineCommand::Stop);
  EXPECT_EQ(out.jets[3].throttle, 0.0);
  EXPECT_EQ(out.jets[0].state, TurbineState::Running);
  EXPECT_TRUE(hasEvent(r.jc, "state", "flameout"));

  Rig idle;
  idle.bringToIdle();
  idle.in.telemetry[0].krpm = idle.p.flameout_krpm - 0.5;
  EXPECT_EQ(idle.step().jets[0].state, TurbineState::Fault);
}

TEST(JetControlStateMachine, TelemetryLossFaultsFromAnyState) {
  Rig r;
  r.bringToRunning(30.0);
  r.telemetry_live = false;
  EXPECT_EQ(r.runFor(r.p.telemetry_timeout - 0.15).jets[0].state, TurbineState::Running);
  EXPECT_EQ(r.runFor(0.3).jets[0].state, TurbineState::Fault);
  EXPECT_TRUE(hasEvent(r.jc, "state", "telemetry lost"));

  Rig off;  // even an off turbine whose telemetry is gone is not trusted
  off.step();
  off.telemetry_live = false;
  EXPECT_EQ(off.runFor(1.0).jets[0].state, TurbineState::Fault);
}

TEST(JetControlStateMachine, EcuFaultFaultsAndClearsOnlyWhenDisarmedAndStopped) {
  Rig r;
  r.bringToIdle();
  r.in.telemetry[1].status = TurbineState::Fault;
  EXPECT_EQ(r.step().jets[1].state, TurbineState::Fault);
  r.in.telemetry[1].status = TurbineState::ShuttingDown;
  r.in.telemetry[1].krpm = 2.0;
  EXPECT_EQ(r.runFor(1.0).jets[1].state, TurbineState::Fault) << "still armed: fault is latched";
  r.arm(false);
  r.in.telemetry[1].krpm = 20.0;
  EXPECT_EQ(r.runFor(0.5).jets[1].state, TurbineState::Fault) << "still spinning";
  r.in.telemetry[1].krpm = 2.0;
  r.in.telemetry[1].status = TurbineState::Off;
  EXPECT_EQ(r.step().jets[1].state, TurbineState::Off);
}

TEST(JetControlInterlock, ShutdownActsInTheVeryNextOutput) {
  Rig r;
  r.bringToRunning(80.0);
  r.in.supervisor.shutdown_requested = true;
  const auto& out = r.step();
  for (const auto& j : out.jets) {
    EXPECT_EQ(j.state, TurbineState::ShuttingDown);
    EXPECT_EQ(j.command, TurbineCommand::Stop);
    EXPECT_EQ(j.throttle, 0.0);
  }
  EXPECT_TRUE(out.shutdown_latched);
  // Spool-down, then off.
  r.setKrpm(40.0);
  EXPECT_EQ(r.runFor(1.0).jets[0].state, TurbineState::ShuttingDown);
  r.setKrpm(r.p.off_krpm - 1.0);
  EXPECT_EQ(r.step().jets[0].state, TurbineState::Off);
}

TEST(JetControlInterlock, ShutdownDuringStartAborts) {
  Rig r;
  r.arm();
  r.setKrpm(15.0);
  r.runFor(1.0);
  r.in.supervisor.shutdown_requested = true;
  const auto& out = r.step();
  EXPECT_EQ(out.jets[0].state, TurbineState::ShuttingDown);
  EXPECT_EQ(out.jets[0].command, TurbineCommand::Stop);
}

TEST(JetControlInterlock, NoRestartDuringSpoolDown) {
  Rig r;
  r.bringToRunning(60.0);
  r.in.supervisor.shutdown_requested = true;
  r.step();
  // Operator clears the request, disarms and re-arms while the shafts still spin.
  r.in.supervisor.shutdown_requested = false;
  r.arm(false);
  r.setKrpm(50.0);
  EXPECT_FALSE(r.step().shutdown_latched);
  r.arm(true);
  const auto& refused = r.runFor(1.0);
  for (const auto& j : refused.jets) {
    EXPECT_EQ(j.state, TurbineState::ShuttingDown);
    EXPECT_EQ(j.command, TurbineCommand::Stop);
  }
  EXPECT_TRUE(hasEvent(r.jc, "start_refused", "spool-down"));
  r.setKrpm(r.p.off_krpm + 0.5);
  EXPECT_EQ(r.step().jets[0].state, TurbineState::ShuttingDown);
  r.setKrpm(r.p.off_krpm - 0.5);
  EXPECT_EQ(r.step().jets[0].state, TurbineState::Off);
  EXPECT_EQ(r.step().jets[0].state, TurbineState::Starting) << "restart allowed once off";
}

TEST(JetControlInterlock, ShutdownStaysLatchedUntilDisarm) {
  Rig r;
  r.bringToIdle();
  r.in.supervisor.shutdown_requested = true;
  EXPECT_EQ(r.step().jets[0].state, TurbineState::ShuttingDown) << "idle -> shutting_down";
  r.in.supervisor.shutdown_requested = false;  // still armed
  r.setKrpm(0.0);
  const auto& out = r.runFor(2.0);
  EXPECT_TRUE(out.shutdown_latched);
  EXPECT_EQ(out.jets[0].state, TurbineState::Off);
  r.arm(false);
  r.step();
  r.arm(true);
  EXPECT_EQ(r.step().jets[0].state, TurbineState::Starting);
}

TEST(JetControlInterlock, NotArmedLimitsThrottleToIdle) {
  Rig r;
  r.bringToIdle();
  r.arm(false);
  r.setKrpm(40.0);
  r.setSetpoint(80.0);
  const auto& idle = r.runFor(2.0);
  for (const auto& j : idle.jets) {
    EXPECT_EQ(j.state, TurbineState::Idle);
    EXPECT_EQ(j.throttle, r.p.idle_throttle);
  }
  EXPECT_TRUE(hasEvent(r.jc, "interlock", "not armed"));

  // Disarm while running: the throttle drops to idle at once, not slewed.
  Rig running;
  running.bringToRunning(70.0);
  running.arm(false);
  EXPECT_EQ(running.step().jets[0].throttle, running.p.idle_throttle);

  // Armed but the supervisor is not active: same.
  Rig inactive;
  inactive.bringToRunning(70.0);
  inactive.in.supervisor.active = false;
  EXPECT_EQ(inactive.step().jets[2].throttle, inactive.p.idle_throttle);
  EXPECT_TRUE(hasEvent(inactive.jc, "interlock", "not active"));
}

TEST(JetControlInterlock, DeadManShutsDownAndStaysLatched) {
  Rig r;
  r.p.heartbeat_timeout = 0.45;  // off the 10 Hz grid: no boundary ambiguity
  r.jc.initialize(r.p);
  r.bringToRunning(50.0);
  r.heartbeat_live = false;
  const double last_heartbeat = r.in.supervisor_heartbeat;
  while (r.in.now - last_heartbeat <= r.p.heartbeat_timeout - 1e-9) {
    const auto& out = r.step();
    ASSERT_EQ(out.jets[0].state, TurbineState::Running) << "t=" << out.stamp;
    ASSERT_FALSE(out.dead_man_tripped);
  }
  const auto& out = r.step();
  EXPECT_TRUE(out.dead_man_tripped);
  for (const auto& j : out.jets) {
    EXPECT_EQ(j.state, TurbineState::ShuttingDown);
    EXPECT_EQ(j.command, TurbineCommand::Stop);
  }
  EXPECT_TRUE(hasEvent(r.jc, "dead_man", "heartbeat missing"));
  // Heartbeat returns, still armed: jets stay down.
  r.heartbeat_live = true;
  r.setKrpm(0.0);
  const auto& later = r.runFor(1.0);
  EXPECT_TRUE(later.shutdown_latched);
  EXPECT_EQ(later.jets[0].state, TurbineState::Off);
}

TEST(JetControlSetpoints, StaleSetpointIsHeldThenRampsToIdle) {
  Rig r;
  r.p.setpoint_hold_after = 0.25;  // off the 10 Hz grid
  r.p.setpoint_ramp_after = 0.95;
  r.jc.initialize(r.p);
  r.bringToRunning(60.0);
  r.setpoints_live = false;
  const double last_stamp = r.in.setpoint_stamp;
  while (r.in.now - last_stamp <= r.p.setpoint_ramp_after - 1e-9) {
    // Once stale, values arriving with the old stamp are not used.
    if (r.in.now - last_stamp > r.p.setpoint_hold_after) r.setSetpoint(90.0);
    const auto& out = r.step();
    ASSERT_NEAR(out.jets[0].throttle, 60.0, 1e-9) << "t=" << out.stamp;
  }
  EXPECT_TRUE(r.jc.getOutput().setpoint_stale);
  EXPECT_TRUE(hasEvent(r.jc, "setpoint", "holding"));
  double previous = r.jc.getOutput().jets[0].throttle;
  for (int k = 0; k < 20; ++k) {
    const double u = r.step().jets[0].throttle;
    EXPECT_NEAR(previous - u, r.p.stale_ramp_rate * r.p.period, 1e-9);
    previous = u;
  }
  EXPECT_TRUE(hasEvent(r.jc, "setpoint", "ramping to idle"));
  const auto& idle = r.runFor(10.0);
  EXPECT_EQ(idle.jets[0].state, TurbineState::Idle);
  EXPECT_EQ(idle.jets[0].throttle, r.p.idle_throttle);
  EXPECT_EQ(idle.jets[0].command, TurbineCommand::None) << "stale setpoints idle the jets, not stop them";
}

TEST(JetControlSetpoints, NonFiniteSetpointIsRejected) {
  Rig r;
  r.bringToRunning(40.0);
  r.in.throttle_setpoint[0] = std::nan("");
  const double u = r.step().jets[0].throttle;
  EXPECT_TRUE(std::isfinite(u));
  EXPECT_LT(u, 40.0);
}

TEST(JetControlSetpoints, SlewRateAndLimits) {
  Rig r;
  r.bringToIdle();
  r.setKrpm(80.0);
  r.setSetpoint(150.0);  // beyond throttle_max
  double previous = r.p.idle_throttle;
  for (int k = 0; k < 40; ++k) {
    const double u = r.step().jets[0].throttle;
    EXPECT_LE(u - previous, r.p.slew_rate_up * r.p.period + 1e-9);
    EXPECT_LE(u, r.p.throttle_max);
    previous = u;
  }
  EXPECT_EQ(previous, r.p.throttle_max);
  r.setSetpoint(0.0);
  const double step_down = r.step().jets[0].throttle;
  EXPECT_NEAR(previous - step_down, r.p.slew_rate_down * r.p.period, 1e-9);
  r.setSetpoint(-20.0);
  EXPECT_GE(r.runFor(3.0).jets[0].throttle, r.p.idle_throttle);
}

TEST(JetControlSetpoints, LateStepDoesNotJumpTheThrottle) {
  Rig r;
  r.bringToIdle();
  r.setKrpm(80.0);
  r.setSetpoint(100.0);
  const double before = r.step().jets[0].throttle;
  r.in.now += 5.0;  // the node stalled for 5 s
  const double after = r.step().jets[0].throttle;
  EXPECT_LE(after - before, 2.0 * r.p.period * r.p.slew_rate_up + 1e-9);
  r.in.now -= 1.0;  // clock stepped back: no slew at all
  EXPECT_EQ(r.step().jets[0].throttle, after);
}

TEST(JetControlEvents, MessagesSayNeverReceived) {
  JetController jc;
  jc.initialize(defaults());
  JetControlInput in;  // nothing ever received
  jc.step(in);
  EXPECT_TRUE(hasEvent(jc, "dead_man", "never received"));
  EXPECT_TRUE(hasEvent(jc, "state", "telemetry lost: never received"));
  for (const auto& e : jc.events()) EXPECT_LT(e.reason.size(), 160u) << e.reason;
}

TEST(JetControlEvents, TakeEventsDrainsButLogKeepsHistory) {
  Rig r;
  r.bringToIdle();
  const auto taken = r.jc.takeEvents();
  ASSERT_FALSE(taken.empty());
  EXPECT_TRUE(r.jc.takeEvents().empty());
  EXPECT_EQ(r.jc.events().size(), taken.size());
  bool saw_start = false;
  for (const auto& e : taken)
    if (e.what == "state" && e.from == TurbineState::Off && e.to == TurbineState::Starting) saw_start = true;
  EXPECT_TRUE(saw_start);
}

TEST(JetControlParameters, YamlLoadsAndNamesBadFields) {
  const auto turbine = defaults().turbine;
  auto write = [](const std::string& name, const std::string& text) {
    const std::string path = ::testing::TempDir() + "/" + name;
    std::ofstream(path) << text;
    return path;
  };
  const auto p =
      loadJetControlParameters(write("jc_good.yaml", "slew_rate_up: 40.0\nheartbeat_timeout: 0.3\n"), turbine);
  EXPECT_EQ(p.slew_rate_up, 40.0);
  EXPECT_EQ(p.heartbeat_timeout, 0.3);
  EXPECT_EQ(p.slew_rate_down, JetControlParameters{}.slew_rate_down) << "defaults kept";
  EXPECT_EQ(p.turbine.thrust_min, turbine.thrust_min);
  auto expectError = [&](const std::string& text, const std::string& part) {
    try {
      loadJetControlParameters(write("jc_bad.yaml", text), turbine);
      FAIL() << "no error for " << text;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("jc_bad.yaml"), std::string::npos) << e.what();
    }
  };
  expectError("slew_rate_upp: 40\n", "unknown key 'slew_rate_upp' in the jet_control parameters");
  expectError("\nslew_rate_up: fast\n", ":2: 'slew_rate_up' must be a number");
  expectError("off_krpm: 50\n", "'off_krpm'");
}

// --- Throttle feedback (stuck throttle) -------------------------------------

namespace {

// The ECU of the plant: samples the command at its own 10 Hz and reports the
// throttle it applies, `lag` cycles after jet control sent it; stuck from
// `stuck_from` on (jet 0 only), wrong by `offset` (jet 0) in [offset_from, offset_to).
struct EcuRig : Rig {
  int lag = 2;
  double stuck_from = INFINITY;
  double offset = 0.0, offset_from = INFINITY, offset_to = INFINITY;
  std::deque<std::array<double, kJetCount>> sent;
  std::array<double, kJetCount> held{};
  double max_error = 0.0;

  // The ECU already applies what jet control sends (after Rig::bringTo*, which has no ECU).
  void syncEcu() {
    std::array<double, kJetCount> u{};
    for (std::size_t i = 0; i < kJetCount; ++i) u[i] = held[i] = jc.getOutput().jets[i].throttle;
    sent.assign(static_cast<std::size_t>(lag), u);
  }
  const JetControlOutput& ecuStep() {
    const double t = in.now;
    for (std::size_t i = 0; i < kJetCount; ++i) {
      const bool stuck = i == 0 && t >= stuck_from;
      if (!stuck && sent.size() >= static_cast<std::size_t>(lag)) held[i] = sent[sent.size() - lag][i];
      in.telemetry[i].throttle = held[i] + (i == 0 && t >= offset_from && t < offset_to ? offset : 0.0);
    }
    const JetControlOutput& out = step();
    std::array<double, kJetCount> u{};
    for (std::size_t i = 0; i < kJetCount; ++i) {
      u[i] = out.jets[i].throttle;
      max_error = std::max(max_error, out.throttle_feedback_error[i]);
    }
    sent.push_back(u);
    return out;
  }
  const JetControlOutput& ecuRunFor(double seconds) {
    return runFor(seconds, [this]() -> const JetControlOutput& { return ecuStep(); });
  }
};

}  // namespace

// No false alarm: an ECU that follows with its lag (up to two 10 Hz cycles)
// through an aggressive profile at the slew limits never faults.
TEST(JetControlThrottleFeedback, EcuFollowingWithItsLagIsNoFault) {
  for (int lag : {1, 2}) {
    SCOPED_TRACE("ECU lag " + std::to_string(lag) + " cycles");
    EcuRig r;
    r.lag = lag;
    r.bringToIdle();
    r.setKrpm(80.0);
    for (int k = 0; k < 12; ++k) {
      r.setSetpoint(k % 2 ? 10.0 : 90.0);
      r.ecuRunFor(2.0);
    }
    for (int k = 0; k < 6; ++k) {
      r.setSetpoint(k % 2 ? 0.0 : 100.0);
      r.ecuRunFor(2.0);
    }
    for (const auto& j : r.jc.getOutput().jets) EXPECT_NE(j.state, TurbineState::Fault);
    EXPECT_FALSE(hasEvent(r.jc, "state", "throttle feedback"));
    EXPECT_LE(r.max_error, 1e-9) << "a lag of up to two cycles is inside the window";
  }
}

// The ECU keeps its throttle while the command ramps up: fault once the
// reported throttle is off by more than the tolerance for the debounce time.
// (The frozen-report check is switched off here; with it, the same ramp faults
// sooner: FrozenReportFaultsOnceTheCommandMoves, and below.)
TEST(JetControlThrottleFeedback, StuckThrottleFaultsAfterTheDebounce) {
  {
    EcuRig r;
    r.bringToRunning(20.0);
    r.syncEcu();
    r.ecuRunFor(1.0);
    r.stuck_from = r.in.now;
    const double moved = r.in.now;
    r.setSetpoint(60.0);
    r.ecuRunFor(r.p.throttle_feedback_delay + r.p.period);
    EXPECT_EQ(r.jc.getOutput().jets[0].state, TurbineState::Fault)
        << "with the frozen-report check: fault within " << r.in.now - moved << " s";
    EXPECT_TRUE(hasEvent(r.jc, "state", "throttle frozen"));
  }
  EcuRig r;
  r.p.throttle_frozen_command_span = 1e3;  // the frozen-report check never fires
  r.jc.initialize(r.p);
  const auto& p = r.p;
  r.bringToRunning(20.0);
  r.syncEcu();
  r.stuck_from = r.in.now;
  r.setSetpoint(60.0);  // slews up at 50 %/s: 5 % per cycle
  double first_over = -1.0, fault_at = -1.0;
  for (int k = 0; k < 30 && fault_at < 0.0; ++k) {
    const double t = r.in.now;
    const JetControlOutput& out = r.ecuStep();
    if (first_over < 0.0 && out.throttle_feedback_error[0] > p.throttle_feedback_tolerance) first_over = t;
    if (out.jets[0].state == TurbineState::Fault) fault_at = t;
    for (std::size_t i = 1; i < kJetCount; ++i) ASSERT_EQ(out.jets[i].state, TurbineState::Running);
  }
  ASSERT_GT(first_over, 0.0);
  ASSERT_GT(fault_at, 0.0) << "stuck throttle never faulted";
  EXPECT_NEAR(fault_at - first_over, p.throttle_feedback_debounce, 1e-6);
  EXPECT_EQ(r.jc.getOutput().jets[0].command, TurbineCommand::Stop);
  EXPECT_TRUE(hasEvent(r.jc, "state", "stuck throttle"));
}

// A throttle stuck where the command is (steady hover) is benign until the
// command moves: then the frozen report faults the jet, while a move smaller
// than throttle_frozen_command_span does not.
TEST(JetControlThrottleFeedback, FrozenReportFaultsOnceTheCommandMoves) {
  EcuRig r;
  const auto& p = r.p;
  r.bringToRunning(70.0);
  r.syncEcu();
  r.stuck_from = r.in.now;
  r.ecuRunFor(2.0);  // the command does not move: nothing to see, nothing wrong
  EXPECT_EQ(r.jc.getOutput().jets[0].state, TurbineState::Running);
  r.setSetpoint(70.0 + 0.7 * p.throttle_frozen_command_span);
  r.ecuRunFor(2.0);
  EXPECT_EQ(r.jc.getOutput().jets[0].state, TurbineState::Running) << "a move below the span is no evidence";
  EXPECT_NEAR(r.jc.getOutput().frozen_command_span[0], 0.0, 1e-9) << "the window has only the new command";
  r.setSetpoint(70.0 + 2.0 * p.throttle_frozen_command_span);
  const double moved = r.in.now;
  double fault_at = -1.0;
  for (int k = 0; k < 20 && fault_at < 0.0; ++k) {
    const double t = r.in.now;
    const JetControlOutput& out = r.ecuStep();
    if (out.jets[0].state == TurbineState::Fault) fault_at = t;
    for (std::size_t i = 1; i < kJetCount; ++i) ASSERT_EQ(out.jets[i].state, TurbineState::Running);
  }
  ASSERT_GT(fault_at, 0.0) << "frozen report never faulted";
  // Faults once the moved command is one the ECU must have sampled: after throttle_feedback_delay.
  EXPECT_GE(fault_at - moved, p.throttle_feedback_delay - 1e-9);
  EXPECT_LE(fault_at - moved, p.throttle_feedback_delay + p.period + 1e-9);
  EXPECT_EQ(r.jc.getOutput().jets[0].command, TurbineCommand::Stop);
  EXPECT_TRUE(hasEvent(r.jc, "state", "throttle frozen"));
  EXPECT_TRUE(hasEvent(r.jc, "state", "stuck throttle"));
}

// No false alarm from the frozen-report check: a hover-like command that
// wanders by 0.1-1 % per cycle, through an ECU whose lag jumps between one and
// two cycles (a command skipped, one reported twice), never faults; nor does
// a command that holds still (the report then holds still too).
TEST(JetControlThrottleFeedback, WanderingCommandAndJitteryEcuIsNoFault) {
  EcuRig r;
  r.bringToRunning(70.0);
  r.syncEcu();
  const double start = r.in.now;
  for (int k = 0; k < 300; ++k) {
    const double t = r.in.now - start;
    r.lag = (k / 7) % 2 ? 1 : 2;
    r.setSetpoint(70.0 + 1.5 * std::sin(1.3 * t) + 0.4 * std::sin(7.1 * t));
    const JetControlOutput& out = r.ecuStep();
    for (std::size_t i = 0; i < kJetCount; ++i) ASSERT_EQ(out.jets[i].state, TurbineState::Running) << "t=" << t;
  }
  EXPECT_GT(r.jc.getOutput().frozen_command_span[0], r.p.throttle_frozen_command_span) << "the check was exercised";
  r.setSetpoint(72.0);
  r.ecuRunFor(3.0);
  for (const auto& j : r.jc.getOutput().jets) EXPECT_EQ(j.state, TurbineState::Running);
  EXPECT_FALSE(hasEvent(r.jc, "state", "stuck throttle"));
}

// A mismatch shorter than the debounce, or within the tolerance, is no fault.
TEST(JetControlThrottleFeedback, ShortOrSmallMismatchIsNoFault) {
  {
    EcuRig r;
    r.bringToRunning(40.0);
    r.syncEcu();
    r.offset = 20.0;
    r.offset_from = r.in.now + 1.0;
    r.offset_to = r.offset_from + r.p.throttle_feedback_debounce - 0.1;
    r.ecuRunFor(3.0);
    EXPECT_NEAR(r.max_error, 20.0, 1e-9) << "the blip was seen";
    EXPECT_EQ(r.jc.getOutput().jets[0].state, TurbineState::Running);
  }
  {
    EcuRig r;
    r.bringToRunning(40.0);
    r.syncEcu();
    r.offset = r.p.throttle_feedback_tolerance - 0.5;
    r.offset_from = r.in.now;
    r.ecuRunFor(3.0);
    EXPECT_EQ(r.jc.getOutput().jets[0].state, TurbineState::Running);
  }
  {
    // No reported throttle (NaN, an ECU without the field): no check.
    Rig r;
    r.bringToRunning(40.0);
    r.runFor(3.0);
    EXPECT_EQ(r.jc.getOutput().jets[0].state, TurbineState::Running);
    EXPECT_EQ(r.jc.getOutput().throttle_feedback_error[0], 0.0);
  }
}

TEST(JetControlThrottleFeedback, ParametersAreValidatedAndReadFromYaml) {
  auto p = defaults();
  p.throttle_feedback_tolerance = 0.0;
  try {
    validate(p);
    FAIL() << "tolerance 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'throttle_feedback_tolerance'"), std::string::npos) << e.what();
  }
  const std::string file = ::testing::TempDir() + "/jet_control_feedback.yaml";
  std::ofstream(file) << "throttle_feedback_tolerance: 8.0\nthrottle_feedback_delay: 0.35\n"
                         "throttle_feedback_debounce: 0.5\n";
  const auto q = loadJetControlParameters(file, defaults().turbine);
  EXPECT_EQ(q.throttle_feedback_tolerance, 8.0);
  EXPECT_EQ(q.throttle_feedback_delay, 0.35);
  EXPECT_EQ(q.throttle_feedback_debounce, 0.5);
  auto bad = defaults();
  bad.throttle_frozen_window = bad.throttle_feedback_delay;
  EXPECT_THROW(validate(bad), std::invalid_argument);
  bad = defaults();
  bad.throttle_echo_resolution = bad.throttle_frozen_command_span;
  EXPECT_THROW(validate(bad), std::invalid_argument);
  std::ofstream(file) << "throttle_frozen_window: 0.9\nthrottle_frozen_command_span: 0.4\n"
                         "throttle_echo_resolution: 0.1\n";
  const auto f = loadJetControlParameters(file, defaults().turbine);
  EXPECT_EQ(f.throttle_frozen_window, 0.9);
  EXPECT_EQ(f.throttle_frozen_command_span, 0.4);
  EXPECT_EQ(f.throttle_echo_resolution, 0.1);
}
