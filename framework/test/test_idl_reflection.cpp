#include "ironflight/framework/idl_reflection.hpp"

#include <gtest/gtest.h>

#include "ironflight/testing/paths.hpp"

#include <fastdds/rtps/common/SerializedPayload.h>
#include <ironflight_msgs/msg/JetCommandPubSubTypes.h>
#include <ironflight_msgs/srv/InjectFaultPubSubTypes.h>
#include <lifecycle_msgs/srv/ChangeStatePubSubTypes.h>
#include <sensor_msgs/msg/ImuPubSubTypes.h>
#include <std_msgs/msg/HeaderPubSubTypes.h>

using namespace ironflight::framework;

namespace {
template <class PubSubT>
std::vector<std::uint8_t> serialize(typename PubSubT::type& m) {
  PubSubT t;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(t.getSerializedSizeProvider(&m)());
  EXPECT_TRUE(t.serialize(&m, &payload));
  return {payload.data, payload.data + payload.length};
}
}  // namespace

TEST(IdlReflection, DecodesHeaderAsRos2TopicEchoPrintsIt) {
  IdlRegistry reg(IdlRegistry::defaultRoot());
  std_msgs::msg::Header h;
  h.stamp().sec(12);
  h.stamp().nanosec(500);
  h.frame_id("base_link");
  const auto bytes = serialize<std_msgs::msg::HeaderPubSubType>(h);
  EXPECT_EQ(toYaml(reg.decode("std_msgs::msg::dds_::Header_", bytes)),
            "stamp:\n  sec: 12\n  nanosec: 500\nframe_id: base_link\n");
}

TEST(IdlReflection, DecodesImuWithArraysAndServiceRequests) {
  IdlRegistry reg(IdlRegistry::defaultRoot());
  sensor_msgs::msg::Imu imu;
  imu.orientation().w(1.0);
  imu.linear_acceleration().z(9.81);
  imu.orientation_covariance()[0] = -1.0;
  const auto v = reg.decode("sensor_msgs/msg/Imu", serialize<sensor_msgs::msg::ImuPubSubType>(imu));
  const std::string y = toYaml(v);
  EXPECT_NE(y.find("orientation:\n  x: 0.0\n  y: 0.0\n  z: 0.0\n  w: 1.0\n"), std::string::npos) << y;
  EXPECT_NE(y.find("orientation_covariance:\n- -1.0\n- 0.0\n"), std::string::npos) << y;
  EXPECT_NE(y.find("  z: 9.81\n"), std::string::npos) << y;

  lifecycle_msgs::srv::ChangeState_Request req;
  req.transition().id(3);
  req.transition().label("activate");
  EXPECT_EQ(toYaml(reg.decode("lifecycle_msgs::srv::dds_::ChangeState_Request_",
                              serialize<lifecycle_msgs::srv::ChangeState_RequestPubSubType>(req))),
            "transition:\n  id: 3\n  label: activate\n");
}

// ironflight_msgs' .idl are generated from .msg/.srv into the build tree (second root),
// with rosidl_adapter's typedefs for fixed-size arrays (typedef double double__4[4]).
TEST(IdlReflection, DecodesTypesGeneratedFromMsgFiles) {
  IdlRegistry reg(IdlRegistry::defaultRoot());
  ironflight_msgs::msg::JetCommand cmd;
  cmd.header().frame_id("base");
  cmd.throttle() = {10.0, 20.0, 30.0, 40.5};
  cmd.turbine_command()[2] = 1;
  EXPECT_EQ(toYaml(reg.decode("ironflight_msgs::msg::dds_::JetCommand_",
                              serialize<ironflight_msgs::msg::JetCommandPubSubType>(cmd))),
            "header:\n  stamp:\n    sec: 0\n    nanosec: 0\n  frame_id: base\n"
            "throttle:\n- 10.0\n- 20.0\n- 30.0\n- 40.5\nturbine_command:\n- 0\n- 0\n- 1\n- 0\n");

  ironflight_msgs::srv::InjectFault_Request req;
  req.fault().target("jet/2");
  req.fault().magnitude(0.5);
  const std::string y = toYaml(reg.decode("ironflight_msgs/srv/InjectFault_Request",
                                          serialize<ironflight_msgs::srv::InjectFault_RequestPubSubType>(req)));
  EXPECT_NE(y.find("fault:\n  header:\n"), std::string::npos) << y;
  EXPECT_NE(y.find("  target: jet/2\n"), std::string::npos) << y;
  EXPECT_NE(y.find("  magnitude: 0.5\n"), std::string::npos) << y;
}

TEST(IdlReflection, SearchesEveryRootInOrder) {
  const std::string src = ironflight::testing::sourceDir() + "/idl";
  IdlRegistry only_source(src);
  EXPECT_THROW(only_source.structForType("ironflight_msgs/msg/Heartbeat"), IdlError);
  IdlRegistry both("/nonexistent:" + src + ":" + IdlRegistry::defaultRoot());
  EXPECT_EQ(both.structForType("ironflight_msgs/msg/Heartbeat").members.size(), 5u);
}

TEST(IdlReflection, RejectsTruncatedAndMalformedPayloads) {
  IdlRegistry reg(IdlRegistry::defaultRoot());
  std_msgs::msg::Header h;
  h.frame_id("frame");
  auto bytes = serialize<std_msgs::msg::HeaderPubSubType>(h);
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<long>(n));
    EXPECT_THROW(reg.decode("std_msgs/msg/Header", cut), DecodeError) << "truncated to " << n;
  }
  auto bad = bytes;
  bad[12] = 0xff;  // string length byte: far beyond the payload
  EXPECT_THROW(reg.decode("std_msgs/msg/Header", bad), DecodeError);
  EXPECT_THROW(reg.structForType("no_pkg/msg/Nothing"), IdlError);
}

TEST(IdlReflection, TypeNameMapping) {
  EXPECT_EQ(rosTypeName("sensor_msgs::msg::dds_::Imu_"), "sensor_msgs/msg/Imu");
  EXPECT_EQ(ddsTypeName("nav_msgs/msg/Odometry"), "nav_msgs::msg::dds_::Odometry_");
  EXPECT_EQ(rosTypeName("lifecycle_msgs::srv::dds_::ChangeState_Request_"), "lifecycle_msgs/srv/ChangeState_Request");
}

// encode() builds from YAML the bytes fastddsgen's generated code serializes, field for field.
TEST(IdlReflection, EncodesYamlValuesAsTheGeneratedTypesSerialize) {
  IdlRegistry reg(IdlRegistry::defaultRoot());
  std_msgs::msg::Header h;
  h.stamp().sec(-12);
  h.stamp().nanosec(500);
  h.frame_id("base_link");
  EXPECT_EQ(reg.encode("std_msgs/msg/Header", YAML::Load("{stamp: {sec: -12, nanosec: 500}, frame_id: base_link}")),
            serialize<std_msgs::msg::HeaderPubSubType>(h));

  sensor_msgs::msg::Imu imu;
  imu.orientation().w(1.0);
  imu.linear_acceleration().z(9.81);
  imu.orientation_covariance()[0] = -1.0;
  imu.orientation_covariance()[8] = 0.5;
  EXPECT_EQ(reg.encode("sensor_msgs/msg/Imu", YAML::Load("{orientation: {w: 1}, linear_acceleration: {z: 9.81},"
                                                         " orientation_covariance: [-1.0, 0, 0, 0, 0, 0, 0, 0, 0.5]}")),
            serialize<sensor_msgs::msg::ImuPubSubType>(imu));

  lifecycle_msgs::srv::ChangeState_Request req;
  req.transition().id(3);
  EXPECT_EQ(reg.encode("lifecycle_msgs::srv::dds_::ChangeState_Request_", YAML::Load("{transition: {id: 3}}")),
            serialize<lifecycle_msgs::srv::ChangeState_RequestPubSubType>(req));
  std_msgs::msg::Header defaults;  // absent fields keep their defaults
  EXPECT_EQ(reg.encode("std_msgs/msg/Header", YAML::Load("{}")), serialize<std_msgs::msg::HeaderPubSubType>(defaults));
}

TEST(IdlReflection, EncodingNamesTheFieldAValueDoesNotFit) {
  IdlRegistry reg(IdlRegistry::defaultRoot());
  auto error = [&](const std::string& type, const std::string& yaml) {
    try {
      reg.encode(type, YAML::Load(yaml));
    } catch (const IdlError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("std_msgs/msg/Header", "{frame: x}"),
            "the message: std_msgs/msg/Header has no field 'frame' (it has: stamp, frame_id)");
  EXPECT_EQ(error("std_msgs/msg/Header", "{stamp: {sec: soon}}"),
            "field 'stamp.sec': 'soon' is not an integer in [-2147483648, 2147483647]");
  EXPECT_EQ(error("std_msgs/msg/Header", "{stamp: {nanosec: -1}}"),
            "field 'stamp.nanosec': '-1' is not an integer in [0, 4294967295]");
  EXPECT_EQ(error("std_msgs/msg/Header", "{stamp: 3}"),
            "field 'stamp': expected a map of the fields of builtin_interfaces/msg/Time, got '3'");
  EXPECT_EQ(error("sensor_msgs/msg/Imu", "{orientation_covariance: [1, 2]}"),
            "field 'orientation_covariance': an array of 9 items, got 2");
  EXPECT_EQ(error("sensor_msgs/msg/Imu", "{orientation: {x: fast}}"), "field 'orientation.x': 'fast' is not a number");
}
