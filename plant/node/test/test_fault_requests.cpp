// Fault request parsing of the plant node (strings, YAML maps, messages).
#include <gtest/gtest.h>

#include "ironflight/plant_node/fault_requests.hpp"

using namespace ironflight::plant_node;
using ironflight::plant::FaultKind;

TEST(FaultRequests, SpecStringWithOptionalFields) {
  auto f = faultFromSpec("imu:off:0.5");
  EXPECT_EQ(f.target, "imu");
  EXPECT_EQ(f.kind, FaultKind::Off);
  EXPECT_DOUBLE_EQ(f.start_time, 0.5);
  EXPECT_DOUBLE_EQ(f.duration, 0.0);
  f = faultFromSpec("jet/2:thrust_loss:3:1.5:0.4");
  EXPECT_EQ(f.target, "jet_2");
  EXPECT_EQ(f.kind, FaultKind::ThrustLoss);
  EXPECT_DOUBLE_EQ(f.duration, 1.5);
  EXPECT_DOUBLE_EQ(f.magnitude, 0.4);
}

TEST(FaultRequests, Aliases) {
  auto f = makeFaultRequest("camera", "bias", 0, 0, 0.1);
  EXPECT_EQ(f.kind, FaultKind::Wrong);
  EXPECT_DOUBLE_EQ(f.magnitude, 0.1);
  EXPECT_DOUBLE_EQ(f.scale, 1.0);
  f = makeFaultRequest("imu", "scale", 0, 0, 1.2);
  EXPECT_EQ(f.kind, FaultKind::Wrong);
  EXPECT_DOUBLE_EQ(f.scale, 1.2);
  EXPECT_DOUBLE_EQ(f.magnitude, 0.0);
  f = makeFaultRequest("wind", "gust_y", 1, 2, -30);
  EXPECT_EQ(f.kind, FaultKind::Gust);
  EXPECT_EQ(f.direction, Eigen::Vector3d::UnitY());
  EXPECT_DOUBLE_EQ(f.magnitude, -30.0);
}

TEST(FaultRequests, YamlMapAndErrors) {
  auto f = faultFromYaml(
      YAML::Load("{target: wind, kind: gust, start: 2, duration: 1, magnitude: 40, direction: [0, 1, 0]}"));
  EXPECT_EQ(f.kind, FaultKind::Gust);
  EXPECT_EQ(f.direction, Eigen::Vector3d::UnitY());
  EXPECT_THROW(faultFromYaml(YAML::Load("{target: imu, kind: off}")), std::invalid_argument);
  EXPECT_THROW(faultFromYaml(YAML::Load("{target: imu, kind: off, start: 1, colour: red}")), std::invalid_argument);
  EXPECT_THROW(faultFromSpec("imu:off"), std::invalid_argument);
  EXPECT_THROW(faultFromSpec("imu:off:soon"), std::invalid_argument);
  EXPECT_THROW(faultFromSpec("imu:off:-1"), std::invalid_argument);
  EXPECT_THROW(faultFromSpec(":off:1"), std::invalid_argument);
  try {
    faultFromSpec("imu:explode:1");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("explode"), std::string::npos);
  }
}

TEST(FaultRequests, FromMessage) {
  ironflight_msgs::msg::FaultInjection m;
  m.target("ft/1");
  m.kind("garbage");
  m.start_time().sec(1);
  m.start_time().nanosec(250000000);
  m.duration().sec(2);
  const auto f = faultFromMessage(m);
  EXPECT_EQ(f.target, "ft_1");
  EXPECT_EQ(f.kind, FaultKind::Garbage);
  EXPECT_DOUBLE_EQ(f.start_time, 1.25);
  EXPECT_DOUBLE_EQ(f.duration, 2.0);
}
