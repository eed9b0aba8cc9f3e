#include "ironflight/mission/mission_config.hpp"

#include "ironflight/config/yaml_reader.hpp"

#include <map>
#include <set>
#include <sstream>

namespace ironflight::mission {

namespace {

using Reader = config::YamlReader<MissionConfigError>;

template <class E>
E pick(const Reader& r, const YAML::Node& n, const std::string& key, const std::map<std::string, E>& options) {
  const std::string v = r.scalar(n, key);
  const auto it = options.find(v);
  if (it == options.end()) {
    std::string allowed;
    for (const auto& [k, e] : options) allowed += (allowed.empty() ? "" : ", ") + k;
    r.fail(n, "unknown " + key + " '" + v + "' (" + allowed + ")");
  }
  return it->second;
}

const std::map<std::string, WaitCondition> kWaits = {{"jets_lit", WaitCondition::JetsLit},
                                                     {"jets_off", WaitCondition::JetsOff},
                                                     {"jets_stopped", WaitCondition::JetsStopped},
                                                     {"landed", WaitCondition::Landed},
                                                     {"armed", WaitCondition::Armed},
                                                     {"disarmed", WaitCondition::Disarmed},
                                                     {"time", WaitCondition::Time}};
const std::map<std::string, SafetyCommandKind> kCommands = {{"arm", SafetyCommandKind::Arm},
                                                            {"disarm", SafetyCommandKind::Disarm},
                                                            {"emergency_stop", SafetyCommandKind::EmergencyStop},
                                                            {"reset", SafetyCommandKind::Reset}};
const std::map<std::string, AbortCondition> kAborts = {{"jets_shutdown", AbortCondition::JetsShutdown},
                                                       {"land", AbortCondition::Land},
                                                       {"controller_failed", AbortCondition::ControllerFailed},
                                                       {"jet_fault", AbortCondition::JetFault},
                                                       {"tipped_over", AbortCondition::TippedOver}};

const std::map<std::string, ExpectedAction> kExpects = {{"land", ExpectedAction::Land},
                                                        {"jets_shutdown", ExpectedAction::JetsShutdown}};

template <class E>
std::string nameOf(const std::map<std::string, E>& m, E e) {
  for (const auto& [k, v] : m)
    if (v == e) return k;
  return "?";
}

}  // namespace

std::string toString(WaitCondition c) { return nameOf(kWaits, c); }
std::string toString(SafetyCommandKind c) { return nameOf(kCommands, c); }
std::string toString(AbortCondition c) { return nameOf(kAborts, c); }
std::string toString(ExpectedAction a) { return nameOf(kExpects, a); }

std::string MissionStep::describe() const {
  std::ostringstream s;
  switch (kind) {
    case StepKind::Transition: {
      s << transition;
      for (const auto& c : components) s << " " << c;
      break;
    }
    case StepKind::SafetyCommand: s << "safety_command " << toString(command); break;
    case StepKind::Wait:
      s << "wait " << toString(condition) << " (" << (condition == WaitCondition::Time ? "" : "timeout ") << timeout_s
        << " s)";
      break;
    case StepKind::Fault:
      s << "fault " << fault_target << " " << fault_kind;
      if (fault_magnitude != 0.0) s << " magnitude " << fault_magnitude;
      if (fault_duration_s > 0.0) s << " for " << fault_duration_s << " s";
      if (fault_delay_s > 0.0) s << " in " << fault_delay_s << " s";
      break;
    case StepKind::Expect: {
      s << "expect " << toString(expect_action);
      if (!expect_rules.empty()) {
        s << " from";
        for (std::size_t i = 0; i < expect_rules.size(); ++i) s << (i ? " / " : " ") << expect_rules[i];
      }
      s << " (timeout " << timeout_s << " s)";
      break;
    }
  }
  return s.str();
}

MissionConfig parseMissionConfig(const YAML::Node& mission, const std::string& file,
                                 const std::vector<std::string>& component_names) {
  MissionConfig m;
  if (!mission || mission.IsNull()) return m;
  const Reader r{file};
  r.allowOnly(mission, "mission", {"steps", "abort_on", "progress_period", "clock_stall_timeout", "tip_over_deg"});
  m.present = true;
  m.line = static_cast<int>(mission.Mark().line + 1);
  m.progress_period_s = r.num(mission, "progress_period", 1.0);
  if (m.progress_period_s < 0) r.fail(mission["progress_period"], "progress_period must be >= 0");
  m.tip_over_deg = r.num(mission, "tip_over_deg", 10.0);
  if (!(m.tip_over_deg > 0 && m.tip_over_deg < 180))
    r.fail(mission["tip_over_deg"], "tip_over_deg must be in (0, 180)");
  m.clock_stall_timeout_s = r.num(mission, "clock_stall_timeout", 30.0);
  if (m.clock_stall_timeout_s <= 0) r.fail(mission["clock_stall_timeout"], "clock_stall_timeout must be > 0");

  if (const YAML::Node abort = mission["abort_on"]) {
    if (!abort.IsSequence()) r.fail(abort, "'abort_on' must be a list");
    for (const auto& a : abort) m.abort_on.push_back(pick(r, a, "abort condition", kAborts));
  }

  const YAML::Node steps = mission["steps"];
  if (!steps) r.fail(mission, "mission needs 'steps'");
  if (!steps.IsSequence() || steps.size() == 0) r.fail(steps, "'steps' must be a non-empty list");
  const std::set<std::string> known(component_names.begin(), component_names.end());
  for (const auto& s : steps) {
    if (!s.IsMap()) r.fail(s, "a mission step must be a mapping");
    MissionStep step;
    step.line = static_cast<int>(s.Mark().line + 1);
    const int kinds = (s["transition"] ? 1 : 0) + (s["safety_command"] ? 1 : 0) + (s["wait"] ? 1 : 0) +
                      (s["fault"] ? 1 : 0) + (s["expect"] ? 1 : 0);
    if (kinds != 1)
      r.fail(s, "a mission step needs exactly one of 'transition', 'safety_command', 'wait', 'fault', 'expect'");
    if (s["transition"]) {
      r.allowOnly(s, "a transition step", {"transition", "components"});
      step.kind = StepKind::Transition;
      step.transition = r.scalar(s["transition"], "transition");
      static const std::set<std::string> ok = {"configure", "activate", "deactivate", "cleanup", "shutdown"};
      if (!ok.count(step.transition))
        r.fail(s["transition"],
               "unknown transition '" + step.transition + "' (configure, activate, deactivate, cleanup, shutdown)");
      const YAML::Node comps = s["components"];
      if (!comps) r.fail(s, "a transition step needs 'components'");
      if (!comps.IsSequence() || comps.size() == 0) r.fail(comps, "'components' must be a non-empty list");
      for (const auto& c : comps) {
        const std::string name = r.scalar(c, "components");
        if (name == "all") {
          step.components.insert(step.components.end(), component_names.begin(), component_names.end());
        } else if (!known.count(name)) {
          r.fail(c, "mission step names unknown component '" + name + "'");
        } else {
          step.components.push_back(name);
        }
      }
    } else if (s["safety_command"]) {
      r.allowOnly(s, "a safety_command step", {"safety_command", "timeout"});
      step.kind = StepKind::SafetyCommand;
      step.command = pick(r, s["safety_command"], "safety_command", kCommands);
      step.timeout_s = r.num(s, "timeout", 5.0);
      if (step.timeout_s <= 0) r.fail(s["timeout"], "timeout must be > 0 (simulated seconds)");
    } else if (s["fault"]) {
      r.allowOnly(s, "a fault step", {"fault", "kind", "duration", "magnitude", "delay", "service"});
      step.kind = StepKind::Fault;
      step.fault_target = r.scalar(s["fault"], "fault");
      if (step.fault_target.empty())
        r.fail(s["fault"], "'fault' names the plant's fault target (imu, jet_0, tether, ...)");
      if (!s["kind"]) r.fail(s, "a fault step needs 'kind' (off, flameout, snag, ...: docs/plant_node.md)");
      step.fault_kind = r.scalar(s["kind"], "kind");
      step.fault_duration_s = r.num(s, "duration", 0.0);
      if (step.fault_duration_s < 0) r.fail(s["duration"], "duration must be >= 0 (simulated seconds, 0 = permanent)");
      step.fault_magnitude = r.num(s, "magnitude", 0.0);
      step.fault_delay_s = r.num(s, "delay", 0.0);
      if (step.fault_delay_s < 0) r.fail(s["delay"], "delay must be >= 0 (simulated seconds)");
      if (s["service"]) step.fault_service = r.scalar(s["service"], "service");
    } else if (s["expect"]) {
      r.allowOnly(s, "an expect step", {"expect", "rules", "timeout"});
      step.kind = StepKind::Expect;
      step.expect_action = pick(r, s["expect"], "expected action", kExpects);
      if (const YAML::Node rules = s["rules"]) {
        if (!rules.IsSequence()) r.fail(rules, "'rules' must be a list of rule names");
        for (const auto& n : rules) step.expect_rules.push_back(r.scalar(n, "rules"));
      }
      if (!s["timeout"]) r.fail(s, "an expect step needs 'timeout' (simulated seconds)");
      step.timeout_s = r.num(s, "timeout", 0.0);
      if (step.timeout_s <= 0) r.fail(s["timeout"], "timeout must be > 0 (simulated seconds)");
    } else {
      r.allowOnly(s, "a wait step", {"wait", "timeout"});
      step.kind = StepKind::Wait;
      step.condition = pick(r, s["wait"], "wait condition", kWaits);
      if (!s["timeout"]) r.fail(s, "a wait step needs 'timeout' (simulated seconds)");
      step.timeout_s = r.num(s, "timeout", 0.0);
      if (step.timeout_s <= 0) r.fail(s["timeout"], "timeout must be > 0 (simulated seconds)");
    }
    m.steps.push_back(step);
  }
  return m;
}

MissionConfig missionFromLaunchConfig(const framework::LaunchConfig& launch) {
  std::vector<std::string> names;
  for (const auto& c : launch.components) names.push_back(c.name);
  return parseMissionConfig(launch.extra, launch.file, names);
}

}  // namespace ironflight::mission
