// The lockstep sample trace (IRONFLIGHT_LOCKSTEP_TRACE, docs/architecture.md
// "Lockstep"): every node writes one line per sample it publishes (P) and
// hands to a callback (D), with a hash of the payload, so that two runs can be
// compared sample by sample. Its own binary: the variable is read once per
// process, here set before main.
#include <std_msgs/msg/HeaderPubSubTypes.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "ironflight/framework/context.hpp"
#include "ironflight/framework/executor.hpp"
#include "ironflight/framework/node.hpp"
#include "test_support.hpp"

using namespace ironflight::framework;
using namespace std::chrono_literals;
using ironflight::framework::testing::eventually;
using ironflight::framework::testing::isolatedOptions;

namespace {

const std::string kTraceDir = [] {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("ironflight_trace_test_" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  ::setenv("IRONFLIGHT_LOCKSTEP_TRACE", dir.c_str(), 1);
  return dir;
}();

struct TraceLine {
  std::string node_time, kind, topic, tag, hash;
};

std::vector<TraceLine> readTrace(const std::string& file) {
  std::vector<TraceLine> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    TraceLine t;
    if (s >> t.node_time >> t.kind >> t.topic >> t.tag >> t.hash) out.push_back(t);
  }
  return out;
}

std::vector<TraceLine> onTopic(const std::vector<TraceLine>& lines, const std::string& kind, const std::string& topic) {
  std::vector<TraceLine> out;
  for (const auto& l : lines)
    if (l.kind == kind && l.topic == topic) out.push_back(l);
  return out;
}

}  // namespace

TEST(LockstepTrace, RecordsEachPublishedAndDeliveredSampleWithTheSameHash) {
  {
    Context ctx(isolatedOptions());
    Node talker(ctx, "trace_talker");
    Node listener(ctx, "trace_listener");
    std::atomic<int> received{0};
    auto sub = listener.createSubscription<std_msgs::msg::HeaderPubSubType>(
        "/traced", QosProfile::defaults(), [&](const std_msgs::msg::Header&) { ++received; });
    auto pub = talker.createPublisher<std_msgs::msg::HeaderPubSubType>("/traced");
    Executor exec;
    exec.add(listener);
    ASSERT_TRUE(eventually([&] { return pub->matchedSubscriptions() == 1; }));
    for (const char* frame : {"a", "b", "a"}) {
      std_msgs::msg::Header h;
      h.frame_id(frame);
      ASSERT_TRUE(pub->publish(h));
    }
    ASSERT_TRUE(exec.spinUntil([&] { return received == 3; }, 5s));
  }
  const auto published = onTopic(readTrace(kTraceDir + "/_trace_talker.trace"), "P", "/traced");
  const auto delivered = onTopic(readTrace(kTraceDir + "/_trace_listener.trace"), "D", "/traced");
  ASSERT_EQ(published.size(), 3u);
  ASSERT_EQ(delivered.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(published[i].hash, delivered[i].hash) << "sample " << i;
  // The hash is of the payload: equal samples hash alike, different ones not.
  EXPECT_EQ(published[0].hash, published[2].hash);
  EXPECT_NE(published[0].hash, published[1].hash);
  // Not lockstep nodes: no simulated tag on what they publish or receive.
  EXPECT_EQ(published[0].tag, "0");
  EXPECT_EQ(delivered[0].tag, "-1");
  std::filesystem::remove_all(kTraceDir);
}
