// Serialized bytes compared with payloads written out by hand from the CDR rules,
// not captured from the serializer:
//   - XCDR1 / plain CDR, little endian: 4-byte encapsulation header 00 01 00 00
//     (CDR_LE, options 0);
//   - every primitive aligned to its size, offsets counted from the end of the
//     encapsulation header;
//   - string = uint32 length including the NUL, the bytes, the NUL;
//   - sequence = uint32 element count, then the elements; fixed arrays: elements only;
//   - double = IEEE 754 binary64, little endian, aligned to 8.
// Each test also decodes the hand-written bytes and compares with the message.
#include "idl_test_types.hpp"

#include <gtest/gtest.h>

namespace ironflight::idl::test {
namespace {

// Little-endian IEEE 754 doubles used below (sign/exponent in the last two bytes).
#define D_0_0 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00    // 0.0
#define D_0_25 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xD0, 0x3F   // 0.25 = 0x3FD0000000000000
#define D_0_5 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xE0, 0x3F    // 0.5  = 0x3FE0000000000000
#define D_M0_5 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xE0, 0xBF   // -0.5 = 0xBFE0000000000000
#define D_1_0 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xF0, 0x3F    // 1.0  = 0x3FF0000000000000
#define D_M1_0 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xF0, 0xBF   // -1.0 = 0xBFF0000000000000
#define D_2_0 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x40    // 2.0  = 0x4000000000000000
#define D_8_0 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x20, 0x40    // 8.0  = 0x4020000000000000
#define D_50_0 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x49, 0x40   // 50.0 = 0x4049000000000000
#define D_100_0 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x59, 0x40  // 100.0= 0x4059000000000000
#define ENCAPSULATION_CDR_LE 0x00, 0x01, 0x00, 0x00

template <class PubSub, class Message>
void expectWire(const Message& message, const Bytes& expected) {
  EXPECT_EQ(serialize<PubSub>(message), expected);
  Message decoded;
  ASSERT_TRUE(deserialize<PubSub>(expected, decoded));
  EXPECT_EQ(decoded, message);
}

TEST(IdlWireBytes, BuiltinInterfacesTime) {
  builtin_interfaces::msg::Time time;
  time.sec(-2);
  time.nanosec(999999999);
  const Bytes expected = {
      ENCAPSULATION_CDR_LE,
      0xFE,
      0xFF,
      0xFF,
      0xFF,  // [0]  int32 sec = -2 (two's complement)
      0xFF,
      0xC9,
      0x9A,
      0x3B,  // [4]  uint32 nanosec = 999999999 = 0x3B9AC9FF
  };
  expectWire<builtin_interfaces::msg::TimePubSubType>(time, expected);
}

TEST(IdlWireBytes, StdMsgsHeaderWithFrameId) {
  std_msgs::msg::Header header;
  header.stamp().sec(1700000000);
  header.stamp().nanosec(500000000);
  header.frame_id("base_link");
  const Bytes expected = {
      ENCAPSULATION_CDR_LE,
      0x00,
      0xF1,
      0x53,
      0x65,  // [0]  stamp.sec = 1700000000 = 0x6553F100
      0x00,
      0x65,
      0xCD,
      0x1D,  // [4]  stamp.nanosec = 500000000 = 0x1DCD6500
      0x0A,
      0x00,
      0x00,
      0x00,  // [8]  frame_id length = 9 chars + NUL = 10
      'b',
      'a',
      's',
      'e',
      '_',
      'l',
      'i',
      'n',
      'k',
      0x00,  // [12] "base_link\0"; no tail padding
  };
  expectWire<std_msgs::msg::HeaderPubSubType>(header, expected);
}

TEST(IdlWireBytes, SensorMsgsImu) {
  sensor_msgs::msg::Imu imu;
  imu.header().stamp().sec(10);
  imu.header().stamp().nanosec(20);
  imu.header().frame_id("imu_link");
  imu.orientation().x(0.5);
  imu.orientation().y(-0.5);
  imu.orientation().z(0.5);
  imu.orientation().w(0.5);
  imu.orientation_covariance() = {0.25, 0, 0, 0, 0.25, 0, 0, 0, 0.25};
  imu.angular_velocity().x(1.0);
  imu.angular_velocity().y(-1.0);
  imu.angular_velocity().z(2.0);
  imu.angular_velocity_covariance() = {-1.0, 0, 0, 0, 0, 0, 0, 0, 0};  // -1: "not provided"
  imu.linear_acceleration().x(0.0);
  imu.linear_acceleration().y(0.5);
  imu.linear_acceleration().z(8.0);
  imu.linear_acceleration_covariance() = {1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0};
  const Bytes expected = {
      ENCAPSULATION_CDR_LE,
      0x0A,
      0x00,
      0x00,
      0x00,  // [0]  header.stamp.sec = 10
      0x14,
      0x00,
      0x00,
      0x00,  // [4]  header.stamp.nanosec = 20
      0x09,
      0x00,
      0x00,
      0x00,  // [8]  header.frame_id length = 8 + NUL
      'i',
      'm',
      'u',
      '_',
      'l',
      'i',
      'n',
      'k',
      0x00,  // [12] "imu_link\0", ends at 21
      0x00,
      0x00,
      0x00,  // [21] padding: next double must start at a multiple of 8
      D_0_5,
      D_M0_5,
      D_0_5,
      D_0_5,  // [24] orientation x, y, z, w
      D_0_25,
      D_0_0,
      D_0_0,  // [56] orientation_covariance[9], row-major
      D_0_0,
      D_0_25,
      D_0_0,
      D_0_0,
      D_0_0,
      D_0_25,
      D_1_0,
      D_M1_0,
      D_2_0,  // [128] angular_velocity x, y, z
      D_M1_0,
      D_0_0,
      D_0_0,  // [152] angular_velocity_covariance[9]
      D_0_0,
      D_0_0,
      D_0_0,
      D_0_0,
      D_0_0,
      D_0_0,
      D_0_0,
      D_0_5,
      D_8_0,  // [224] linear_acceleration x, y, z
      D_1_0,
      D_0_0,
      D_0_0,  // [248] linear_acceleration_covariance[9]
      D_0_0,
      D_1_0,
      D_0_0,
      D_0_0,
      D_0_0,
      D_1_0,  // ends at 320: 324 bytes with the header
  };
  ASSERT_EQ(expected.size(), 324u);
  expectWire<sensor_msgs::msg::ImuPubSubType>(imu, expected);
}

TEST(IdlWireBytes, LifecycleChangeStateRequest) {
  lifecycle_msgs::srv::ChangeState_Request request;
  request.transition().id(lifecycle_msgs::msg::Transition_Constants::TRANSITION_ACTIVATE);
  request.transition().label("activate");
  const Bytes expected = {
      ENCAPSULATION_CDR_LE,
      0x03,  // [0]  transition.id = TRANSITION_ACTIVATE (uint8)
      0x00,
      0x00,
      0x00,  // [1]  padding: the string length is a uint32, aligned to 4
      0x09,
      0x00,
      0x00,
      0x00,  // [4]  transition.label length = 8 + NUL
      'a',
      'c',
      't',
      'i',
      'v',
      'a',
      't',
      'e',
      0x00,  // [8] "activate\0"
  };
  expectWire<lifecycle_msgs::srv::ChangeState_RequestPubSubType>(request, expected);
}

TEST(IdlWireBytes, IronflightJetCommandWithEmptyFrameId) {
  ironflight_msgs::msg::JetCommand command;
  command.header().stamp().sec(1);
  command.header().stamp().nanosec(2);
  command.throttle() = {50.0, 100.0, 0.0, 8.0};
  namespace c = ironflight_msgs::msg::JetCommand_Constants;
  command.turbine_command() = {c::TURBINE_NO_CHANGE, c::TURBINE_START, c::TURBINE_STOP, c::TURBINE_NO_CHANGE};
  const Bytes expected = {
      ENCAPSULATION_CDR_LE,
      0x01,
      0x00,
      0x00,
      0x00,  // [0]  header.stamp.sec = 1
      0x02,
      0x00,
      0x00,
      0x00,  // [4]  header.stamp.nanosec = 2
      0x01,
      0x00,
      0x00,
      0x00,  // [8]  header.frame_id length = 1: an empty string is just NUL
      0x00,  // [12] NUL
      0x00,
      0x00,
      0x00,  // [13] padding to 16 for the doubles
      D_50_0,
      D_100_0,
      D_0_0,
      D_8_0,  // [16] throttle[4] (fixed array: no count)
      0x00,
      0x01,
      0x02,
      0x00,  // [48] turbine_command[4]
  };
  expectWire<ironflight_msgs::msg::JetCommandPubSubType>(command, expected);
}

TEST(IdlWireBytes, SequenceOfStringsHasCountThenStrings) {
  sensor_msgs::msg::JointState joints;
  joints.name() = {"a", "bc"};
  joints.position() = {1.0};
  const Bytes expected = {
      ENCAPSULATION_CDR_LE,
      0x00,
      0x00,
      0x00,
      0x00,  // [0]  stamp.sec
      0x00,
      0x00,
      0x00,
      0x00,  // [4]  stamp.nanosec
      0x01,
      0x00,
      0x00,
      0x00,  // [8]  frame_id length 1 ("")
      0x00,
      0x00,
      0x00,
      0x00,  // [12] NUL + padding to 16
      0x02,
      0x00,
      0x00,
      0x00,  // [16] name: 2 elements
      0x02,
      0x00,
      0x00,
      0x00,  // [20] "a": length 2
      'a',
      0x00,
      0x00,
      0x00,  // [24] "a\0" + padding to 28
      0x03,
      0x00,
      0x00,
      0x00,  // [28] "bc": length 3
      'b',
      'c',
      0x00,
      0x00,  // [32] "bc\0" + padding to 36
      0x01,
      0x00,
      0x00,
      0x00,   // [36] position: 1 element
      D_1_0,  // [40] position[0] (40 is a multiple of 8: no padding)
      0x00,
      0x00,
      0x00,
      0x00,  // [48] velocity: 0 elements
      0x00,
      0x00,
      0x00,
      0x00,  // [52] effort: 0 elements
  };
  expectWire<sensor_msgs::msg::JointStatePubSubType>(joints, expected);
}

TEST(IdlWireBytes, BadBooleanByteIsRejectedNotThrown) {
  // ChangeState_Response { boolean success }: CDR booleans are 0 or 1. fastcdr
  // throws BadParamException on other values; the widened catch in the generated
  // PubSubType turns that into deserialize() == false.
  const Bytes payload = {ENCAPSULATION_CDR_LE, 0x02};
  lifecycle_msgs::srv::ChangeState_Response response;
  bool ok = true;
  EXPECT_NO_THROW(ok = deserialize<lifecycle_msgs::srv::ChangeState_ResponsePubSubType>(payload, response));
  EXPECT_FALSE(ok);
  const Bytes good = {ENCAPSULATION_CDR_LE, 0x01};
  ASSERT_TRUE(deserialize<lifecycle_msgs::srv::ChangeState_ResponsePubSubType>(good, response));
  EXPECT_TRUE(response.success());
}

}  // namespace
}  // namespace ironflight::idl::test
