// The `mission:` schema: valid steps, and errors naming file:line.
#include <gtest/gtest.h>

#include <algorithm>

#include <string>

#include "ironflight/mission/mission_config.hpp"

using namespace ironflight::mission;

namespace {

const std::string kHead =
    "name: m\n"                                                            // 1
    "components:\n"                                                        // 2
    "  - {name: plant, type: ironflight/Plant}\n"                          // 3
    "  - {name: jet_control, type: ironflight/JetControl}\n"               // 4
    "  - {name: safety_supervisor, type: ironflight/SafetySupervisor}\n";  // 5

MissionConfig parse(const std::string& mission_text) {
  const auto launch = ironflight::framework::parseLaunchConfig(kHead + mission_text, "test.yaml");
  return missionFromLaunchConfig(launch);
}

// The error message of parsing, or "" if it parsed.
std::string errorOf(const std::string& mission_text) {
  try {
    parse(mission_text);
  } catch (const MissionConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(MissionConfig, NoMissionSectionIsNotPresent) { EXPECT_FALSE(parse("").present); }

TEST(MissionConfig, ParsesEveryStepKindAndExpandsAll) {
  const MissionConfig m = parse(
      "mission:\n"                                                        // 6
      "  steps:\n"                                                        // 7
      "    - {transition: configure, components: [all]}\n"                // 8
      "    - {transition: activate, components: [plant, jet_control]}\n"  // 9
      "    - {safety_command: arm}\n"                                     // 10
      "    - {wait: jets_lit, timeout: 20}\n"                             // 11
      "    - {safety_command: disarm, timeout: 2.5}\n"                    // 12
      "    - {wait: time, timeout: 1}\n"                                  // 13
      "  abort_on: [jets_shutdown, controller_failed]\n"
      "  progress_period: 0.5\n");
  ASSERT_TRUE(m.present);
  ASSERT_EQ(m.steps.size(), 6u);
  EXPECT_EQ(m.steps[0].kind, StepKind::Transition);
  EXPECT_EQ(m.steps[0].components, (std::vector<std::string>{"plant", "jet_control", "safety_supervisor"}));
  EXPECT_EQ(m.steps[0].line, 8);
  EXPECT_EQ(m.steps[1].transition, "activate");
  EXPECT_EQ(m.steps[1].components, (std::vector<std::string>{"plant", "jet_control"}));
  EXPECT_EQ(m.steps[2].kind, StepKind::SafetyCommand);
  EXPECT_EQ(m.steps[2].command, SafetyCommandKind::Arm);
  EXPECT_DOUBLE_EQ(m.steps[2].timeout_s, 5.0);  // default confirmation timeout
  EXPECT_EQ(m.steps[3].kind, StepKind::Wait);
  EXPECT_EQ(m.steps[3].condition, WaitCondition::JetsLit);
  EXPECT_DOUBLE_EQ(m.steps[3].timeout_s, 20.0);
  EXPECT_EQ(m.steps[3].line, 11);
  EXPECT_DOUBLE_EQ(m.steps[4].timeout_s, 2.5);
  EXPECT_EQ(m.steps[5].condition, WaitCondition::Time);
  EXPECT_EQ(m.abort_on, (std::vector<AbortCondition>{AbortCondition::JetsShutdown, AbortCondition::ControllerFailed}));
  EXPECT_DOUBLE_EQ(m.progress_period_s, 0.5);
  EXPECT_EQ(m.steps[3].describe(), "wait jets_lit (timeout 20 s)");
}

TEST(MissionConfig, ErrorsNameFileAndLine) {
  // line 8: unknown component
  EXPECT_EQ(errorOf("mission:\n  steps:\n    - {transition: activate, components: [plant, rocket]}\n")
                .rfind("test.yaml:8: mission step names unknown component 'rocket'", 0),
            0u)
      << errorOf("mission:\n  steps:\n    - {transition: activate, components: [plant, rocket]}\n");
  // wait without a timeout
  EXPECT_EQ(errorOf("mission:\n  steps:\n    - {transition: configure, components: [all]}\n    - {wait: jets_lit}\n"),
            "test.yaml:9: a wait step needs 'timeout' (simulated seconds)");
  // unknown wait condition, with the allowed list
  const std::string w = errorOf("mission:\n  steps:\n    - {wait: airborne, timeout: 3}\n");
  EXPECT_EQ(w.rfind("test.yaml:8: unknown wait condition 'airborne' (", 0), 0u) << w;
  EXPECT_NE(w.find("jets_lit"), std::string::npos) << w;
  // two kinds in one step
  EXPECT_EQ(errorOf("mission:\n  steps:\n    - {safety_command: arm, wait: armed, timeout: 1}\n"),
            "test.yaml:8: a mission step needs exactly one of 'transition', 'safety_command', 'wait', 'fault', "
            "'expect'");
  // negative timeout: the line of the value
  EXPECT_EQ(errorOf("mission:\n  steps:\n    - wait: jets_off\n      timeout: -1\n"),
            "test.yaml:9: timeout must be > 0 (simulated seconds)");
  // unknown transition, safety command, abort condition, key
  EXPECT_EQ(errorOf("mission:\n  steps:\n    - {transition: launch, components: [all]}\n")
                .rfind("test.yaml:8: unknown transition 'launch'", 0),
            0u);
  EXPECT_EQ(errorOf("mission:\n  steps:\n    - {safety_command: fire}\n")
                .rfind("test.yaml:8: unknown safety_command 'fire'", 0),
            0u);
  EXPECT_EQ(errorOf("mission:\n  steps:\n    - {wait: armed, timeout: 1}\n  abort_on: [tipping]\n")
                .rfind("test.yaml:9: unknown abort condition 'tipping'", 0),
            0u);
  EXPECT_EQ(errorOf("mission:\n  steps:\n    - {wait: armed, timeout: 1}\n  speed: 3\n")
                .rfind("test.yaml:9: unknown key 'speed' in mission", 0),
            0u);
  EXPECT_EQ(errorOf("mission:\n  steps: []\n"), "test.yaml:7: 'steps' must be a non-empty list");
  EXPECT_EQ(errorOf("mission:\n  progress_period: 1\n"), "test.yaml:7: mission needs 'steps'");
  EXPECT_EQ(errorOf("mission:\n  steps:\n    - {wait: armed, timeout: soon}\n"),
            "test.yaml:8: 'timeout' must be a number");
  EXPECT_EQ(errorOf("mission:\n  steps:\n    - {wait: armed, timeout: 1}\n  progress_period: -2\n"),
            "test.yaml:9: progress_period must be >= 0");
  EXPECT_EQ(errorOf("mission:\n  steps:\n    - {wait: armed, timeout: 1}\n  tip_over_deg: 0\n"),
            "test.yaml:9: tip_over_deg must be in (0, 180)");
}

TEST(MissionConfig, ErrorIsALaunchError) {
  // The launcher reports LaunchError the same way for every schema error.
  EXPECT_THROW(parse("mission:\n  steps:\n    - {wait: nope, timeout: 1}\n"), ironflight::framework::LaunchError);
}

TEST(MissionConfig, TheShippedTakeoffSquareConfigParses) {
  const char* src = std::getenv("IRONFLIGHT_SOURCE_DIR");
  ASSERT_NE(src, nullptr);
  const auto launch = ironflight::framework::loadLaunchConfig(std::string(src) + "/launch_configs/takeoff_square.yaml");
  const MissionConfig m = missionFromLaunchConfig(launch);
  ASSERT_TRUE(m.present);
  ASSERT_GE(m.steps.size(), 5u);
  bool waits_landed = false;
  for (const auto& s : m.steps) waits_landed |= s.kind == StepKind::Wait && s.condition == WaitCondition::Landed;
  EXPECT_TRUE(waits_landed);
  EXPECT_FALSE(m.abort_on.empty());
  // A robot that tipped over on landing is a failed mission.
  EXPECT_NE(std::find(m.abort_on.begin(), m.abort_on.end(), AbortCondition::TippedOver), m.abort_on.end());
  EXPECT_EQ(m.tip_over_deg, 10.0);
}

TEST(MissionConfig, ParsesFaultAndExpectSteps) {
  const auto m = parse(
      "mission:\n"                                                                                 // 6
      "  steps:\n"                                                                                 // 7
      "    - {fault: imu, kind: 'off'}\n"                                                          // 8
      "    - {fault: jet_0, kind: thrust_loss, magnitude: 0.3, duration: 2, delay: 0.5}\n"         // 9
      "    - {expect: jets_shutdown, rules: [estimator_unhealthy, 'jet_fault[0]'], timeout: 1}\n"  // 10
      "    - {expect: land, timeout: 2.5}\n");                                                     // 11
  ASSERT_EQ(m.steps.size(), 4u);
  EXPECT_EQ(m.steps[0].kind, StepKind::Fault);
  EXPECT_EQ(m.steps[0].fault_target, "imu");
  EXPECT_EQ(m.steps[0].fault_kind, "off");
  EXPECT_EQ(m.steps[0].fault_duration_s, 0.0);
  EXPECT_EQ(m.steps[0].fault_service, "/plant/inject_fault");
  EXPECT_EQ(m.steps[1].fault_magnitude, 0.3);
  EXPECT_EQ(m.steps[1].fault_duration_s, 2.0);
  EXPECT_EQ(m.steps[1].fault_delay_s, 0.5);
  EXPECT_EQ(m.steps[1].describe(), "fault jet_0 thrust_loss magnitude 0.3 for 2 s in 0.5 s");
  EXPECT_EQ(m.steps[2].kind, StepKind::Expect);
  EXPECT_EQ(m.steps[2].expect_action, ExpectedAction::JetsShutdown);
  EXPECT_EQ(m.steps[2].expect_rules, (std::vector<std::string>{"estimator_unhealthy", "jet_fault[0]"}));
  EXPECT_EQ(m.steps[2].timeout_s, 1.0);
  EXPECT_EQ(m.steps[2].line, 10);
  EXPECT_EQ(m.steps[3].expect_action, ExpectedAction::Land);
  EXPECT_TRUE(m.steps[3].expect_rules.empty());
  EXPECT_EQ(m.steps[3].describe(), "expect land (timeout 2.5 s)");
}

TEST(MissionConfig, FaultAndExpectErrorsNameTheLine) {
  EXPECT_EQ(errorOf("mission:\n  steps:\n    - {fault: imu}\n"),
            "test.yaml:8: a fault step needs 'kind' (off, flameout, snag, ...: docs/plant_node.md)");
  EXPECT_EQ(errorOf("mission:\n  steps:\n    - {fault: imu, kind: 'off', delay: -1}\n"),
            "test.yaml:8: delay must be >= 0 (simulated seconds)");
  EXPECT_EQ(errorOf("mission:\n  steps:\n    - {fault: imu, kind: 'off', start: 3}\n"),
            "test.yaml:8: unknown key 'start' in a fault step (allowed: delay, duration, fault, kind, magnitude, "
            "service)");
  EXPECT_EQ(errorOf("mission:\n  steps:\n    - {expect: explode, timeout: 1}\n"),
            "test.yaml:8: unknown expected action 'explode' (jets_shutdown, land)");
  EXPECT_EQ(errorOf("mission:\n  steps:\n    - {expect: land}\n"),
            "test.yaml:8: an expect step needs 'timeout' (simulated seconds)");
  EXPECT_EQ(errorOf("mission:\n  steps:\n    - {expect: land, rules: estimator_stale, timeout: 1}\n"),
            "test.yaml:8: 'rules' must be a list of rule names");
  EXPECT_EQ(errorOf("mission:\n  steps:\n    - {expect: land, wait: time, timeout: 1}\n"),
            "test.yaml:8: a mission step needs exactly one of 'transition', 'safety_command', 'wait', 'fault', "
            "'expect'");
}
