#include "ironflight/framework/idl_reflection.hpp"

#include <gtest/gtest.h>

#include <fastdds/rtps/common/SerializedPayload.h>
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
