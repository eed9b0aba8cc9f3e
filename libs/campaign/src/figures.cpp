#include "ironflight/campaign/figures.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

namespace ironflight::campaign {

const std::vector<std::string>& knownFigures() {
  static const std::vector<std::string> names = {
      "sim_duration_s",
      "wall_duration_s",
      "real_time_factor",
      "tracking.samples",
      "tracking.com_rmse_m.x",
      "tracking.com_rmse_m.y",
      "tracking.com_rmse_m.z",
      "tracking.com_max_error_m.x",
      "tracking.com_max_error_m.y",
      "tracking.com_max_error_m.z",
      "tracking.max_attitude_error_deg",
      "tracking.max_attitude_error_at_s",
      "estimation.samples",
      "estimation.base_position_rmse_m",
      "estimation.base_position_max_error_m",
      "estimation.base_orientation_max_error_deg",
      "flight.time_airborne_s",
      "flight.initial_com_z_m",
      "flight.max_com_z_m",
      "controller.cycles",
      "controller.deadline_misses",
      "controller.max_cycle_lateness_s",
      "controller.command_latency.samples",
      "controller.command_latency.median_s",
      "controller.command_latency.p99_s",
      "controller.command_latency.max_s",
      "safety_events.count",
      "detection_latency_s",
  };
  return names;
}

bool isWallClockFigure(const std::string& name) { return name == "wall_duration_s" || name == "real_time_factor"; }

namespace {

// The node at a dotted path, or an undefined node.
YAML::Node at(const YAML::Node& root, const std::string& dotted) {
  YAML::Node n = YAML::Clone(root);
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = dotted.find('.', start);
    const std::string key = dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!n.IsMap() || !n[key]) return YAML::Node(YAML::NodeType::Undefined);
    n = n[key];
    if (dot == std::string::npos) return n;
    start = dot + 1;
  }
}

// The latency the mission runner printed in the expect step's message: "..., L s after the fault".
bool latencyFromMessage(const std::string& message, double& out) {
  const std::string tail = " s after the fault";
  const std::size_t end = message.rfind(tail);
  if (end == std::string::npos) return false;
  const std::size_t begin = message.rfind(", ", end);
  if (begin == std::string::npos) return false;
  const std::string number = message.substr(begin + 2, end - begin - 2);
  char* stop = nullptr;
  out = std::strtod(number.c_str(), &stop);
  return stop && *stop == '\0' && !number.empty();
}

}  // namespace

Judgement judgeSummary(const std::string& summary_path, const CampaignFile& campaign, const Sample& sample) {
  Judgement j;
  if (!std::filesystem::is_regular_file(summary_path)) {
    j.verdict = "ERROR";
    j.reason = "no mission summary written";
    return j;
  }
  YAML::Node s;
  try {
    s = YAML::LoadFile(summary_path);
  } catch (const YAML::Exception& e) {
    j.verdict = "ERROR";
    j.reason = "unreadable mission summary: " + std::string(e.what());
    return j;
  }
  const std::string result = s["result"] ? s["result"].as<std::string>() : "";
  const std::string reason = s["reason"] ? s["reason"].as<std::string>() : "";
  const bool fault_sample = sample.parameters.count("fault") > 0;

  if (const YAML::Node events = s["safety_events"]["events"]; events && events.IsSequence())
    for (const auto& e : events) {
      if (!e["kind"] || e["kind"].as<std::string>() != "fired" || !e["rule"]) continue;
      const std::string rule = e["rule"].as<std::string>();
      if (std::find(j.fired_rules.begin(), j.fired_rules.end(), rule) == j.fired_rules.end())
        j.fired_rules.push_back(rule);
    }

  bool expect_ok = false;
  double latency = 0.0;
  bool have_latency = false;
  if (const YAML::Node steps = s["steps"]; steps && steps.IsSequence())
    for (const auto& st : steps) {
      const std::string step = st["step"] ? st["step"].as<std::string>() : "";
      if (step.rfind("expect", 0) != 0) continue;
      expect_ok = st["ok"] && st["ok"].as<bool>();
      if (expect_ok && st["message"]) have_latency = latencyFromMessage(st["message"].as<std::string>(), latency);
    }

  for (const auto& name : campaign.figures) {
    if (name == "detection_latency_s") {
      if (fault_sample && have_latency) j.figures[name] = latency;
      continue;
    }
    const YAML::Node n = at(s, name);
    if (!n.IsDefined() || !n.IsScalar()) continue;
    try {
      j.figures[name] = n.as<double>();
    } catch (const YAML::Exception&) {}
  }

  if (result == "OK" && (!fault_sample || expect_ok)) {
    j.verdict = "PASS";
  } else if (result == "OK") {
    j.verdict = "FAIL";
    j.reason = "the mission has no successful expect step for the fault";
  } else if (result.empty()) {
    j.verdict = "ERROR";
    j.reason = "mission summary without a result";
  } else {
    j.verdict = "FAIL";
    j.reason = result + ": " + reason;
  }
  return j;
}

}  // namespace ironflight::campaign
