// The closing summary of a mission run: result, durations, tracking figures
// (from MissionMonitor::statistics()), safety events, the steps done, and the
// bag path when the run was recorded. Printed as text and written as YAML.
#pragma once

#include <string>
#include <vector>

#include "ironflight/mission/mission_monitor.hpp"

namespace ironflight::mission {

struct StepRecord {
  std::string step;                           // MissionStep::describe()
  int line = 0;                               // launch config line
  double sim_start_s = 0.0, sim_end_s = 0.0;  // NaN when /clock was not yet running
  bool ok = false;
  std::string message;
};

struct MissionSummary {
  std::string launch_name;
  std::string launch_file;
  bool ok = false;
  bool aborted = false;  // stopped from outside (signal) before the end: result ABORTED
  std::string reason;    // why it failed or was aborted (empty when ok)
  double sim_duration_s = 0.0;
  double wall_duration_s = 0.0;
  double real_time_factor = 0.0;  // sim / wall
  FlightStatistics flight;
  std::vector<StepRecord> steps;
  std::string bag_path;  // empty: not recorded
  // Processes of the launch that died during the run ("process 'x' (pid N) killed by signal 9 (Killed)").
  std::vector<std::string> lost_processes;
};

// Fills the durations from the statistics and the wall time.
MissionSummary makeSummary(const std::string& launch_name, const std::string& launch_file, bool ok,
                           const std::string& reason, double wall_duration_s, const FlightStatistics& flight,
                           std::vector<StepRecord> steps, const std::string& bag_path);

// Lines for the terminal, each starting with "[mission] ".
std::string formatSummary(const MissionSummary& s);
// The same as a YAML document (keys documented in docs/mission.md).
std::string summaryToYaml(const MissionSummary& s);
// Writes summaryToYaml to `path` (parent directories created); throws std::runtime_error on failure.
void writeSummaryYaml(const MissionSummary& s, const std::string& path);

}  // namespace ironflight::mission
