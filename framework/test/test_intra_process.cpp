// Typed delivery in one process (docs/architecture.md, "Typed delivery in one process"): a publisher whose every
// matched reader is a subscription of this process hands samples over as objects (serialised once for generic ones);
// a reader of another process (or one not started yet) sends the topic back through DDS, and no sample is lost,
// doubled or reordered.
#include <gtest/gtest.h>
#include <std_msgs/msg/HeaderPubSubTypes.h>

#include <atomic>
#include <mutex>
#include <future>
#include <thread>
#include <string>
#include <vector>

#include "ironflight/framework/generic.hpp"
#include "ironflight/framework/node.hpp"
#include "ironflight/testing/shell.hpp"
#include "test_support.hpp"

using namespace ironflight::framework;
using namespace std::chrono_literals;
using ironflight::framework::testing::eventually;
using ironflight::framework::testing::isolatedOptions;
using HeaderType = std_msgs::msg::HeaderPubSubType;
using ironflight::testing::ShellRun;

namespace {

// The frame ids a subscription received, in order.
struct Received {
  std::mutex mutex;
  std::vector<std::string> frames;
  void add(const std_msgs::msg::Header& h) {
    std::lock_guard<std::mutex> lock(mutex);
    frames.push_back(h.frame_id());
  }
  std::vector<std::string> get() {
    std::lock_guard<std::mutex> lock(mutex);
    return frames;
  }
  std::size_t size() { return get().size(); }
};

std::vector<std::string> framesFrom(int first, int last) {
  std::vector<std::string> v;
  for (int i = first; i < last; ++i) v.push_back("f" + std::to_string(i));
  return v;
}

void publishFrames(Publisher<HeaderType>& pub, int first, int last) {
  std_msgs::msg::Header h;
  for (int i = first; i < last; ++i) {
    h.frame_id("f" + std::to_string(i));
    ASSERT_TRUE(pub.publish(h));
  }
}

}  // namespace

TEST(IntraProcess, ReadersOfThisProcessGetObjectsAndAReaderOfAnotherProcessTurnsTheTopicToDds) {
  const int domain = ironflight::testing::isolatedDomainId();
  Context ctx(isolatedOptions("intra"));
  Node talker(ctx, "talker");
  Node listener(ctx, "listener");
  Received local;
  auto sub = listener.createSubscription<HeaderType>("/chatter", QosProfile{}.reliable().keepAll(),
                                                     [&](const std_msgs::msg::Header& h) { local.add(h); });
  // Another participant of this process (as the recorder's) and a reader of CDR (as the recorder is).
  Context recorder_ctx(isolatedOptions("intra_recorder"));
  Node recorder(recorder_ctx, "recorder");
  std::atomic<int> cdr_samples{0};
  std::mutex cdr_mutex;
  std::vector<std::uint8_t> cdr_last;
  auto cdr = createGenericSubscription(recorder, "/chatter", "std_msgs::msg::dds_::Header_",
                                       QosProfile{}.reliable().keepAll(), [&](const SerializedMessage& m) {
                                         std::lock_guard<std::mutex> lock(cdr_mutex);
                                         cdr_last = m.data;
                                         ++cdr_samples;
                                       });
  auto pub = talker.createPublisher<HeaderType>("/chatter", QosProfile{}.reliable().keepAll());
  Executor exec;
  exec.add(listener);
  Executor recorder_exec;
  recorder_exec.add(recorder);
  ASSERT_TRUE(eventually([&] { return pub->matchedSubscriptions() == 2; }));

  publishFrames(*pub, 0, 20);
  EXPECT_EQ(pub->intraProcessSamples(), 20u) << "every reader is of this process: objects, CDR for the generic one";
  ASSERT_TRUE(exec.spinUntil([&] { return local.size() == 20; }, 5s));
  ASSERT_TRUE(recorder_exec.spinUntil([&] { return cdr_samples == 20; }, 5s));
  {
    // The CDR a DDS reader would get (encapsulation header first).
    HeaderType type;
    std_msgs::msg::Header last;
    last.frame_id("f19");
    eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&last)());
    ASSERT_TRUE(type.serialize(&last, &payload));
    std::lock_guard<std::mutex> lock(cdr_mutex);
    EXPECT_EQ(cdr_last, std::vector<std::uint8_t>(payload.data, payload.data + payload.length));
  }

  // A reader in another process (`ironflight topic echo`, as `ros2 topic echo`) must see the data: DDS again.
  // (A future from std::async waits for the echo in its destructor, also when an assertion returns early.)
  auto echo = std::async(std::launch::async, [domain] {
    return ironflight::testing::runShell("ROS_DOMAIN_ID=" + std::to_string(domain) + " " +
                                         std::string(std::getenv("IRONFLIGHT_BIN_DIR")) +
                                         "/ironflight topic echo /chatter --count 3 --timeout 20");
  });
  ASSERT_TRUE(eventually([&] { return pub->matchedSubscriptions() == 3; }, 20s));
  int next = 20;
  std_msgs::msg::Header h;
  // Until the echo has printed its 3 and left; the local readers hold on to what comes meanwhile (nobody spins).
  while (pub->matchedSubscriptions() == 3 && next < 2000) {
    h.frame_id("f" + std::to_string(next++));
    ASSERT_TRUE(pub->publish(h));
    std::this_thread::sleep_for(10ms);
  }
  const ShellRun echoed = echo.get();
  EXPECT_EQ(echoed.rc, 0) << echoed.out;
  EXPECT_NE(echoed.out.find("frame_id: f2"), std::string::npos) << echoed.out;
  EXPECT_EQ(pub->intraProcessSamples(), 20u) << "with a reader in another process every sample goes through DDS";

  // Objects again. The local readers still hold the samples DDS brought them, which must reach the callbacks first.
  ASSERT_TRUE(eventually([&] { return pub->matchedSubscriptions() == 2; }, 10s));
  const int dds_until = next;
  publishFrames(*pub, next, next + 20);
  EXPECT_EQ(pub->intraProcessSamples(), 40u);
  ASSERT_TRUE(exec.spinUntil([&] { return local.size() >= static_cast<std::size_t>(dds_until + 20); }, 5s));
  ASSERT_TRUE(recorder_exec.spinUntil([&] { return cdr_samples >= dds_until + 20; }, 5s));
  exec.spinSome();
  recorder_exec.spinSome();
  EXPECT_EQ(local.get(), framesFrom(0, dds_until + 20)) << "nothing lost, doubled or reordered across the changes";
  EXPECT_EQ(cdr_samples.load(), dds_until + 20);
}

TEST(IntraProcess, AReaderNotStartedYetKeepsTheTopicOnDdsUntilItStarts) {
  Context ctx(isolatedOptions("intra_start"));
  Node talker(ctx, "talker");
  Node listener(ctx, "listener");
  Received local;
  // Created but not started: matched in DDS, but it cannot be signalled yet, so it is no target for objects.
  auto sub = std::make_shared<Subscription<HeaderType>>(listener, "/chatter", QosProfile{}.reliable().keepAll(),
                                                        [&](const std_msgs::msg::Header& h) { local.add(h); });
  auto pub = talker.createPublisher<HeaderType>("/chatter", QosProfile{}.reliable().keepAll());
  ASSERT_TRUE(eventually([&] { return pub->matchedSubscriptions() == 1; }));
  publishFrames(*pub, 0, 10);
  EXPECT_EQ(pub->intraProcessSamples(), 0u);
  listener.adopt(sub);
  sub->start(sub);
  publishFrames(*pub, 10, 20);
  EXPECT_EQ(pub->intraProcessSamples(), 10u);
  Executor exec;
  exec.add(listener);
  ASSERT_TRUE(exec.spinUntil([&] { return local.size() >= 20; }, 5s));
  exec.spinSome();
  EXPECT_EQ(local.get(), framesFrom(0, 20));
}

TEST(IntraProcess, ObjectsWaitingForAReaderKeepItsHistoryDepth) {
  Context ctx(isolatedOptions("intra_depth"));
  Node talker(ctx, "talker");
  Node listener(ctx, "listener");
  Received local;
  auto sub = listener.createSubscription<HeaderType>("/chatter", QosProfile{}.reliable().keepLast(3),
                                                     [&](const std_msgs::msg::Header& h) { local.add(h); });
  auto pub = talker.createPublisher<HeaderType>("/chatter", QosProfile{}.reliable().keepLast(3));
  ASSERT_TRUE(eventually([&] { return pub->matchedSubscriptions() == 1; }));
  // Nobody spins the listener while 10 samples come: a keep-last-3 reader would hold the newest 3.
  publishFrames(*pub, 0, 10);
  EXPECT_EQ(pub->intraProcessSamples(), 10u);
  Executor exec;
  exec.add(listener);
  ASSERT_TRUE(exec.spinUntil([&] { return local.size() >= 3; }, 5s));
  exec.spinSome();
  EXPECT_EQ(local.get(), framesFrom(7, 10));
}

TEST(IntraProcess, AVolatilePublisherWithoutReadersWritesNothing) {
  Context ctx(isolatedOptions("intra_none"));
  Node talker(ctx, "talker");
  auto pub = talker.createPublisher<HeaderType>("/chatter", QosProfile{}.reliable().keepLast(3));
  EXPECT_EQ(pub->matchedSubscriptions(), 0);
  publishFrames(*pub, 0, 5);
  EXPECT_EQ(pub->intraProcessSamples(), 0u);
  // A transient-local one must write for readers still to come: DDS, not objects.
  auto latched = talker.createPublisher<HeaderType>("/latched", QosProfile{}.reliable().keepLast(3).transientLocal());
  Node listener(ctx, "listener");
  publishFrames(*latched, 0, 2);
  Received late;
  auto sub = listener.createSubscription<HeaderType>("/latched", QosProfile{}.reliable().keepLast(3).transientLocal(),
                                                     [&](const std_msgs::msg::Header& h) { late.add(h); });
  Executor exec;
  exec.add(listener);
  ASSERT_TRUE(exec.spinUntil([&] { return late.size() >= 2; }, 5s));
  EXPECT_EQ(late.get(), framesFrom(0, 2));
  EXPECT_EQ(latched->intraProcessSamples(), 0u);
}
