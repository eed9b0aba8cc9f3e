// Recorder over DDS in an isolated domain: topics discovered before and after
// it starts, QoS adapted to the offers, every message recorded, the CDR bytes
// decode (IDL reflection) to what was published, simulated-time stamps.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>

#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "ironflight/bag/recorder.hpp"
#include "ironflight/framework/idl_reflection.hpp"
#include "ironflight/framework/node.hpp"
#include "ironflight/testing/dds_test_support.hpp"
#include "ironflight_msgs/msg/HeartbeatPubSubTypes.h"
#include "rosgraph_msgs/msg/ClockPubSubTypes.h"

using namespace ironflight;
using framework::QosProfile;
using ironflight::testing::eventually;
using ironflight::testing::isolatedOptions;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("ironflight_test_recorder_" + std::to_string(getpid()));
  TempDir() { fs::remove_all(path); }
  ~TempDir() { fs::remove_all(path); }
};

const framework::DecodedValue& at(const framework::DecodedValue& v, const std::string& name) {
  for (const auto& [k, f] : v.fields)
    if (k == name) return f;
  throw std::runtime_error("no field " + name);
}

const bag::Recorder::RecordedTopic* find(const std::vector<bag::Recorder::RecordedTopic>& v, const std::string& n) {
  for (const auto& t : v)
    if (t.name == n) return &t;
  return nullptr;
}

}  // namespace

TEST(Recorder, RecordsEarlyAndLateTopicsCompletelyWithAdaptedQos) {
  TempDir tmp;
  const std::string out = (tmp.path / "run").string();
  constexpr int N = 60;

  framework::Context pub_ctx(isolatedOptions("publishers"));
  framework::Node talker(pub_ctx, "talker");
  auto heartbeat = talker.createPublisher<ironflight_msgs::msg::HeartbeatPubSubType>(
      "/test/heartbeat", QosProfile{}.reliable().keepLast(N));
  auto best_effort = talker.createPublisher<ironflight_msgs::msg::HeartbeatPubSubType>(
      "/test/best_effort", QosProfile{}.bestEffort().keepLast(5));
  auto excluded =
      talker.createPublisher<ironflight_msgs::msg::HeartbeatPubSubType>("/test/excluded", QosProfile{}.reliable());

  bag::RecorderOptions ro;
  ro.output_dir = out;
  ro.exclude_regex = "excluded$";
  bag::Recorder recorder(isolatedOptions("recorder"), ro);
  recorder.start();

  // Early topic: volatile, so publish once the recorder's reader is matched.
  ASSERT_TRUE(eventually([&] { return heartbeat->matchedSubscriptions() >= 1; }));
  for (int i = 0; i < N; ++i) {
    ironflight_msgs::msg::Heartbeat h;
    h.node_name("talker_" + std::to_string(i));
    h.sequence_number(static_cast<std::uint64_t>(1000 + i));
    ASSERT_TRUE(heartbeat->publish(h));
  }
  // Late-joining topic, transient local: published before the recorder has
  // even discovered it; the durability the recorder picked delivers it all.
  auto pose = talker.createPublisher<geometry_msgs::msg::PoseStampedPubSubType>(
      "/test/late_pose", QosProfile{}.reliable().transientLocal().keepLast(N));
  for (int i = 0; i < N; ++i) {
    geometry_msgs::msg::PoseStamped p;
    p.header().frame_id("world");
    p.pose().position().x(0.5 * i);
    p.pose().orientation().w(1.0);
    ASSERT_TRUE(pose->publish(p));
  }
  ASSERT_TRUE(eventually([&] {
    return recorder.messageCount("/test/heartbeat") >= static_cast<std::uint64_t>(N) &&
           recorder.messageCount("/test/late_pose") >= static_cast<std::uint64_t>(N);
  })) << "heartbeat "
      << recorder.messageCount("/test/heartbeat") << ", late_pose " << recorder.messageCount("/test/late_pose");
  ASSERT_TRUE(eventually([&] { return find(recorder.recordedTopics(), "/test/best_effort") != nullptr; }));
  const auto topics = recorder.recordedTopics();
  ASSERT_NE(find(topics, "/test/heartbeat"), nullptr);
  EXPECT_TRUE(find(topics, "/test/heartbeat")->reliable);
  EXPECT_FALSE(find(topics, "/test/heartbeat")->transient_local);
  EXPECT_TRUE(find(topics, "/test/late_pose")->reliable);
  EXPECT_TRUE(find(topics, "/test/late_pose")->transient_local);
  EXPECT_FALSE(find(topics, "/test/best_effort")->reliable);
  EXPECT_EQ(find(topics, "/test/excluded"), nullptr);
  // A best-effort writer joins the reliable topic: the recorder weakens its
  // subscription (a reliable reader would never match it) and keeps recording.
  auto late_best_effort = talker.createPublisher<ironflight_msgs::msg::HeartbeatPubSubType>(
      "/test/heartbeat", QosProfile{}.bestEffort().keepLast(5));
  ASSERT_TRUE(eventually([&] {
    const auto* t = find(recorder.recordedTopics(), "/test/heartbeat");
    return t && !t->reliable && late_best_effort->matchedSubscriptions() >= 1;
  }));
  const auto wall_end = framework::Clock::systemNowNs();
  const bag::BagMetadata meta = recorder.stop();
  EXPECT_EQ(recorder.path(), out);

  // Read back.
  bag::BagReader reader(out);
  EXPECT_EQ(reader.metadata().message_count, meta.message_count);
  std::map<std::string, std::string> types;
  for (const auto& t : reader.topics()) types[t.name] = t.type;
  EXPECT_EQ(types["/test/heartbeat"], "ironflight_msgs/msg/Heartbeat");
  EXPECT_EQ(types["/test/late_pose"], "geometry_msgs/msg/PoseStamped");
  EXPECT_EQ(types.count("/test/excluded"), 0u);
  for (const auto& t : reader.topics()) {
    const auto offers = bag::offeredQosFromYaml(t.offered_qos_profiles);
    if (t.name == "/test/late_pose") {
      ASSERT_EQ(offers.size(), 1u);
      EXPECT_EQ(offers[0].reliability, 1);
      EXPECT_EQ(offers[0].durability, 1);
    } else if (t.name == "/test/heartbeat") {  // updated when the best-effort writer joined
      ASSERT_EQ(offers.size(), 2u);
      EXPECT_EQ(offers[0].reliability, 2);
      EXPECT_EQ(offers[0].durability, 2);
    }
  }

  framework::IdlRegistry idl(framework::IdlRegistry::defaultRoot());
  std::vector<std::string> names;
  std::vector<double> xs;
  std::int64_t last = 0;
  bag::BagMessage m;
  while (reader.readNext(&m)) {
    EXPECT_GE(m.timestamp_ns, last);
    EXPECT_LE(m.timestamp_ns, wall_end);
    last = m.timestamp_ns;
    const auto v = idl.decode(types[m.topic], m.data);
    if (m.topic == "/test/heartbeat") {
      names.push_back(at(v, "node_name").text);
      EXPECT_EQ(at(v, "sequence_number").text, std::to_string(1000 + names.size() - 1));
    } else if (m.topic == "/test/late_pose") {
      xs.push_back(std::stod(at(at(at(v, "pose"), "position"), "x").text));
      EXPECT_EQ(at(at(v, "header"), "frame_id").text, "world");
    }
  }
  ASSERT_EQ(names.size(), static_cast<std::size_t>(N));
  ASSERT_EQ(xs.size(), static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i) {
    EXPECT_EQ(names[i], "talker_" + std::to_string(i));
    EXPECT_DOUBLE_EQ(xs[i], 0.5 * i);
  }
}

TEST(Recorder, StampsWithSimulatedTimeUnderUseSimTime) {
  TempDir tmp;
  const std::string out = (tmp.path / "sim").string();
  framework::Context pub_ctx(isolatedOptions("sim_publishers"));
  framework::Node sim(pub_ctx, "simulator");
  auto clock = sim.createPublisher<rosgraph_msgs::msg::ClockPubSubType>("/clock", QosProfile{}.reliable().keepLast(1));
  auto data =
      sim.createPublisher<ironflight_msgs::msg::HeartbeatPubSubType>("/sim/data", QosProfile{}.reliable().keepLast(10));
  bag::RecorderOptions ro;
  ro.output_dir = out;
  // /clock too: the recorder's own sim-time clock reads /clock with the
  // generated type, which must not leak into the type-erased recording.
  ro.topics = {"/sim/data", "/clock"};
  ro.use_sim_time = true;
  bag::Recorder recorder(isolatedOptions("sim_recorder"), ro);
  recorder.start();
  // /clock has two readers: the recorder's clock and the recording of /clock.
  ASSERT_TRUE(eventually([&] { return clock->matchedSubscriptions() >= 2 && data->matchedSubscriptions() >= 1; }));
  const std::int64_t t_sim = 4242LL * 1000000000LL + 5;
  rosgraph_msgs::msg::Clock c;
  c.clock().sec(4242);
  c.clock().nanosec(5);
  // Until the recorder's clock has taken it (best-effort /clock, keep last 1).
  ironflight_msgs::msg::Heartbeat h;
  ASSERT_TRUE(eventually([&] {
    clock->publish(c);
    data->publish(h);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return recorder.messageCount("/sim/data") >= 20;
  }));
  recorder.stop();
  bag::BagReader reader(out);
  ASSERT_EQ(reader.topics().size(), 2u);  // the listed topics only
  reader.setFilter({"/sim/data"});
  const auto all = reader.readAll();
  ASSERT_FALSE(all.empty());
  // Once the first /clock arrived every stamp is that simulated time.
  EXPECT_EQ(all.back().timestamp_ns, t_sim);
  for (const auto& msg : all) EXPECT_TRUE(msg.timestamp_ns == t_sim || msg.timestamp_ns == 0) << msg.timestamp_ns;
  reader.setFilter({"/clock"});
  const auto clocks = reader.readAll();
  ASSERT_FALSE(clocks.empty());
  framework::IdlRegistry idl(framework::IdlRegistry::defaultRoot());
  for (const auto& msg : clocks) {
    const auto v = idl.decode("rosgraph_msgs/msg/Clock", msg.data);
    EXPECT_EQ(at(at(v, "clock"), "sec").text, "4242");
    EXPECT_EQ(at(at(v, "clock"), "nanosec").text, "5");
  }
}

TEST(Recorder, RejectsBadOptionsClearly) {
  TempDir tmp;
  bag::RecorderOptions ro;
  ro.output_dir = (tmp.path / "x").string();
  ro.exclude_regex = "([unclosed";
  try {
    bag::Recorder r(isolatedOptions("bad"), ro);
    FAIL();
  } catch (const bag::BagError& e) {
    EXPECT_NE(std::string(e.what()).find("exclude regex"), std::string::npos) << e.what();
  }
  ro.exclude_regex.clear();
  ro.topics = {"relative/name"};
  EXPECT_THROW(bag::Recorder(isolatedOptions("bad"), ro), bag::BagError);
  EXPECT_TRUE(bag::recorderSelects(bag::RecorderOptions{}, "/a/b"));
  EXPECT_FALSE(bag::recorderSelects(bag::RecorderOptions{}, "/a/_hidden"));
}

TEST(Recorder, LeavesTheLockstepTrafficOutUnlessAsked) {
  bag::RecorderOptions ro;
  EXPECT_FALSE(bag::recorderSelects(ro, "/lockstep/ack"));
  EXPECT_TRUE(bag::recorderSelects(ro, "/clock"));
  EXPECT_TRUE(bag::recorderSelects(ro, "/lockstep/other"));
  ro.include_internal_topics = true;
  EXPECT_TRUE(bag::recorderSelects(ro, "/lockstep/ack"));
  // A topic named explicitly is recorded whatever the flag says.
  bag::RecorderOptions named;
  named.topics = {"/lockstep/ack"};
  EXPECT_TRUE(bag::recorderSelects(named, "/lockstep/ack"));
}
