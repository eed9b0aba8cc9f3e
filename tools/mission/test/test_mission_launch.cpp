// The mission runner end to end: the real `ironflight launch` on tiny mission
// configs (plant + jet control + supervisor in lockstep), in a domain of its own.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "ironflight/testing/dds_test_support.hpp"

namespace {

using LaunchRun = ironflight::testing::CliRun;

LaunchRun launch(const std::string& config, const std::string& summary) {
  setenv("ROS_DOMAIN_ID", std::to_string(ironflight::testing::isolatedDomainId()).c_str(), 1);
  return ironflight::testing::runIronflight("launch " + config + " --summary " + summary);
}

std::string tempSummary(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / ("ironflight_mission_" + std::to_string(getpid()) + "_" + name);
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
  EXPECT_NE(r.out.find("[mission] result: FAILED: abort: safety action JETS_SHUTDOWN (rules: node_inactive[/jet_control])"),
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
    shutdown_event |= e["rule"].as<std::string>() == "node_inactive[/jet_control]" && e["action"].as<std::string>() == "JETS_SHUTDOWN";
  EXPECT_TRUE(shutdown_event);
  std::filesystem::remove(summary);
}
