// Hostile samples from another participant: malformed CDR and inputs a
// callback rejects are counted per subscription, and the node keeps going.
#include <gtest/gtest.h>

#include <sensor_msgs/msg/ImuPubSubTypes.h>

#include <atomic>
#include <cmath>
#include <stdexcept>

#include "ironflight/framework/generic.hpp"
#include "ironflight/framework/input_checks.hpp"
#include "ironflight/framework/node.hpp"
#include "test_support.hpp"

using namespace ironflight::framework;
using namespace std::chrono_literals;
using ironflight::framework::testing::eventually;
using ironflight::framework::testing::isolatedOptions;

TEST(HostileSamples, MalformedCdrIsCountedAndTheNextGoodSampleArrives) {
  Context listener_ctx(isolatedOptions("listener"));
  Context hostile_ctx(isolatedOptions("hostile"));
  Node listener(listener_ctx, "listener");
  Node hostile(hostile_ctx, "hostile");
  std::atomic<int> received{0};
  auto sub = listener.createSubscription<sensor_msgs::msg::ImuPubSubType>(
      "/imu", QosProfile{}.reliable().keepLast(100), [&](const sensor_msgs::msg::Imu&) { ++received; });
  GenericPublisher garbage(hostile, "/imu", "sensor_msgs::msg::dds_::Imu_", QosProfile{}.reliable().keepLast(100));
  Executor exec;
  exec.add(listener);
  ASSERT_TRUE(eventually([&] { return garbage.matchedSubscriptions() == 1; }));
  // A truncated body (header only), then a body of the right size whose string length is absurd.
  SerializedMessage truncated{{0x00, 0x01, 0x00, 0x00, 0x01, 0x02, 0x03}, 0};
  SerializedMessage absurd{{0x00, 0x01, 0x00, 0x00}, 0};
  absurd.data.resize(4 + 400, 0xff);
  ASSERT_TRUE(garbage.publish(truncated));
  ASSERT_TRUE(garbage.publish(absurd));
  // A good one (serialized by the real type).
  sensor_msgs::msg::Imu imu;
  sensor_msgs::msg::ImuPubSubType t;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(t.getSerializedSizeProvider(&imu)());
  ASSERT_TRUE(t.serialize(&imu, &payload));
  SerializedMessage good{{payload.data, payload.data + payload.length}, 0};
  ASSERT_TRUE(garbage.publish(good));
  EXPECT_TRUE(exec.spinUntil([&] { return received == 1; }, 5s));
  exec.spinSome();
  EXPECT_EQ(received, 1);
  EXPECT_EQ(sub->malformedSamples(), 2u);
  EXPECT_EQ(listener.rejectedInputs(), 2u);
}

TEST(HostileSamples, ACallbackThatThrowsRejectsTheSampleAndTheNodeGoesOn) {
  Context ctx(isolatedOptions());
  Node listener(ctx, "listener");
  Node talker(ctx, "talker");
  std::atomic<int> accepted{0};
  auto sub = listener.createSubscription<sensor_msgs::msg::ImuPubSubType>(
      "/imu", QosProfile{}.reliable().keepLast(100), [&](const sensor_msgs::msg::Imu& m) {
        requireFinite(m.angular_velocity().x(), "angular_velocity.x");
        if (m.angular_velocity().y() > 1.0) throw std::out_of_range("y too large");
        ++accepted;
      });
  auto pub = talker.createPublisher<sensor_msgs::msg::ImuPubSubType>("/imu", QosProfile{}.reliable().keepLast(100));
  Executor exec;
  exec.add(listener);
  ASSERT_TRUE(eventually([&] { return pub->matchedSubscriptions() == 1; }));
  sensor_msgs::msg::Imu m;
  m.angular_velocity().x(std::nan(""));
  for (int i = 0; i < 12; ++i) pub->publish(m);  // logged at the 1st and the 10th
  m.angular_velocity().x(0.0);
  m.angular_velocity().y(2.0);
  pub->publish(m);
  m.angular_velocity().y(0.0);
  pub->publish(m);
  EXPECT_TRUE(exec.spinUntil([&] { return accepted == 1; }, 5s));
  EXPECT_EQ(sub->rejectedSamples(), 13u);
  EXPECT_EQ(listener.rejectedInputs(), 13u);
  EXPECT_EQ(sub->malformedSamples(), 0u);
}

// A generic (serialized) subscription, as the recorder and `topic echo` use:
// a callback that throws rejects that sample, the next ones still arrive.
TEST(HostileSamples, AGenericSubscriptionsThrowingCallbackRejectsTheSample) {
  // Two participants: one registers the type as serialized bytes, the other as Imu.
  Context listener_ctx(isolatedOptions("listener"));
  Context talker_ctx(isolatedOptions("talker"));
  Node listener(listener_ctx, "listener");
  Node talker(talker_ctx, "talker");
  std::atomic<int> calls{0}, accepted{0};
  auto sub = createGenericSubscription(listener, "/imu", "sensor_msgs::msg::dds_::Imu_",
                                       QosProfile{}.reliable().keepLast(100), [&](const SerializedMessage&) {
                                         if (++calls <= 2) throw std::runtime_error("cannot decode");
                                         ++accepted;
                                       });
  auto pub = talker.createPublisher<sensor_msgs::msg::ImuPubSubType>("/imu", QosProfile{}.reliable().keepLast(100));
  Executor exec;
  exec.add(listener);
  ASSERT_TRUE(eventually([&] { return pub->matchedSubscriptions() == 1; }));
  sensor_msgs::msg::Imu m;
  for (int i = 0; i < 3; ++i) pub->publish(m);
  EXPECT_TRUE(exec.spinUntil([&] { return accepted == 1; }, 5s));
  EXPECT_EQ(sub->rejectedSamples(), 2u);
  EXPECT_EQ(listener.rejectedInputs(), 2u);
}

TEST(InputChecks, StampGateRefusesOutOfOrderAndFarFutureStamps) {
  StampGate gate(1.0);
  EXPECT_NO_THROW(gate.check(10.0, 10.0));
  EXPECT_NO_THROW(gate.check(10.5, 10.0));              // up to 1 s ahead: clocks of two hosts
  EXPECT_THROW(gate.check(10.2, 10.6), InputRejected);  // older than the last accepted
  EXPECT_THROW(gate.check(20.0, 10.6), InputRejected);  // far ahead
  EXPECT_THROW(gate.check(std::nan(""), 10.6), InputRejected);
  EXPECT_NO_THROW(gate.check(10.7, 10.6));
  gate.reset();
  EXPECT_NO_THROW(gate.check(1.0, 10.6));
  EXPECT_THROW(requireEnumAtMost(5, 4, "state"), InputRejected);
  EXPECT_THROW(requireSizeAtMost(11, 10, "names"), InputRejected);
}
