// The mission runner end to end: the real `ironflight launch` on tiny mission
// configs (plant + jet control + supervisor in lockstep), in a domain of its own;
// an interrupted mission (SIGINT, SIGTERM) ending with the jets off.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <csignal>
#include <fstream>
#include <iterator>
#include <mutex>
#include <thread>
#include <vector>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "ironflight/bag/bag.hpp"
#include "ironflight/testing/dds_test_support.hpp"

namespace {

using LaunchRun = ironflight::testing::ShellRun;

LaunchRun launch(const std::string& config, const std::string& summary) {
  setenv("ROS_DOMAIN_ID", std::to_string(ironflight::testing::isolatedDomainId()).c_str(), 1);
  return ironflight::testing::runIronflight("launch " + config + " --summary " + summary);
}

std::string tempSummary(const std::string& name) {
  const auto p =
      std::filesystem::temp_directory_path() / ("ironflight_mission_" + std::to_string(getpid()) + "_" + name);
  std::filesystem::remove(p);
  return p.string();
}

}  // namespace

TEST(MissionLaunch, ArmLightDisarmSucceeds) {
  const std::string summary = tempSummary("ok.yaml");
  const LaunchRun r = launch("tools/mission/test/config/jets_mission.yaml", summary);
  std::cout << r.out;
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("[mission] result: OK"), std::string::npos);
  EXPECT_NE(r.out.find("[mission] t="), std::string::npos) << "progress lines";
  EXPECT_NE(r.out.find("jets OFF x4"), std::string::npos) << "the last progress line";
  ASSERT_TRUE(std::filesystem::exists(summary));
  const YAML::Node y = YAML::LoadFile(summary);
  EXPECT_EQ(y["result"].as<std::string>(), "OK");
  EXPECT_EQ(y["reason"].as<std::string>(), "");
  EXPECT_EQ(y["steps"].size(), 8u);
  for (const auto& s : y["steps"]) EXPECT_TRUE(s["ok"].as<bool>()) << s["step"].as<std::string>();
  // The turbines take several simulated seconds to light: time really advanced.
  EXPECT_GT(y["sim_duration_s"].as<double>(), 1.0);
  EXPECT_GT(y["wall_duration_s"].as<double>(), 0.0);
  EXPECT_GT(y["real_time_factor"].as<double>(), 0.0);
  // Ground truth arrived; the robot stood on the ground (no flight controller).
  EXPECT_TRUE(y["flight"]["ground_truth"].as<bool>());
  // The emergency stop that shut the jets down is in the safety events.
  EXPECT_GE(y["safety_events"]["count"].as<int>(), 1);
  EXPECT_DOUBLE_EQ(y["flight"]["time_airborne_s"].as<double>(), 0.0);
  EXPECT_EQ(y["tracking"]["samples"].as<int>(), 0);  // no /flight/reference
  std::filesystem::remove(summary);
}

TEST(MissionLaunch, WaitTimeoutFailsWithTheReason) {
  const std::string summary = tempSummary("timeout.yaml");
  const LaunchRun r = launch("tools/mission/test/config/jets_timeout.yaml", summary);
  std::cout << r.out;
  EXPECT_NE(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("[mission] result: FAILED: timeout: wait jets_lit not reached after 2"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("jets_timeout.yaml:28"), std::string::npos) << "the failing step's line";
  EXPECT_NE(r.out.find("[launch] shutting down"), std::string::npos) << "the graph is brought down";
  ASSERT_TRUE(std::filesystem::exists(summary));
  const YAML::Node y = YAML::LoadFile(summary);
  EXPECT_EQ(y["result"].as<std::string>(), "FAILED");
  EXPECT_NE(y["reason"].as<std::string>().find("timeout"), std::string::npos);
  // Steps after the failing one are not run.
  ASSERT_EQ(y["steps"].size(), 4u);
  EXPECT_FALSE(y["steps"][3]["ok"].as<bool>());
  // It waited 2 simulated seconds, not less.
  EXPECT_GE(y["steps"][3]["sim_end_s"].as<double>() - y["steps"][3]["sim_start_s"].as<double>(), 2.0 - 1e-6);
  std::filesystem::remove(summary);
}

TEST(MissionLaunch, JetsShutdownAbortsTheMission) {
  const std::string summary = tempSummary("abort.yaml");
  const LaunchRun r = launch("tools/mission/test/config/jets_abort.yaml", summary);
  std::cout << r.out;
  EXPECT_NE(r.rc, 0) << r.out;
  EXPECT_NE(
      r.out.find("[mission] result: FAILED: abort: safety action JETS_SHUTDOWN (rules: node_inactive[/jet_control])"),
      std::string::npos)
      << r.out;
  ASSERT_TRUE(std::filesystem::exists(summary));
  const YAML::Node y = YAML::LoadFile(summary);
  EXPECT_EQ(y["result"].as<std::string>(), "FAILED");
  ASSERT_EQ(y["steps"].size(), 7u);
  EXPECT_FALSE(y["steps"][6]["ok"].as<bool>());
  // Aborted during the 5 s pause, not at its end.
  EXPECT_LT(y["steps"][6]["sim_end_s"].as<double>() - y["steps"][6]["sim_start_s"].as<double>(), 4.0);
  bool shutdown_event = false;
  for (const auto& e : y["safety_events"]["events"])
    shutdown_event |= e["rule"].as<std::string>() == "node_inactive[/jet_control]" &&
                      e["action"].as<std::string>() == "JETS_SHUTDOWN";
  EXPECT_TRUE(shutdown_event);
  std::filesystem::remove(summary);
}

// The plant waits for the runner's decisions (joinMissionRunnerToLockstep), and
// the runner acts only on its decision ticks once every component finished
// them: a mission repeats tick for tick (docs/mission.md, "Deterministic
// missions"), whatever the process layout. Two runs of the jets-only mission
// in one process and one with a process per component: every step begins and
// ends at the same simulated time, and the safety events are the same, to the
// last digit.
TEST(MissionLaunch, RunsAndLayoutsTakeEveryStepAtTheSameTick) {
  const char* configs[] = {"tools/mission/test/config/jets_mission.yaml", "tools/mission/test/config/jets_mission.yaml",
                           "tools/mission/test/config/jets_mission_multiprocess.yaml"};
  YAML::Node runs[3];
  for (int i = 0; i < 3; ++i) {
    const std::string summary = tempSummary("repeat" + std::to_string(i) + ".yaml");
    const LaunchRun r = launch(configs[i], summary);
    ASSERT_EQ(r.rc, 0) << r.out;
    EXPECT_EQ(r.out.find("lockstep: participant"), std::string::npos) << "the plant lost a participant:\n" << r.out;
    EXPECT_EQ(r.out.find("did not acknowledge"), std::string::npos) << "the runner decided without one:\n" << r.out;
    if (i == 2) {
      EXPECT_NE(r.out.find("[launch] started process 'safety_supervisor'"), std::string::npos) << r.out;
    }
    runs[i] = YAML::LoadFile(summary);
    std::filesystem::remove(summary);
  }
  const YAML::Node& a = runs[0];
  for (int run = 1; run < 3; ++run) {
    SCOPED_TRACE(std::string("run ") + std::to_string(run + 1) + " (" + configs[run] + ") against run 1");
    const YAML::Node& b = runs[run];
    ASSERT_EQ(a["steps"].size(), b["steps"].size());
    int timed = 0;
    for (std::size_t i = 0; i < a["steps"].size(); ++i) {
      const std::string step = a["steps"][i]["step"].as<std::string>();
      for (const char* key : {"sim_start_s", "sim_end_s"}) {
        ASSERT_EQ(static_cast<bool>(a["steps"][i][key]), static_cast<bool>(b["steps"][i][key])) << step << " " << key;
        if (!a["steps"][i][key]) continue;
        const double ta = a["steps"][i][key].as<double>();
        EXPECT_EQ(ta, b["steps"][i][key].as<double>()) << step << " " << key;
        // The runner acts on its 10 ms decision grid (the plant's tick is 1 ms).
        EXPECT_NEAR(ta * 100.0, std::round(ta * 100.0), 1e-6) << step << " " << key << " = " << ta;
        ++timed;
      }
    }
    EXPECT_GE(timed, 12) << "steps with simulated start and end times";
    EXPECT_EQ(a["sim_duration_s"].as<double>(), b["sim_duration_s"].as<double>());
    ASSERT_EQ(a["safety_events"]["count"].as<int>(), b["safety_events"]["count"].as<int>());
    ASSERT_GE(a["safety_events"]["count"].as<int>(), 1);
    for (std::size_t i = 0; i < a["safety_events"]["events"].size(); ++i) {
      const auto& ea = a["safety_events"]["events"][i];
      const auto& eb = b["safety_events"]["events"][i];
      EXPECT_EQ(ea["rule"].as<std::string>(), eb["rule"].as<std::string>());
      EXPECT_EQ(ea["t"].as<double>(), eb["t"].as<double>()) << ea["rule"].as<std::string>();
    }
  }
}

// SIGINT or SIGTERM to the launcher mid-mission: the supervisor shuts the jets
// down, simulated time runs until every turbine is off, the recording is
// closed, the summary says ABORTED and the exit code is 128 + the signal.
class MissionInterrupted : public ::testing::TestWithParam<int> {};

TEST_P(MissionInterrupted, ShutsTheJetsDownClosesTheRecordingAndSaysAborted) {
  const int signal_number = GetParam();
  setenv("ROS_DOMAIN_ID", std::to_string(ironflight::testing::isolatedDomainId()).c_str(), 1);
  const std::string summary = tempSummary("interrupted_" + std::to_string(signal_number) + ".yaml");
  const std::string bag = tempSummary("interrupted_bag_" + std::to_string(signal_number));
  std::filesystem::remove_all(bag);
  const char* bin_dir = std::getenv("IRONFLIGHT_BIN_DIR");
  const std::string program = std::string(bin_dir ? bin_dir : "build/bin") + "/ironflight";
  int out[2];
  ASSERT_EQ(pipe(out), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    dup2(out[1], 1);
    dup2(out[1], 2);
    close(out[0]);
    execl(program.c_str(), program.c_str(), "launch", "tools/mission/test/config/jets_interrupted.yaml", "--record",
          bag.c_str(), "--summary", summary.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  close(out[1]);
  FILE* in = fdopen(out[0], "r");
  std::string text;
  std::array<char, 4096> line{};
  bool interrupted = false;
  while (fgets(line.data(), line.size(), in)) {
    text += line.data();
    // Step 5 (jets lit) done: the turbines burn; interrupt the pause that follows.
    if (!interrupted && text.find("[mission] step 5 done") != std::string::npos) {
      kill(child, signal_number);
      interrupted = true;
    }
  }
  fclose(in);
  int status = 0;
  waitpid(child, &status, 0);
  std::cout << text;
  ASSERT_TRUE(interrupted) << "the turbines never lit";
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + signal_number);
  EXPECT_NE(text.find("emergency stop sent"), std::string::npos);
  EXPECT_NE(text.find("turbines off at t="), std::string::npos);
  EXPECT_NE(text.find("[mission] result: ABORTED"), std::string::npos);
  EXPECT_NE(text.find("jets OFF x4"), std::string::npos) << "the last progress line";
  const YAML::Node y = YAML::LoadFile(summary);
  EXPECT_EQ(y["result"].as<std::string>(), "ABORTED");
  EXPECT_NE(y["reason"].as<std::string>().find("jets shut down by the supervisor, turbines off"), std::string::npos);
  bool emergency_stop = false;
  for (const auto& e : y["safety_events"]["events"])
    emergency_stop = emergency_stop || (e["rule"].as<std::string>() == "emergency_stop" &&
                                        e["action"].as<std::string>() == "JETS_SHUTDOWN");
  EXPECT_TRUE(emergency_stop);
  // The recording was closed (not left for reindex).
  const ironflight::bag::BagReader reader(bag);
  EXPECT_FALSE(reader.recovered());
  EXPECT_GT(reader.metadata().message_count, 0u);
  std::filesystem::remove(summary);
  std::filesystem::remove_all(bag);
}

INSTANTIATE_TEST_SUITE_P(Signals, MissionInterrupted, ::testing::Values(SIGINT, SIGTERM),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return i.param == SIGINT ? "Sigint" : "Sigterm";
                         });

// Without a mission (a lifecycle sequence brings the graph up): SIGINT to the
// launcher with the turbines lit sends the emergency stop and waits for every
// turbine off before the graph goes down; a witness hears them off.
TEST(LaunchInterrupted, WithoutAMissionTheJetsAreShutDownBeforeExit) {
  using namespace ironflight;
  const int domain = ironflight::testing::isolatedDomainId();
  setenv("ROS_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  framework::ContextOptions co;
  co.domain_id = domain;
  co.participant_name = "jets_witness";
  framework::Context ctx(co);
  framework::Node node(ctx, "jets_witness");
  std::mutex mutex;
  std::vector<std::uint8_t> last;
  bool lit = false;
  auto sub = node.createSubscription<ironflight_msgs::msg::JetTelemetryPubSubType>(
      "/jets/telemetry", framework::QosProfile{}.reliable().keepLast(10),
      [&](const ironflight_msgs::msg::JetTelemetry& t) {
        std::lock_guard<std::mutex> l(mutex);
        last.assign(t.state().begin(), t.state().end());
        namespace T = ironflight_msgs::msg::JetTelemetry_Constants;
        lit = lit || std::all_of(last.begin(), last.end(),
                                 [](std::uint8_t s) { return s == T::STATE_IDLE || s == T::STATE_RUNNING; });
      },
      framework::CallbackThread::Middleware);
  const char* bin_dir = std::getenv("IRONFLIGHT_BIN_DIR");
  const std::string program = std::string(bin_dir ? bin_dir : "build/bin") + "/ironflight";
  const std::string log = tempSummary("autostart.log");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execl(program.c_str(), program.c_str(), "launch", "tools/mission/test/config/jets_autostart.yaml",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  for (;;) {
    {
      std::lock_guard<std::mutex> l(mutex);
      if (lit) break;
    }
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "the turbines never lit";
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(child, SIGINT);
  int status = 0;
  waitpid(child, &status, 0);
  std::ifstream f(log);
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::cout << text;
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_NE(text.find("[launch] emergency stop sent; every turbine off"), std::string::npos);
  std::lock_guard<std::mutex> l(mutex);
  namespace T = ironflight_msgs::msg::JetTelemetry_Constants;
  ASSERT_FALSE(last.empty());
  for (auto s : last) EXPECT_TRUE(s == T::STATE_OFF || s == T::STATE_FAULT) << "turbine state " << int(s);
  std::filesystem::remove(log);
}
