// The recording commands end to end, through the ironflight binary:
// 'launch --record DIR', run.record in a launch config, 'bag info', 'report',
// 'record' against a running launch, and their errors.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "ironflight/bag/bag.hpp"
#include "ironflight/testing/dds_test_support.hpp"

namespace fs = std::filesystem;

namespace {


using ironflight::testing::CliRun;
CliRun run(const std::string& args) { return ironflight::testing::runIronflight(args); }

std::uint64_t countOf(const ironflight::bag::BagMetadata& m, const std::string& topic) {
  for (const auto& t : m.topics_with_message_count)
    if (t.topic_metadata.name == topic) return t.message_count;
  return 0;
}

class RecordCli : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("ROS_DOMAIN_ID", std::to_string(ironflight::testing::isolatedDomainId()).c_str(), 1);
    dir_ = fs::temp_directory_path() / ("ironflight_test_record_cli_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

}  // namespace

TEST_F(RecordCli, LaunchRecordFlagBagInfoAndReport) {
  const std::string bag = (dir_ / "demo_bag").string();
  const CliRun launch = run("launch launch_configs/demo.yaml --duration 2 --record " + bag);
  ASSERT_EQ(launch.rc, 0) << launch.out;
  EXPECT_NE(launch.out.find("[launch] recording to " + bag), std::string::npos) << launch.out;
  EXPECT_NE(launch.out.find("[launch] recorded "), std::string::npos) << launch.out;
  std::smatch heard;
  const std::regex heard_re("heard ([0-9]+) messages");
  ASSERT_TRUE(std::regex_search(launch.out, heard, heard_re)) << launch.out;

  const ironflight::bag::BagReader reader(bag);
  // Everything the listener heard, from the first message on, is in the bag.
  EXPECT_GE(countOf(reader.metadata(), "/demo/chatter"), std::stoull(heard[1].str()));
  EXPECT_GE(countOf(reader.metadata(), "/demo/talker/transition_event"), 4u);  // configure + activate

  const CliRun info = run("bag info " + bag);
  ASSERT_EQ(info.rc, 0) << info.out;
  EXPECT_NE(info.out.find("Storage id:        sqlite3"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("Topic: /demo/chatter | Type: std_msgs/msg/Header | Count: " +
                          std::to_string(countOf(reader.metadata(), "/demo/chatter")) +
                          " | Serialization Format: cdr"),
            std::string::npos)
      << info.out;

  const std::string out = (dir_ / "report").string();
  const CliRun report = run("report " + bag + " -o " + out);
  ASSERT_EQ(report.rc, 0) << report.out;
  EXPECT_NE(report.out.find("note: topic /ground_truth/com is not in the bag"), std::string::npos) << report.out;
  EXPECT_TRUE(fs::exists(out + "/report.html"));
  EXPECT_TRUE(fs::exists(out + "/com.png"));
}

TEST_F(RecordCli, LaunchConfigRecordKeyAndStandaloneRecorder) {
  // demo.yaml with run.record: only /demo/chatter, into DIR/${name}_${stamp}.
  std::ifstream in("launch_configs/demo.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const std::string record = "run:\n  record:\n    path: \"" + (dir_ / "${name}_${stamp}").string() +
                             "\"\n    topics: [/demo/chatter]\n";
  yaml = std::regex_replace(yaml, std::regex("run:\n"), record);
  const fs::path config = dir_ / "demo_record.yaml";
  std::ofstream(config) << yaml;

  // A second recorder in its own process, with the CLI, at the same time.
  const std::string side = (dir_ / "side").string();
  CliRun side_run{};
  std::thread recorder([&] { side_run = run("record -o " + side + " /demo/chatter --duration 4"); });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const CliRun launch = run("launch " + config.string() + " --duration 2");
  recorder.join();
  ASSERT_EQ(launch.rc, 0) << launch.out;
  ASSERT_EQ(side_run.rc, 0) << side_run.out;

  std::string bag;
  for (const auto& e : fs::directory_iterator(dir_))
    if (e.is_directory() && e.path().filename().string().rfind("demo_", 0) == 0) bag = e.path().string();
  ASSERT_FALSE(bag.empty()) << launch.out;
  EXPECT_TRUE(std::regex_search(bag, std::regex("demo_[0-9]{4}_[0-9]{2}_[0-9]{2}-[0-9]{2}_[0-9]{2}_[0-9]{2}$"))) << bag;
  const ironflight::bag::BagReader reader(bag);
  ASSERT_EQ(reader.topics().size(), 1u);
  EXPECT_EQ(reader.topics()[0].name, "/demo/chatter");
  EXPECT_GT(reader.metadata().message_count, 20u);

  EXPECT_NE(side_run.out.find("subscribed to topic '/demo/chatter' [std_msgs/msg/Header] (reliable, volatile)"),
            std::string::npos)
      << side_run.out;
  EXPECT_GT(ironflight::bag::BagReader(side).metadata().message_count, 20u);
}

TEST_F(RecordCli, ClearErrors) {
  CliRun r = run("bag info " + (dir_ / "missing").string());
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.out.find("no such bag directory"), std::string::npos) << r.out;
  r = run("bag info " + dir_.string());
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.out.find("is not a bag"), std::string::npos) << r.out;
  r = run("record --exclude '([' -o " + (dir_ / "x").string());
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.out.find("exclude regex"), std::string::npos) << r.out;
  r = run("report");
  EXPECT_EQ(r.rc, 2);
  r = run("record --help");
  EXPECT_EQ(r.rc, 0);
  EXPECT_NE(r.out.find("usage: ironflight record"), std::string::npos);
}
