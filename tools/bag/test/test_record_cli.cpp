// The recording commands end to end, through the ironflight binary:
// 'launch --record DIR', run.record in a launch config, 'bag info', 'report',
// 'record' against a running launch, a recording killed mid-flight, and their errors.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <rosgraph_msgs/msg/ClockPubSubTypes.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "ironflight/bag/bag.hpp"
#include "ironflight/framework/idl_reflection.hpp"
#include "ironflight/testing/dds_test_support.hpp"

namespace fs = std::filesystem;

namespace {

using ironflight::testing::ShellRun;
ShellRun run(const std::string& args) { return ironflight::testing::runIronflight(args); }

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
  const ShellRun launch = run("launch launch_configs/demo.yaml --duration 2 --record " + bag);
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

  const ShellRun info = run("bag info " + bag);
  ASSERT_EQ(info.rc, 0) << info.out;
  EXPECT_NE(info.out.find("Storage id:        sqlite3"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("Topic: /demo/chatter | Type: std_msgs/msg/Header | Count: " +
                          std::to_string(countOf(reader.metadata(), "/demo/chatter")) + " | Serialization Format: cdr"),
            std::string::npos)
      << info.out;

  const std::string out = (dir_ / "report").string();
  const ShellRun report = run("report " + bag + " -o " + out);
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
  const std::string record =
      "run:\n  record:\n    path: \"" + (dir_ / "${name}_${stamp}").string() + "\"\n    topics: [/demo/chatter]\n";
  yaml = std::regex_replace(yaml, std::regex("run:\n"), record);
  const fs::path config = dir_ / "demo_record.yaml";
  std::ofstream(config) << yaml;

  // A second recorder in its own process, with the CLI, at the same time.
  const std::string side = (dir_ / "side").string();
  ShellRun side_run{};
  std::thread recorder([&] { side_run = run("record -o " + side + " /demo/chatter --duration 4"); });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const ShellRun launch = run("launch " + config.string() + " --duration 2");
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
  ShellRun r = run("bag info " + (dir_ / "missing").string());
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

// A recording launcher killed with SIGKILL mid-flight: the bag opens (bag info,
// BagReader), every /clock tick that a witness subscriber heard up to one
// second before the kill is in it, metadata.yaml (what rosbag2 reads) covers
// at least that far, and bag reindex closes it.
TEST_F(RecordCli, AKilledRecordingKeepsEverythingUpToOneSecondBeforeTheKill) {
  using namespace ironflight;
  using Clock = std::chrono::steady_clock;
  const std::string bag = (dir_ / "killed").string();
  // The witness: the same domain as the launch, best effort (not a lockstep participant).
  framework::ContextOptions co;
  co.domain_id = std::atoi(std::getenv("ROS_DOMAIN_ID"));
  co.participant_name = "kill_witness";
  framework::Context ctx(co);
  framework::Node node(ctx, "kill_witness");
  std::mutex mutex;
  std::vector<std::pair<Clock::time_point, std::int64_t>> heard;  // (wall, /clock ns)
  auto sub = node.createSubscription<rosgraph_msgs::msg::ClockPubSubType>(
      "/clock", framework::QosProfile{}.bestEffort().keepLast(1000),
      [&](const rosgraph_msgs::msg::Clock& c) {
        std::lock_guard<std::mutex> l(mutex);
        heard.emplace_back(Clock::now(), std::int64_t{c.clock().sec()} * 1000000000LL + c.clock().nanosec());
      },
      framework::CallbackThread::Middleware);

  const char* bin_dir = std::getenv("IRONFLIGHT_BIN_DIR");
  const std::string program = std::string(bin_dir ? bin_dir : "build/bin") + "/ironflight";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
    execl(program.c_str(), program.c_str(), "launch", "launch_configs/takeoff_hover_short.yaml", "--record",
          bag.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill once simulated time has run 4 s (the graph is up, the recorder busy) and the first tick came 2 s of wall
  // time ago (faster than real time, 4 s of simulated time can pass within the one second the check leaves out).
  const auto deadline = Clock::now() + std::chrono::seconds(90);
  for (;;) {
    {
      std::lock_guard<std::mutex> l(mutex);
      if (!heard.empty() && heard.back().second >= 4000000000LL &&
          Clock::now() - heard.front().first >= std::chrono::seconds(2))
        break;
    }
    ASSERT_LT(Clock::now(), deadline) << "simulated time did not reach 4 s";
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const auto kill_time = Clock::now();
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  std::vector<std::int64_t> before;  // ticks heard up to one second before the kill
  {
    std::lock_guard<std::mutex> l(mutex);
    for (const auto& [wall, t] : heard)
      if (wall <= kill_time - std::chrono::seconds(1)) before.push_back(t);
  }
  ASSERT_GT(before.size(), 100u);

  const ShellRun info = run("bag info " + bag);
  ASSERT_EQ(info.rc, 0) << info.out;
  EXPECT_NE(info.out.find("was not closed"), std::string::npos) << info.out;
  std::set<std::int64_t> in_bag;
  {
    bag::BagReader reader(bag);
    EXPECT_TRUE(reader.recovered());
    reader.setFilter({"/clock"});
    bag::BagMessage m;
    while (reader.readNext(&m)) {
      ASSERT_GE(m.data.size(), 12u);
      std::int32_t sec = 0;
      std::uint32_t nsec = 0;
      std::memcpy(&sec, m.data.data() + 4, 4);  // after the CDR encapsulation header (little endian)
      std::memcpy(&nsec, m.data.data() + 8, 4);
      in_bag.insert(std::int64_t{sec} * 1000000000LL + nsec);
    }
  }
  std::size_t missing = 0;
  for (std::int64_t t : before) missing += in_bag.count(t) ? 0 : 1;
  EXPECT_EQ(missing, 0u) << "of " << before.size()
                         << " ticks heard up to 1 s before the kill, up to t = " << before.back() * 1e-9 << " s";
  // What a rosbag2 reader trusts: metadata.yaml, kept current while recording.
  const auto on_disk = bag::metadataFromYaml(
      [&] {
        std::ifstream f(bag + "/metadata.yaml");
        std::stringstream s;
        s << f.rdbuf();
        return s.str();
      }(),
      "metadata.yaml");
  EXPECT_GE(on_disk.starting_time_ns + on_disk.duration_ns, before.back());
  EXPECT_GT(countOf(on_disk, "/clock"), 0u);

  const ShellRun reindex = run("bag reindex " + bag);
  ASSERT_EQ(reindex.rc, 0) << reindex.out;
  const bag::BagReader closed(bag);
  EXPECT_FALSE(closed.recovered());
  EXPECT_EQ(countOf(closed.metadata(), "/clock"), in_bag.size());
}

// Parameter changes reach the recording through /parameter_events (docs/parameters.md):
// a set on a node of a recording launch is in its bag as rcl_interfaces/msg/ParameterEvent.
TEST_F(RecordCli, AParameterSetIsRecordedAsAParameterEvent) {
  const std::string bag = (dir_ / "params").string();
  const char* bin_dir = std::getenv("IRONFLIGHT_BIN_DIR");
  const std::string program = std::string(bin_dir ? bin_dir : "build/bin") + "/ironflight";
  const pid_t launcher = fork();
  ASSERT_GE(launcher, 0);
  if (launcher == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    dup2(null, 1);
    execl(program.c_str(), program.c_str(), "launch", "launch_configs/demo.yaml", "--manual", "--duration", "120",
          "--record", bag.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  bool up = false;
  for (int i = 0; i < 50 && !up; ++i)
    up = run("lifecycle nodes --wait 1").out.find("/demo/talker") != std::string::npos;
  EXPECT_TRUE(up) << "the launched nodes never appeared";
  const ShellRun configure = run("lifecycle set /demo/talker configure");  // declares rate_hz
  EXPECT_EQ(configure.rc, 0) << configure.out;
  const ShellRun set = run("param set /demo/talker rate_hz 12.5");
  EXPECT_EQ(set.rc, 0) << set.out;
  kill(launcher, SIGINT);
  int status = 0;
  waitpid(launcher, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "launcher status " << status;

  ironflight::bag::BagReader reader(bag);
  ASSERT_GE(countOf(reader.metadata(), "/parameter_events"), 1u);
  reader.setFilter({"/parameter_events"});
  ironflight::framework::IdlRegistry registry(ironflight::framework::IdlRegistry::defaultRoot());
  int declared = 0, changed = 0;
  ironflight::bag::BagMessage m;
  while (reader.readNext(&m)) {
    const std::string event =
        ironflight::framework::toYaml(registry.decode("rcl_interfaces/msg/ParameterEvent", m.data));
    if (event.find("node: /demo/talker") == std::string::npos) continue;
    // ParameterEvent: new_parameters on the declaration, changed_parameters on the set.
    const auto changed_at = event.find("changed_parameters:");
    const auto name_at = event.find("name: rate_hz");
    if (name_at == std::string::npos) continue;
    if (changed_at != std::string::npos && name_at > changed_at &&
        event.find("double_value: 12.5") != std::string::npos)
      ++changed;
    else if (changed_at == std::string::npos || name_at < changed_at) ++declared;
  }
  EXPECT_EQ(changed, 1) << "the set of rate_hz to 12.5 is not in the bag";
  EXPECT_GE(declared, 1) << "the declaration of rate_hz is not in the bag";
}
