// MissionRunner: runs a launch config's `mission:` steps in the launcher's
// process (docs/mission.md). It is a framework Node whose subscriptions take
// samples in the middleware's threads (no executor, so it never delays the
// lockstep executor); the high-rate topics (/ground_truth/*) are read
// best-effort. When the plant lists it among its lockstep participants
// (joinMissionRunnerToLockstep) it takes its decisions on simulated-time
// ticks the plant waits for (RunnerLockstep, "Deterministic missions"), so a
// mission repeats tick for tick; otherwise it only observes (/clock best effort).
//
// Subscribes: /clock, /flight/reference, /controller/status, /safety/status,
// /safety/events, /jets/telemetry, /ground_truth/com, /ground_truth/base,
// /estimation/base (base estimate vs ground truth in the summary).
// Publishes: /safety/command (safety_command steps).
// Drives lifecycle transitions through the launcher's LifecycleManager.
//
//   MissionRunner runner(ctx, launch, missionFromLaunchConfig(launch), manager);
//   MissionSummary s = runner.run(options);   // steps, progress lines, abort checks
//   ... bring the graph down ...
//   finishMission(s, options);                // prints the summary, writes the YAML
#pragma once

#include <cstdint>
#include <functional>
#include <iostream>
#include <memory>
#include <string>

#include "ironflight/framework/lifecycle_manager.hpp"
#include "ironflight/mission/mission_config.hpp"
#include "ironflight/mission/mission_monitor.hpp"
#include "ironflight/mission/mission_summary.hpp"

namespace ironflight::mission {

struct MissionRunOptions {
  // e.g. Ctrl-C or SIGTERM: the mission is aborted in order: the supervisor is
  // told to shut the jets down (EMERGENCY_STOP on /safety/command) and the runner
  // keeps simulated time going until every turbine is off (at most
  // shutdown_timeout_s simulated), then the summary says ABORTED.
  std::function<bool()> stop_requested;
  // A second request (another Ctrl-C): stop waiting for the turbines.
  std::function<bool()> force_stop_requested;
  double shutdown_timeout_s = 30.0;
  double wall_limit_s = 0.0;  // > 0: the mission fails when it runs longer (wall seconds)
  std::string summary_path;   // --summary FILE; empty: next to the bag, or none
  std::ostream* out = &std::cout;
};

// The runner's node (fully qualified).
inline const std::string kMissionRunnerNode = "/_mission_runner";
// Simulated time between two of the runner's decisions in a lockstep loop:
// a step begins on the first plant tick at or after a multiple of it.
inline constexpr std::int64_t kMissionDecisionPeriodNs = 10000000;

// Makes the runner a participant of the launch config's lockstep loop: appends
// kMissionRunnerNode to the lockstep_participants of every component with
// `lockstep: true` that lists participants (the plant). The launcher calls it
// in every process when the mission runs (not with --manual).
void joinMissionRunnerToLockstep(framework::LaunchConfig& launch);

class MissionRunner {
 public:
  // Creates the node kMissionRunnerNode in `context` and subscribes at once (lockstep if the launch's plant lists it);
  // `launch` and `manager` are kept by reference and must outlive the runner.
  MissionRunner(framework::Context& context, const framework::LaunchConfig& launch, MissionConfig mission,
                framework::LifecycleManager& manager);
  ~MissionRunner();

  // Runs every step in order; returns at the first failure or after the last
  // step. The summary has no bag path yet (finishMission adds it).
  MissionSummary run(const MissionRunOptions& options);
  // What the runner observed so far (fed from its subscriptions, in the middleware's threads).
  MissionMonitor& monitor();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Where the YAML summary goes: `summary_flag` if set, else <bag_path>.mission.yaml
// when recorded, else "" (not written).
std::string summaryPathFor(const std::string& summary_flag, const std::string& bag_path);

// Adds the bag path, prints the summary to options.out and writes the YAML
// (summaryPathFor). Returns the exit code: 0 when the mission succeeded.
int finishMission(MissionSummary& summary, const MissionRunOptions& options, const std::string& bag_path);

// `--summary FILE` (or --summary=FILE) on ironflight launch: removes it from argv.
std::string takeSummaryFlag(std::vector<std::string>& argv);

}  // namespace ironflight::mission
