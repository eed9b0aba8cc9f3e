#include "ironflight/mission/mission_summary.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace ironflight::mission {

MissionSummary makeSummary(const std::string& launch_name, const std::string& launch_file, bool ok,
                           const std::string& reason, double wall_duration_s, const FlightStatistics& flight,
                           std::vector<StepRecord> steps, const std::string& bag_path) {
  MissionSummary s;
  s.launch_name = launch_name;
  s.launch_file = launch_file;
  s.ok = ok;
  s.reason = reason;
  s.flight = flight;
  s.sim_duration_s = flight.sim_end_s - flight.sim_start_s;
  s.wall_duration_s = wall_duration_s;
  s.real_time_factor = wall_duration_s > 0 ? s.sim_duration_s / wall_duration_s : 0.0;
  s.steps = std::move(steps);
  s.bag_path = bag_path;
  return s;
}

std::string formatSummary(const MissionSummary& s) {
  std::ostringstream o;
  const auto& f = s.flight;
  o << std::fixed;
  o << "[mission] ===== summary: " << s.launch_name << " =====\n";
  o << "[mission] result: " << (s.ok ? "OK" : (s.aborted ? "ABORTED: " : "FAILED: ") + s.reason) << "\n";
  o << std::setprecision(2) << "[mission] simulated " << s.sim_duration_s << " s, wall " << s.wall_duration_s
    << " s, real-time factor " << std::setprecision(3) << s.real_time_factor << "\n";
  if (f.tracked_samples > 0) {
    o << std::setprecision(4) << "[mission] CoM tracking (ground truth vs /flight/reference, " << f.tracked_samples
      << " samples): RMSE x " << f.com_rmse.x() << " y " << f.com_rmse.y() << " z " << f.com_rmse.z() << " m, max x "
      << f.com_max_error.x() << " y " << f.com_max_error.y() << " z " << f.com_max_error.z() << " m\n";
  } else {
    o << "[mission] CoM tracking: no reference or ground truth to score\n";
  }
  if (f.attitude_samples > 0)
    o << std::setprecision(2) << "[mission] largest attitude error " << f.max_attitude_error_deg
      << " deg at t=" << f.max_attitude_error_at_s << " s\n";
  if (f.estimate_samples > 0)
    o << std::setprecision(4) << "[mission] base estimate vs ground truth (" << f.estimate_samples
      << " samples): position RMSE " << f.estimate_position_rmse << " m, max " << f.estimate_position_max_error
      << " m, orientation max " << std::setprecision(2) << f.estimate_orientation_max_error_deg << " deg\n";
  if (f.has_ground_truth)
    o << std::setprecision(3) << "[mission] airborne " << f.time_airborne_s << " s, max CoM z " << f.max_com_z
      << " m (initial " << f.initial_com_z << " m, +" << (f.max_com_z - f.initial_com_z) << " m)\n";
  else o << "[mission] no ground truth received\n";
  if (f.controller_cycles > 0) {
    o << "[mission] flight controller: " << f.controller_cycles << " cycles, " << f.deadline_misses
      << " deadline misses (latest end " << std::setprecision(1) << 1e3 * f.max_cycle_lateness_s
      << " ms after due); IMU-to-jet-command latency";
    if (f.command_latency_samples > 0)
      o << " median " << 1e3 * f.command_latency_median_s << " ms, p99 " << 1e3 * f.command_latency_p99_s << " ms, max "
        << 1e3 * f.command_latency_max_s << " ms (" << f.command_latency_samples << " commands)\n";
    else o << ": no command sent\n";
  }
  o << "[mission] safety events: " << f.safety_events.size() << "\n";
  for (const auto& e : f.safety_events)
    o << std::setprecision(3) << "[mission]   t=" << e.t << " s " << e.kind << " " << e.rule << " action "
      << actionName(e.action) << " (value " << e.value << ", threshold " << e.threshold << ")\n";
  for (const auto& p : s.lost_processes) o << "[mission] lost " << p << "\n";
  if (!s.bag_path.empty()) o << "[mission] recording: " << s.bag_path << "\n";
  return o.str();
}

namespace {
YAML::Node vec(const Eigen::Vector3d& v) {
  YAML::Node n;
  n["x"] = v.x();
  n["y"] = v.y();
  n["z"] = v.z();
  return n;
}
}  // namespace

std::string summaryToYaml(const MissionSummary& s) {
  const auto& f = s.flight;
  YAML::Node n;
  n["launch"] = s.launch_name;
  n["launch_file"] = s.launch_file;
  n["result"] = s.ok ? "OK" : s.aborted ? "ABORTED" : "FAILED";
  n["reason"] = s.reason;
  n["sim_duration_s"] = s.sim_duration_s;
  n["wall_duration_s"] = s.wall_duration_s;
  n["real_time_factor"] = s.real_time_factor;
  n["tracking"]["samples"] = f.tracked_samples;
  n["tracking"]["com_rmse_m"] = vec(f.com_rmse);
  n["tracking"]["com_max_error_m"] = vec(f.com_max_error);
  n["tracking"]["max_attitude_error_deg"] = f.max_attitude_error_deg;
  n["tracking"]["max_attitude_error_at_s"] = f.max_attitude_error_at_s;
  n["estimation"]["samples"] = f.estimate_samples;
  n["estimation"]["base_position_rmse_m"] = f.estimate_position_rmse;
  n["estimation"]["base_position_max_error_m"] = f.estimate_position_max_error;
  n["estimation"]["base_orientation_max_error_deg"] = f.estimate_orientation_max_error_deg;
  n["flight"]["ground_truth"] = f.has_ground_truth;
  n["flight"]["time_airborne_s"] = f.time_airborne_s;
  n["flight"]["initial_com_z_m"] = f.initial_com_z;
  n["flight"]["max_com_z_m"] = f.max_com_z;
  n["controller"]["cycles"] = f.controller_cycles;
  n["controller"]["deadline_misses"] = f.deadline_misses;
  n["controller"]["max_cycle_lateness_s"] = f.max_cycle_lateness_s;
  n["controller"]["command_latency"]["samples"] = f.command_latency_samples;
  n["controller"]["command_latency"]["median_s"] = f.command_latency_median_s;
  n["controller"]["command_latency"]["p99_s"] = f.command_latency_p99_s;
  n["controller"]["command_latency"]["max_s"] = f.command_latency_max_s;
  n["safety_events"]["count"] = f.safety_events.size();
  YAML::Node events(YAML::NodeType::Sequence);
  for (const auto& e : f.safety_events) {
    YAML::Node ev;
    ev["t"] = e.t;
    ev["kind"] = e.kind;
    ev["rule"] = e.rule;
    ev["action"] = actionName(e.action);
    ev["value"] = e.value;
    ev["threshold"] = e.threshold;
    events.push_back(ev);
  }
  n["safety_events"]["events"] = events;
  YAML::Node steps(YAML::NodeType::Sequence);
  for (const auto& st : s.steps) {
    YAML::Node y;
    y["step"] = st.step;
    y["line"] = st.line;
    y["ok"] = st.ok;
    if (std::isfinite(st.sim_start_s)) y["sim_start_s"] = st.sim_start_s;
    if (std::isfinite(st.sim_end_s)) y["sim_end_s"] = st.sim_end_s;
    if (!st.message.empty()) y["message"] = st.message;
    steps.push_back(y);
  }
  n["steps"] = steps;
  if (!s.lost_processes.empty()) {
    YAML::Node lost(YAML::NodeType::Sequence);
    for (const auto& p : s.lost_processes) lost.push_back(p);
    n["lost_processes"] = lost;
  }
  if (!s.bag_path.empty()) n["bag"] = s.bag_path;
  YAML::Emitter out;
  out << n;
  return std::string(out.c_str()) + "\n";
}

void writeSummaryYaml(const MissionSummary& s, const std::string& path) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write the mission summary to '" + path + "'");
  f << summaryToYaml(s);
  if (!f) throw std::runtime_error("writing the mission summary to '" + path + "' failed");
}

}  // namespace ironflight::mission
