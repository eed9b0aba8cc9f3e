// Crashed processes and a cut link, end to end with the real `ironflight
// launch` (docs/safety.md, "Process crashes and a cut link"):
//   - one process per component (config/stack_per_process.yaml): SIGKILL to the
//     flight controller's, the supervisor's or jet control's process while the
//     turbines burn; the rest of the stack ends with every turbine off (the
//     supervisor's node_heartbeat shutdown, jet control's dead-man, the
//     turbines' own ECU failsafe), and the launcher names the lost process;
//   - the two-namespace layout (config/stack_netns.yaml, root): SIGKILL to the
//     onboard process makes the control room's mission fail, saying the
//     process is gone; the veth cut in the hover makes the onboard supervisor
//     land alone on the lost operator heartbeat.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <regex>
#include <string>
#include <vector>

#include "ironflight/testing/dds_test_support.hpp"

namespace {

struct LaunchRun {
  int rc = -1;
  std::string out;
  YAML::Node summary;
};

std::string tempPath(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / ("ironflight_crash_" + std::to_string(getpid()) + "_" + name);
  std::filesystem::remove(p);
  return p.string();
}

// Runs `argv` (stdout and stderr into one pipe) and calls `on_line(text, pid)`
// with the whole output so far after every line; on_line returns true once it
// has done its part (it is not called again).
LaunchRun runWatching(std::vector<std::string> argv, const std::string& summary,
                      const std::function<bool(const std::string&, pid_t)>& on_line) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], 1);
    dup2(fds[1], 2);
    close(fds[0]);
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    execvp(args[0], args.data());
    _exit(127);
  }
  close(fds[1]);
  LaunchRun r;
  FILE* in = fdopen(fds[0], "r");
  std::array<char, 4096> line{};
  bool done = false;
  while (fgets(line.data(), line.size(), in)) {
    r.out += line.data();
    if (!done) done = on_line(r.out, pid);
  }
  fclose(in);
  int status = 0;
  waitpid(pid, &status, 0);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (std::filesystem::exists(summary)) r.summary = YAML::LoadFile(summary);
  std::filesystem::remove(summary);
  return r;
}

std::string program() {
  const char* dir = std::getenv("IRONFLIGHT_BIN_DIR");
  return std::string(dir ? dir : "build/bin") + "/ironflight";
}

// The pid the launcher printed for a process ("[launch] started process 'x' (pid N)").
pid_t childPid(const std::string& out, const std::string& process) {
  std::smatch m;
  const std::regex re("started process '" + process + "' \\(pid ([0-9]+)\\)");
  return std::regex_search(out, m, re) ? static_cast<pid_t>(std::stol(m[1])) : -1;
}

bool lostListed(const YAML::Node& summary, const std::string& process) {
  for (const auto& p : summary["lost_processes"])
    if (p.as<std::string>().find("process '" + process + "'") != std::string::npos &&
        p.as<std::string>().find("signal 9") != std::string::npos)
      return true;
  return false;
}

const char* const kCrashWindow = "[mission] step 8/8: wait jets_off";

}  // namespace

class ComponentProcessKilled : public ::testing::TestWithParam<const char*> {};

TEST_P(ComponentProcessKilled, TheRestOfTheStackEndsWithTheTurbinesOff) {
  const std::string victim = GetParam();
  setenv("ROS_DOMAIN_ID", std::to_string(ironflight::testing::isolatedDomainId()).c_str(), 1);
  const std::string summary = tempPath(victim + ".yaml");
  bool killed = false;
  const LaunchRun r =
      runWatching({program(), "launch", "tools/mission/test/config/stack_per_process.yaml", "--summary", summary},
                  summary, [&](const std::string& out, pid_t) {
                    if (out.find(kCrashWindow) == std::string::npos) return false;
                    const pid_t pid = childPid(out, victim);
                    if (pid > 0) killed = kill(pid, SIGKILL) == 0;
                    return true;
                  });
  ASSERT_TRUE(killed) << "the crash window never came or no pid for " << victim << ":\n" << r.out;
  EXPECT_EQ(r.rc, 0) << r.out;  // wait jets_off held: every turbine off
  EXPECT_NE(r.out.find("[launch] process '" + victim + "'"), std::string::npos) << "the launcher did not say";
  ASSERT_TRUE(r.summary) << r.out;
  EXPECT_TRUE(lostListed(r.summary, victim)) << "the summary does not list the lost process";
  if (victim == "flight_controller") {
    bool heartbeat = false;
    for (const auto& e : r.summary["safety_events"]["events"])
      heartbeat = heartbeat || (e["rule"].as<std::string>() == "node_heartbeat[/flight_controller]" &&
                                e["action"].as<std::string>() == "JETS_SHUTDOWN");
    EXPECT_TRUE(heartbeat) << "no node_heartbeat[/flight_controller] JETS_SHUTDOWN in the summary";
  }
  if (victim == "safety_supervisor") {
    EXPECT_NE(r.out.find("dead-man"), std::string::npos) << r.out;
  }
}

INSTANTIATE_TEST_SUITE_P(Components, ComponentProcessKilled,
                         ::testing::Values("flight_controller", "safety_supervisor", "jet_control"),
                         [](const ::testing::TestParamInfo<const char*>& i) { return std::string(i.param); });

class TwoHosts : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::system("bash scripts/netns.sh up > /dev/null 2>&1") != 0)
      GTEST_SKIP() << "cannot create network namespaces here (needs root: scripts/netns.sh up)";
  }
  void TearDown() override { (void)std::system("bash scripts/netns.sh down > /dev/null 2>&1"); }
  LaunchRun launch(const std::string& summary, const std::function<bool(const std::string&, pid_t)>& on_line) {
    setenv("ROS_DOMAIN_ID", std::to_string(ironflight::testing::isolatedDomainId()).c_str(), 1);
    return runWatching({"ip", "netns", "exec", "ifl_control", program(), "launch",
                        "tools/mission/test/config/stack_netns.yaml", "--summary", summary},
                       summary, on_line);
  }
};

TEST_F(TwoHosts, TheOnboardProcessKilledMakesTheControlRoomSaySo) {
  const std::string summary = tempPath("onboard.yaml");
  bool killed = false;
  const LaunchRun r = launch(summary, [&](const std::string& out, pid_t) {
    if (out.find(kCrashWindow) == std::string::npos) return false;
    const pid_t pid = childPid(out, "onboard");
    if (pid > 0) killed = kill(pid, SIGKILL) == 0;
    return true;
  });
  ASSERT_TRUE(killed) << r.out;
  EXPECT_NE(r.rc, 0) << "the mission cannot succeed without the robot:\n" << r.out;
  EXPECT_NE(r.out.find("[launch] process 'onboard'"), std::string::npos) << r.out;
  ASSERT_TRUE(r.summary) << r.out;
  EXPECT_EQ(r.summary["result"].as<std::string>(), "FAILED");
  EXPECT_TRUE(lostListed(r.summary, "onboard"));
  EXPECT_NE(r.summary["reason"].as<std::string>().find("simulated time did not advance"), std::string::npos)
      << r.summary["reason"].as<std::string>();
}

TEST_F(TwoHosts, TheLinkCutInTheHoverMakesTheOnboardSupervisorLandAlone) {
  const std::string summary = tempPath("cut.yaml");
  bool cut = false, landed = false, restored = false;
  const LaunchRun r = launch(summary, [&](const std::string& out, pid_t launcher) {
    if (!cut && out.find(kCrashWindow) != std::string::npos)
      cut = std::system("ip -n ifl_onboard link set ifl_von down") == 0;
    // The onboard process still prints here (its output is the launcher's): its supervisor's decision.
    if (cut && out.find("fired operator_heartbeat") != std::string::npos &&
        out.find("safety supervisor LAND") != std::string::npos) {
      landed = true;
      // The link back, then the operator ends the flight (Ctrl-C: e-stop, turbines off).
      restored = std::system("ip -n ifl_onboard link set ifl_von up") == 0;
      kill(launcher, SIGTERM);
      return true;
    }
    return false;
  });
  ASSERT_TRUE(cut) << r.out;
  EXPECT_TRUE(landed) << "the onboard supervisor did not land on the lost operator link:\n" << r.out;
  EXPECT_TRUE(restored);
  EXPECT_NE(r.out.find("lockstep: participant /_mission_runner"), std::string::npos)
      << "the plant did not go on without the control room:\n"
      << r.out;
}
