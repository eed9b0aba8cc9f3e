// Timing end to end with the real `ironflight launch` and the whole flight
// stack (plant + estimators + jet control + supervisor + flight controller):
//   - under load: a lockstep mission beside stress-ng saturating both cores
//     gives the same summary as the idle run (simulated time waits for every
//     node, so the load only costs wall time);
//   - wall-clock mode (launch_configs/takeoff_wall_clock.yaml, no lockstep,
//     real-time factor 1): the flight controller's deadline misses and
//     IMU-to-jet-command latency reach the summary;
//   - a flight controller slowed to 13 ms per 5 ms cycle in wall-clock mode
//     is landed by the supervisor's controller_deadline rule.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <set>
#include <string>
#include <thread>

#include "ironflight/testing/dds_test_support.hpp"

namespace {

using ironflight::testing::ShellRun;

std::string tempPath(const std::string& name) {
  const auto p =
      std::filesystem::temp_directory_path() / ("ironflight_timing_" + std::to_string(getpid()) + "_" + name);
  std::filesystem::remove(p);
  return p.string();
}

struct Launched {
  ShellRun run;
  YAML::Node summary;
  double wall_s = 0.0;
};

Launched launch(const std::string& config, const std::string& tag) {
  setenv("ROS_DOMAIN_ID", std::to_string(ironflight::testing::isolatedDomainId()).c_str(), 1);
  const std::string summary = tempPath(tag + ".yaml");
  const auto t0 = std::chrono::steady_clock::now();
  Launched l{ironflight::testing::runIronflight("launch " + config + " --summary " + summary), {}, 0.0};
  l.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (std::filesystem::exists(summary)) l.summary = YAML::LoadFile(summary);
  std::filesystem::remove(summary);
  return l;
}

// Every key of `a` and `b` equal, except the wall-clock ones.
void expectSameSummary(const YAML::Node& a, const YAML::Node& b, const std::string& path = "") {
  static const std::set<std::string> kWallClockKeys = {"wall_duration_s", "real_time_factor"};
  ASSERT_EQ(a.Type(), b.Type()) << path;
  if (a.IsMap()) {
    ASSERT_EQ(a.size(), b.size()) << path;
    for (const auto& kv : a) {
      const std::string key = kv.first.as<std::string>();
      if (kWallClockKeys.count(key)) continue;
      ASSERT_TRUE(b[key]) << path << "/" << key << " missing";
      expectSameSummary(kv.second, b[key], path + "/" + key);
    }
  } else if (a.IsSequence()) {
    ASSERT_EQ(a.size(), b.size()) << path;
    for (std::size_t i = 0; i < a.size(); ++i) expectSameSummary(a[i], b[i], path + "[" + std::to_string(i) + "]");
  } else if (a.IsScalar()) {
    EXPECT_EQ(a.as<std::string>(), b.as<std::string>()) << path;
  }
}

// stress-ng on every core for the scope's lifetime.
class CpuLoad {
 public:
  explicit CpuLoad(int workers) {
    pid_ = fork();
    if (pid_ == 0) {
      const std::string n = std::to_string(workers);
      execlp("stress-ng", "stress-ng", "--cpu", n.c_str(), "--timeout", "600s", "--quiet", static_cast<char*>(nullptr));
      _exit(127);
    }
  }
  // Whether stress-ng is still running (it exits at once when it cannot start).
  bool running() const {
    int status = 0;
    return pid_ > 0 && waitpid(pid_, &status, WNOHANG) == 0;
  }
  ~CpuLoad() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
  }

 private:
  pid_t pid_ = -1;
};

double figure(const YAML::Node& summary, const char* a, const char* b, const char* c = nullptr) {
  const YAML::Node n = c ? summary[a][b][c] : summary[a][b];
  return n ? n.as<double>() : std::nan("");
}

}  // namespace

TEST(MissionTiming, ALockstepMissionUnderFullCpuLoadHasTheIdleSummary) {
  const std::string config = "tools/mission/test/config/stack_short_lockstep.yaml";
  const Launched idle = launch(config, "idle");
  ASSERT_EQ(idle.run.rc, 0) << idle.run.out;
  Launched loaded;
  {
    CpuLoad load(2);  // both cores of the CI machine
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ASSERT_TRUE(load.running()) << "stress-ng did not start (scripts/bootstrap.sh installs it)";
    loaded = launch(config, "loaded");
    EXPECT_TRUE(load.running()) << "stress-ng stopped before the loaded run ended";
  }
  ASSERT_EQ(loaded.run.rc, 0) << loaded.run.out;
  std::cout << "[ figure ] idle run " << idle.wall_s << " s wall, loaded run " << loaded.wall_s << " s wall (x"
            << loaded.wall_s / idle.wall_s << ")" << std::endl;
  EXPECT_EQ(idle.summary["result"].as<std::string>(), "OK");
  EXPECT_GT(figure(idle.summary, "controller", "cycles"), 0.0);
  EXPECT_EQ(figure(idle.summary, "controller", "deadline_misses"), 0.0) << "lockstep: simulated time waits";
  EXPECT_GT(figure(idle.summary, "controller", "command_latency", "samples"), 0.0);
  expectSameSummary(idle.summary, loaded.summary);
}

TEST(MissionTiming, WallClockModeReportsDeadlineMissesAndTheImuToCommandLatency) {
  const Launched l = launch("launch_configs/takeoff_wall_clock.yaml", "wall_clock");
  ASSERT_TRUE(l.summary) << l.run.out;
  std::cout << l.run.out.substr(l.run.out.find("[mission] ===== summary")) << std::flush;
  const YAML::Node c = l.summary["controller"];
  ASSERT_TRUE(c) << "no controller section in the summary";
  // 200 Hz from the flight controller's activation to the end (about 18 s).
  EXPECT_GT(c["cycles"].as<double>(), 2000.0);
  ASSERT_TRUE(c["deadline_misses"]);
  EXPECT_LT(c["deadline_misses"].as<double>(), c["cycles"].as<double>());
  const double samples = c["command_latency"]["samples"].as<double>();
  const double median = c["command_latency"]["median_s"].as<double>();
  const double p99 = c["command_latency"]["p99_s"].as<double>();
  const double max = c["command_latency"]["max_s"].as<double>();
  EXPECT_GT(samples, 30.0) << "10 Hz jet commands for about 6 s";
  // The IMU sample is at least one plant tick old and the command no older than input_timeout allows.
  EXPECT_GT(median, 0.0);
  EXPECT_LE(median, p99);
  EXPECT_LE(p99, max);
  EXPECT_LT(max, 0.1);
  EXPECT_NE(l.run.out.find("[mission] flight controller: "), std::string::npos) << "the text summary's timing line";
}

TEST(MissionTiming, AControllerMissingItsDeadlinesPersistentlyIsLanded) {
  const Launched l = launch("tools/mission/test/config/stack_wall_clock_slow_controller.yaml", "slow");
  ASSERT_EQ(l.run.rc, 0) << l.run.out;  // the expect step saw controller_deadline LAND
  EXPECT_NE(l.run.out.find("expected action seen: controller_deadline LAND"), std::string::npos) << l.run.out;
  bool landed = false;
  for (const auto& e : l.summary["safety_events"]["events"])
    landed =
        landed || (e["rule"].as<std::string>() == "controller_deadline" && e["action"].as<std::string>() == "LAND");
  EXPECT_TRUE(landed);
  // controller_deadline fires at 20 % of one second's 200 cycles late: at least 40 misses.
  EXPECT_GE(l.summary["controller"]["deadline_misses"].as<double>(), 40.0);
}
