// Foreign-vendor interop: an ironflight Node (Fast DDS 2.9 underneath) and a
// plain Cyclone DDS 0.10 C program (tests/interop/cyclone_peer.c, types from
// Cyclone's idlc) exchange std_msgs/Header both ways on ROS 2 topic names,
// both held on loopback and unicast discovery in an isolated domain.
#include <gtest/gtest.h>

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <std_msgs/msg/HeaderPubSubTypes.h>

#include <atomic>
#include <mutex>
#include <sstream>

#include "child_process.hpp"
#include "ironflight/framework/node.hpp"
#include "ironflight/testing/dds_test_support.hpp"

using namespace ironflight::framework;
using namespace std::chrono_literals;
using ironflight::interop::ChildProcess;
using ironflight::testing::isolatedDomainId;
using ironflight::testing::isolatedOptions;

namespace {

// Cyclone on loopback only, no multicast, unicast discovery to 127.0.0.1 on
// the ports of participant indices 0..40 (ironflight's Context probes 0..31).
const char* kCycloneUri =
    "<CycloneDDS><Domain id=\"any\">"
    "<General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>"
    "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
    "</Domain></CycloneDDS>";

// The generated Header type, recording the encapsulation id (first two
// payload bytes) of every sample it decodes: what the writer put on the wire.
class EncapsulationRecordingHeaderType : public std_msgs::msg::HeaderPubSubType {
 public:
  explicit EncapsulationRecordingHeaderType(std::atomic<int>* last) : last_(last) {}
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    if (payload->length >= 2) last_->store((payload->data[0] << 8) | payload->data[1]);
    return HeaderPubSubType::deserialize(payload, data);
  }

 private:
  std::atomic<int>* last_;
};

}  // namespace

TEST(CycloneInterop, HeaderBothWaysWithCycloneDds) {
  const int domain = isolatedDomainId();
  ChildProcess cyclone({INTEROP_CYCLONE_PEER, "--domain", std::to_string(domain), "--timeout-s", "40"},
                       {std::string("CYCLONEDDS_URI=") + kCycloneUri});
  const auto repr = cyclone.waitForLine("writer_data_representation=", 10s);
  ASSERT_TRUE(repr.has_value()) << "cyclone_peer did not start:\n" << cyclone.transcript();
  // A Cyclone writer writes the first representation it offers: XCDR1, as Fast DDS 2.9.
  EXPECT_NE(repr->find("writer_data_representation=XCDR1"), std::string::npos) << *repr;
  ASSERT_TRUE(cyclone.waitForLine("ready", 5s).has_value());

  Context ctx(isolatedOptions("interop_cyclone"));
  Node node(ctx, "interop_cyclone");
  std::mutex m;
  std::optional<std_msgs::msg::Header> hello, echo;
  auto sub = node.createSubscription<std_msgs::msg::HeaderPubSubType>("/interop/from_cyclone", QosProfile::defaults(),
                                                                      [&](const std_msgs::msg::Header& h) {
                                                                        std::lock_guard<std::mutex> lock(m);
                                                                        if (h.frame_id() == "hello_from_cyclone")
                                                                          hello = h;
                                                                        if (h.frame_id().rfind("echo:", 0) == 0)
                                                                          echo = h;
                                                                      });
  auto pub = node.createPublisher<std_msgs::msg::HeaderPubSubType>("/interop/to_cyclone");
  EXPECT_EQ(pub->topicName(), "/interop/to_cyclone");

  // A second participant reads the same DDS topic with a raw Fast DDS reader
  // whose type records the encapsulation Cyclone used.
  std::atomic<int> cyclone_encapsulation{-1};
  Context wire_ctx(isolatedOptions("interop_wire"));
  auto* wire_topic = wire_ctx.topic("rt/interop/from_cyclone",
                                    std::make_unique<EncapsulationRecordingHeaderType>(&cyclone_encapsulation));
  eprosima::fastdds::dds::DataReaderQos rq = wire_ctx.subscriber()->get_default_datareader_qos();
  toFastDds(QosProfile::defaults(), &rq);
  auto* wire_reader = wire_ctx.subscriber()->create_datareader(wire_topic, rq);
  ASSERT_NE(wire_reader, nullptr);

  Executor exec;
  exec.add(node);
  std_msgs::msg::Header out;
  out.stamp().sec(1700000000);
  out.stamp().nanosec(123456789u);
  out.frame_id("ironflight_to_cyclone");
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  auto both = [&] {
    std::lock_guard<std::mutex> lock(m);
    return hello.has_value() && echo.has_value();
  };
  auto drain_wire = [&] {
    std_msgs::msg::Header ignored;
    eprosima::fastdds::dds::SampleInfo info;
    while (wire_reader->take_next_sample(&ignored, &info) == ReturnCode_t::RETCODE_OK) {}
  };
  while ((!both() || cyclone_encapsulation.load() < 0) && std::chrono::steady_clock::now() < deadline) {
    pub->publish(out);
    exec.spinUntil(both, 100ms);
    drain_wire();
  }
  ASSERT_TRUE(both()) << "nothing (or only part) came back from Cyclone; its output:\n" << cyclone.transcript();

  // Cyclone -> ironflight: its own message, field by field.
  EXPECT_EQ(hello->stamp().sec(), 4242);
  EXPECT_EQ(hello->stamp().nanosec(), 999000111u);
  EXPECT_EQ(hello->frame_id(), "hello_from_cyclone");
  // ironflight -> Cyclone -> ironflight: the echo carries what Cyclone decoded.
  EXPECT_EQ(echo->stamp().sec(), 1700000001);
  EXPECT_EQ(echo->stamp().nanosec(), 123456789u);
  EXPECT_EQ(echo->frame_id(), "echo:ironflight_to_cyclone");

  // What Cyclone printed on receipt: the values, and the encapsulation
  // ironflight's writer used (0x0001 = CDR_LE, XCDR1).
  const auto got = cyclone.waitForLine("received ", 5s);
  ASSERT_TRUE(got.has_value()) << cyclone.transcript();
  EXPECT_EQ(*got, "received sec=1700000000 nanosec=123456789 frame_id=ironflight_to_cyclone encapsulation=0001");
  // What Cyclone's writer put on the wire, seen by a Fast DDS reader.
  EXPECT_EQ(cyclone_encapsulation.load(), 0x0001) << "Cyclone did not write XCDR1 little endian";

  // Cyclone announced only loopback unicast locators (GUID prefixes start
  // with the vendor id: 01.10 is Eclipse Cyclone DDS, 01.0f eProsima).
  int cyclone_participants = 0;
  for (const auto& p : ctx.discoveredParticipants()) {
    if (p.gid[0] != 0x01 || p.gid[1] != 0x10) continue;
    ++cyclone_participants;
    EXPECT_FALSE(p.locators.empty());
    for (const auto& l : p.locators) {
      EXPECT_FALSE(l.multicast) << "Cyclone announced " << l.text;
      EXPECT_TRUE(l.loopback) << "Cyclone announced " << l.text;
    }
  }
  EXPECT_EQ(cyclone_participants, 1);

  const auto status = cyclone.wait(15s);
  ASSERT_TRUE(status.has_value()) << "cyclone_peer did not finish";
  EXPECT_EQ(*status, 0) << cyclone.transcript();
}
