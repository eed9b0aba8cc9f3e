// The BasePoseEstimator component on DDS. A synthetic stationary robot (level
// IMU measuring the gravity specific force, tracking camera at a fixed pose,
// camera samples delivered 20 ms late) is published by a test node while the
// test steps simulated time on /clock.
#include <gtest/gtest.h>
#include <unistd.h>

#include <ironflight_msgs/msg/EstimatorHealthPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <rosgraph_msgs/msg/ClockPubSubTypes.h>
#include <sensor_msgs/msg/ImuPubSubTypes.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <mutex>
#include <vector>

#include "ironflight/testing/dds_test_support.hpp"
#include "ironflight/base_estimator_node/base_estimator_node.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/msg_conversions.hpp"

using namespace ironflight::framework;
namespace msg = ironflight_msgs::msg;

namespace {

const Eigen::Vector3d kCameraPosition(1.0, -2.0, 0.8);
const Eigen::Quaterniond kCameraOrientation(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));

struct Rig {
  Context ctx{ironflight::testing::isolatedOptions()};
  std::unique_ptr<LifecycleNode> node;
  Node test{ctx, "test_driver"};
  std::shared_ptr<Publisher<rosgraph_msgs::msg::ClockPubSubType>> clock;
  std::shared_ptr<Publisher<sensor_msgs::msg::ImuPubSubType>> imu;
  std::shared_ptr<Publisher<nav_msgs::msg::OdometryPubSubType>> camera;
  std::shared_ptr<Subscription<nav_msgs::msg::OdometryPubSubType>> odom_sub;
  std::shared_ptr<Subscription<msg::EstimatorHealthPubSubType>> health_sub;
  std::mutex m;
  std::vector<nav_msgs::msg::Odometry> odoms;
  std::vector<msg::EstimatorHealth> healths;
  Executor exec;

  Rig() {
    ironflight::base_estimator_node::registerComponents();
    NodeOptions o;
    o.use_sim_time = true;
    // The synthetic sensors are noise-free and the robot stands still: every
    // sample repeats the previous one bit for bit, which the frozen-sensor
    // checks would (rightly) reject as stuck.
    o.parameter_overrides["imu_stuck_after"] = {YAML::Node(0), "", 0};
    o.parameter_overrides["camera_stuck_after"] = {YAML::Node(0), "", 0};
    node = ComponentRegistry::instance().create("ironflight/BasePoseEstimator", ctx, "base_estimator", o);
    clock = test.createPublisher<rosgraph_msgs::msg::ClockPubSubType>("/clock", QosProfile{}.reliable());
    imu = test.createPublisher<sensor_msgs::msg::ImuPubSubType>("/imu", QosProfile{}.reliable().keepLast(100));
    camera =
        test.createPublisher<nav_msgs::msg::OdometryPubSubType>("/camera/odom", QosProfile{}.reliable().keepLast(100));
    odom_sub = test.createSubscription<nav_msgs::msg::OdometryPubSubType>(
        "/estimation/base", QosProfile{}.reliable().keepLast(100), [this](const nav_msgs::msg::Odometry& x) {
          std::lock_guard<std::mutex> l(m);
          odoms.push_back(x);
        });
    health_sub = test.createSubscription<msg::EstimatorHealthPubSubType>(
        "/estimation/base/health", QosProfile{}.reliable().keepLast(100), [this](const msg::EstimatorHealth& x) {
          std::lock_guard<std::mutex> l(m);
          healths.push_back(x);
        });
  }
  void start() {
    ASSERT_TRUE(node->configure().accepted);
    ASSERT_TRUE(node->activate().accepted);
    exec.add(*node);
    exec.add(test);
    exec.spinUntil(
        [&] {
          return odom_sub->matchedPublishers() == 1 && health_sub->matchedPublishers() == 1 &&
                 clock->matchedSubscriptions() >= 1 && imu->matchedSubscriptions() == 1 &&
                 camera->matchedSubscriptions() == 1;
        },
        std::chrono::seconds(10));
  }
  void publishImu(double stamp, double gyro_x = 0.0) {
    sensor_msgs::msg::Imu s;
    s.header().stamp(toTimeMsg(stamp));
    s.header().frame_id("imu");
    s.orientation(toQuaternionMsg(Eigen::Quaterniond::Identity()));  // level (AHRS yaw is never used)
    s.angular_velocity(toVector3Msg(Eigen::Vector3d(gyro_x, 0.0, 0.0)));
    s.linear_acceleration(toVector3Msg(Eigen::Vector3d(0.0, 0.0, 9.80665)));  // specific force at rest
    imu->publish(s);
  }
  void publishCamera(double stamp) {
    nav_msgs::msg::Odometry c;
    c.header().stamp(toTimeMsg(stamp));
    c.header().frame_id("world");
    c.child_frame_id("camera");
    c.pose().pose().position(toPointMsg(kCameraPosition));
    c.pose().pose().orientation(toQuaternionMsg(kCameraOrientation));
    camera->publish(c);
  }
  // One 5 ms tick: two IMU samples (400 Hz), one camera sample taken 20 ms ago, then /clock.
  void tick(int k, bool nan_imu = false) {
    const double t = 0.005 * k;
    publishImu(t - 0.0025);
    publishImu(t, nan_imu ? std::numeric_limits<double>::quiet_NaN() : 0.0);
    if (t >= 0.02) publishCamera(t - 0.02);
    exec.spinUntil([] { return false; }, std::chrono::milliseconds(15));  // inputs first
    const std::size_t before = [&] {
      std::lock_guard<std::mutex> l(m);
      return odoms.size();
    }();
    rosgraph_msgs::msg::Clock c;
    c.clock(toTimeMsg(t));
    clock->publish(c);
    exec.spinUntil(
        [&] {
          std::lock_guard<std::mutex> l(m);
          return odoms.size() > before;
        },
        std::chrono::milliseconds(300));
  }
};

bool finite(const nav_msgs::msg::Odometry& o) {
  bool ok = std::isfinite(o.pose().pose().position().x()) && std::isfinite(o.pose().pose().position().y()) &&
            std::isfinite(o.pose().pose().position().z()) && std::isfinite(o.pose().pose().orientation().w()) &&
            std::isfinite(o.twist().twist().linear().x()) && std::isfinite(o.twist().twist().angular().x());
  for (double v : o.pose().covariance()) ok = ok && std::isfinite(v);
  for (double v : o.twist().covariance()) ok = ok && std::isfinite(v);
  return ok;
}
}  // namespace

TEST(BasePoseEstimatorNode, StationaryRobotConvergesToTheCameraPoseWithFiniteCovariance) {
  Rig rig;
  rig.start();
  for (int k = 1; k <= 200; ++k) rig.tick(k);  // 1 s of simulated time
  std::lock_guard<std::mutex> lock(rig.m);
  ASSERT_GE(rig.odoms.size(), 150u) << "the estimator did not publish at 200 Hz";
  const auto& last = rig.odoms.back();
  EXPECT_EQ(last.header().frame_id(), "world");
  EXPECT_EQ(last.child_frame_id(), "root_link");
  EXPECT_NEAR(toSeconds(last.header().stamp()), 1.0, 1e-9);
  // camera_in_base is the identity by default: the base pose is the camera pose.
  EXPECT_LT((toEigen(last.pose().pose().position()) - kCameraPosition).norm(), 0.01);
  const Eigen::Quaterniond q = toEigen(last.pose().pose().orientation());
  EXPECT_LT(q.angularDistance(kCameraOrientation), 0.01);
  EXPECT_LT(toEigen(last.twist().twist().linear()).norm(), 0.05);
  for (const auto& o : rig.odoms) ASSERT_TRUE(finite(o));
  for (int i = 0; i < 6; ++i) {
    EXPECT_GT(last.pose().covariance()[static_cast<std::size_t>(7 * i)], 0.0) << i;
    EXPECT_GT(last.twist().covariance()[static_cast<std::size_t>(7 * i)], 0.0) << i;
  }
  EXPECT_LT(last.pose().covariance()[0], 1e-3);  // position std well below 3 cm
  std::cout << "outputs: " << rig.odoms.size()
            << " position_error_m: " << (toEigen(last.pose().pose().position()) - kCameraPosition).norm()
            << " orientation_error_rad: " << q.angularDistance(kCameraOrientation)
            << " position_std_x_m: " << std::sqrt(last.pose().covariance()[0])
            << " health: " << rig.healths.back().message() << std::endl;
  ASSERT_GE(rig.healths.size(), 5u);
  EXPECT_EQ(rig.healths.back().estimator(), "base");
  EXPECT_EQ(rig.healths.back().status(), msg::EstimatorHealth_Constants::STATUS_OK) << rig.healths.back().message();
}

TEST(BasePoseEstimatorNode, NonFiniteImuSampleIsRejectedAndOutputStaysFinite) {
  Rig rig;
  rig.start();
  for (int k = 1; k <= 120; ++k) rig.tick(k, /*nan_imu=*/k == 80);
  std::lock_guard<std::mutex> lock(rig.m);
  ASSERT_GE(rig.odoms.size(), 60u);
  for (const auto& o : rig.odoms) ASSERT_TRUE(finite(o)) << toSeconds(o.header().stamp());
  EXPECT_LT((toEigen(rig.odoms.back().pose().pose().position()) - kCameraPosition).norm(), 0.01);
  ASSERT_FALSE(rig.healths.empty());
  EXPECT_NE(rig.healths.back().message().find("imu rejected 1"), std::string::npos) << rig.healths.back().message();
}

TEST(BasePoseEstimatorNode, BadParameterFailsConfigureNamingTheField) {
  ironflight::base_estimator_node::registerComponents();
  Context ctx(ironflight::testing::isolatedOptions());
  NodeOptions o;
  o.use_sim_time = true;
  o.parameter_overrides["gyro_noise_density"] = {YAML::Node(-1.0), "", 0};
  auto node = ComponentRegistry::instance().create("ironflight/BasePoseEstimator", ctx, "base_estimator", o);
  const auto r = node->configure();
  EXPECT_NE(node->currentState().id, LifecycleStateId::Inactive);
  EXPECT_NE(node->lastError().find("gyro_noise_density"), std::string::npos) << node->lastError();
  (void)r;
}
