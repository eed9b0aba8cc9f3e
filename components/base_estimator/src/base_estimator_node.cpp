#include "ironflight/base_estimator_node/base_estimator_node.hpp"

#include <ironflight_msgs/msg/EstimatorHealthPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <sensor_msgs/msg/ImuPubSubTypes.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "ironflight/estimation/base_pose_ukf.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/input_checks.hpp"
#include "ironflight/framework/msg_conversions.hpp"

namespace ironflight::base_estimator_node {

using namespace framework;
namespace msg = ironflight_msgs::msg;
namespace est = ironflight::estimation;

namespace {

// Declares once; a second configure (after cleanup) reads the declared value.
template <class T>
T param(Parameters& p, const std::string& name, const T& def, const std::string& description,
        std::optional<ParameterRange> range = std::nullopt) {
  if (p.has(name)) return p.get<T>(name);
  return p.declare<T>(name, def, description, range);
}

std::vector<double> toVector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
std::vector<double> toVector(const Eigen::Quaterniond& q) { return {q.x(), q.y(), q.z(), q.w()}; }

Eigen::Vector3d vector3(const std::string& name, const std::vector<double>& v) {
  if (v.size() != 3) throw std::invalid_argument("parameter '" + name + "': expected 3 values [x, y, z]");
  return {v[0], v[1], v[2]};
}
Eigen::Quaterniond quaternion(const std::string& name, const std::vector<double>& v) {
  if (v.size() != 4) throw std::invalid_argument("parameter '" + name + "': expected 4 values [x, y, z, w]");
  const Eigen::Quaterniond q(v[3], v[0], v[1], v[2]);
  if (!std::isfinite(q.norm()) || std::abs(q.norm() - 1.0) > 1e-3)
    throw std::invalid_argument("parameter '" + name + "': quaternion is not unit (norm " + std::to_string(q.norm()) +
                                ")");
  return q.normalized();
}

std::uint8_t healthStatus(const est::BasePoseEstimate& e) {
  if (!e.initialized) return msg::EstimatorHealth_Constants::STATUS_INITIALIZING;
  switch (e.health) {
    case est::EstimatorHealth::Ok: return msg::EstimatorHealth_Constants::STATUS_OK;
    case est::EstimatorHealth::Degraded: return msg::EstimatorHealth_Constants::STATUS_DEGRADED;
    default: return msg::EstimatorHealth_Constants::STATUS_FAILED;
  }
}

class BasePoseEstimatorNode : public LifecycleNode {
 public:
  using LifecycleNode::LifecycleNode;

 protected:
  CallbackResult on_configure(LifecycleStateId) override {
    try {
      auto& ps = parameters();
      const est::BasePoseUkfParameters d;  // the library's defaults
      est::BasePoseUkfParameters p = d;
      const double rate =
          param<double>(ps, "rate_hz", 200.0, "output rate [Hz], node clock", ParameterRange{1.0, 1000.0});
      world_frame_ = param<std::string>(ps, "world_frame", "world", "frame_id of the output");
      base_frame_ = param<std::string>(ps, "base_frame", "root_link", "child_frame_id of the output");
      p.imu_in_base.position =
          vector3("imu_in_base.position",
                  param(ps, "imu_in_base.position", toVector(d.imu_in_base.position), "IMU origin in base [m]"));
      p.imu_in_base.orientation = quaternion(
          "imu_in_base.orientation",
          param(ps, "imu_in_base.orientation", toVector(d.imu_in_base.orientation), "IMU->base quaternion [x,y,z,w]"));
      p.camera_in_base.position = vector3(
          "camera_in_base.position",
          param(ps, "camera_in_base.position", toVector(d.camera_in_base.position), "camera origin in base [m]"));
      p.camera_in_base.orientation = quaternion(
          "camera_in_base.orientation", param(ps, "camera_in_base.orientation", toVector(d.camera_in_base.orientation),
                                              "camera->base quaternion [x,y,z,w]"));
      p.gravity_world = vector3("gravity_world", param(ps, "gravity_world", toVector(d.gravity_world), "[m/s^2]"));
      auto num = [&](const char* name, double& field, const char* what) {
        field = param<double>(ps, name, field, what);
      };
      num("gyro_noise_density", p.gyro_noise_density, "[rad/s/sqrt(Hz)]");
      num("accel_noise_density", p.accel_noise_density, "[m/s^2/sqrt(Hz)]");
      num("gyro_bias_random_walk", p.gyro_bias_random_walk, "[rad/s^2/sqrt(Hz)]");
      num("accel_bias_random_walk", p.accel_bias_random_walk, "[m/s^3/sqrt(Hz)]");
      num("nominal_imu_rate_hz", p.nominal_imu_rate_hz, "[Hz]");
      num("max_angular_rate", p.max_angular_rate, "[rad/s] per axis; beyond: the IMU sample is rejected");
      num("max_specific_force", p.max_specific_force, "[m/s^2] per axis; beyond: the IMU sample is rejected");
      p.imu_stuck_after = param<int>(ps, "imu_stuck_after", p.imu_stuck_after,
                                     "bit-identical IMU samples in a row -> rejected as stuck; 0 disables");
      p.compensate_imu_lever_arm = param<bool>(ps, "compensate_imu_lever_arm", p.compensate_imu_lever_arm, "");
      num("camera_position_std", p.camera_position_std, "[m]");
      num("camera_orientation_std", p.camera_orientation_std, "[rad]");
      num("camera_linear_velocity_std", p.camera_linear_velocity_std, "[m/s]");
      num("camera_angular_velocity_std", p.camera_angular_velocity_std, "[rad/s]");
      p.use_camera_twist = param<bool>(ps, "use_camera_twist", p.use_camera_twist, "fuse the camera twist");
      num("camera_pose_twist_gate_nis", p.camera_pose_twist_gate_nis, "chi-square gate (12 dof)");
      num("camera_pose_gate_nis", p.camera_pose_gate_nis, "chi-square gate (6 dof)");
      p.reset_after_consecutive_rejections =
          param<int>(ps, "reset_after_consecutive_rejections", p.reset_after_consecutive_rejections, "0 disables");
      p.inconsistent_after_resets =
          param<int>(ps, "inconsistent_after_resets", p.inconsistent_after_resets,
                     "re-initialisations from the camera within inconsistent_reset_window -> failed; 0 disables");
      num("inconsistent_reset_window", p.inconsistent_reset_window, "[s]");
      num("camera_workspace_bound", p.camera_workspace_bound,
          "[m] largest plausible |x|, |y|, |z| of the camera; beyond: the sample is refused");
      num("camera_max_speed", p.camera_max_speed, "[m/s] per axis; beyond: the camera sample is refused");
      p.camera_stuck_after = param<int>(ps, "camera_stuck_after", p.camera_stuck_after,
                                        "bit-identical camera poses in a row -> rejected as stuck; 0 disables");
      num("ahrs_tilt_std", p.ahrs_tilt_std, "[rad], 0 disables AHRS tilt aiding");
      num("fusion_delay", p.fusion_delay, "[s] >= largest camera latency");
      p.compensate_latency = param<bool>(ps, "compensate_latency", p.compensate_latency, "");
      num("imu_timeout", p.imu_timeout, "[s]");
      num("camera_timeout", p.camera_timeout, "[s]");
      num("max_position_std", p.max_position_std, "[m]");
      num("max_orientation_std", p.max_orientation_std, "[rad]");
      est::validate(p);
      ukf_params_ = p;
      ukf_.initialize(ukf_params_);
      period_ = std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(1e9 / rate)));
    } catch (const std::exception& e) {
      setError(e.what());
      IRONFLIGHT_ERROR(*this) << "configure failed: " << e.what();
      return CallbackResult::Failure;
    }
    const auto reliable = QosProfile{}.reliable().keepLast(10);
    odom_pub_ = createPublisher<nav_msgs::msg::OdometryPubSubType>("/estimation/base", reliable);
    health_pub_ = createPublisher<msg::EstimatorHealthPubSubType>("/estimation/base/health", reliable);
    // The subscriptions and timers are kept by the node, which releases them with the configuration.
    createSubscription<sensor_msgs::msg::ImuPubSubType>("/imu", QosProfile{}.reliable().keepLast(100),
                                                        [this](const sensor_msgs::msg::Imu& m) { onImu(m); });
    createSubscription<nav_msgs::msg::OdometryPubSubType>("/camera/odom", QosProfile{}.reliable().keepLast(100),
                                                          [this](const nav_msgs::msg::Odometry& m) { onCamera(m); });
    createTimer(period_, [this] { step(); });
    createTimer(std::chrono::milliseconds(100), [this] { publishHealth(); });
    return CallbackResult::Success;
  }
  CallbackResult on_activate(LifecycleStateId) override {
    std::lock_guard<std::mutex> lock(mutex_);
    ukf_.initialize(ukf_params_);  // a fresh start: the inactive gap would read as an IMU timeout
    imu_pending_.clear();
    camera_pending_.clear();
    return CallbackResult::Success;
  }

 private:
  void onImu(const sensor_msgs::msg::Imu& m) {
    est::ImuSample s;
    s.stamp = toSeconds(m.header().stamp());
    const Eigen::Quaterniond q = toEigen(m.orientation());
    // covariance[0] == -1 means "no orientation" (sensor_msgs/Imu); keep identity then.
    if (m.orientation_covariance()[0] != -1.0 && std::abs(q.norm() - 1.0) < 0.1) s.orientation_ahrs = q.normalized();
    else if (!std::isfinite(q.norm())) s.orientation_ahrs = q;  // let the library reject a NaN sample
    s.angular_velocity = toEigen(m.angular_velocity());
    s.linear_acceleration = toEigen(m.linear_acceleration());
    std::lock_guard<std::mutex> lock(mutex_);
    imu_stamps_.check(s.stamp, clock().nowSeconds());  // out of order or far ahead: refused
    if (imu_pending_.size() < 4096) imu_pending_.push_back(s);
  }
  void onCamera(const nav_msgs::msg::Odometry& m) {
    est::CameraSample s;
    s.stamp = toSeconds(m.header().stamp());
    s.position_world = toEigen(m.pose().pose().position());
    const Eigen::Quaterniond q = toEigen(m.pose().pose().orientation());
    s.orientation_world = std::isfinite(q.norm()) && q.norm() > 0.5 ? q.normalized() : q;
    // ROS convention: the twist is in child_frame_id (the camera frame); the library wants world axes.
    const Eigen::Matrix3d R = s.orientation_world.toRotationMatrix();
    s.linear_velocity_world = R * toEigen(m.twist().twist().linear());
    s.angular_velocity_world = R * toEigen(m.twist().twist().angular());
    std::lock_guard<std::mutex> lock(mutex_);
    camera_stamps_.check(s.stamp, clock().nowSeconds());
    if (camera_pending_.size() < 1024) camera_pending_.push_back(s);
  }

  void step() {
    const bool active = currentState().id == LifecycleStateId::Active;
    const double now = clock().nowSeconds();
    nav_msgs::msg::Odometry out;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!active) {
        imu_pending_.clear();
        camera_pending_.clear();
        return;
      }
      // Feed in stamp order (stable: equal stamps keep their arrival order).
      auto by_stamp = [](const auto& a, const auto& b) { return a.stamp < b.stamp; };
      std::stable_sort(imu_pending_.begin(), imu_pending_.end(), by_stamp);
      std::stable_sort(camera_pending_.begin(), camera_pending_.end(), by_stamp);
      try {
        for (const auto& s : imu_pending_) ukf_.setImu(s);
        for (const auto& s : camera_pending_) ukf_.setCamera(s);
        ukf_.advance(now);
      } catch (const std::exception& e) {
        IRONFLIGHT_WARN(*this) << "t=" << now << ": " << e.what();
      }
      imu_pending_.clear();
      camera_pending_.clear();
      const auto& e = ukf_.getOutput();
      if (!e.initialized) return;
      out.header().stamp(toTimeMsg(clock().nowNs()));
      out.header().frame_id(world_frame_);
      out.child_frame_id(base_frame_);
      out.pose().pose().position(toPointMsg(e.position_world));
      out.pose().pose().orientation(toQuaternionMsg(e.orientation_world));
      out.twist().twist().linear(toVector3Msg(e.linear_velocity_base));
      out.twist().twist().angular(toVector3Msg(e.angular_velocity_base));
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) {
          out.pose().covariance()[static_cast<std::size_t>(6 * r + c)] = e.pose_covariance(r, c);
          out.twist().covariance()[static_cast<std::size_t>(6 * r + c)] = e.twist_covariance(r, c);
        }
    }
    odom_pub_->publish(out);
  }

  void publishHealth() {
    if (currentState().id != LifecycleStateId::Active) return;
    msg::EstimatorHealth h;
    h.header().stamp(toTimeMsg(clock().nowNs()));
    h.estimator("base");
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto& e = ukf_.getOutput();
      h.status(healthStatus(e));
      const auto& c = e.counters;
      h.message((e.reason.empty() ? std::string(est::toString(e.health)) : e.reason) + " (imu " +
                std::to_string(c.imu_samples) + ", imu rejected " +
                std::to_string(c.imu_rejected_non_finite + c.imu_rejected_out_of_order + c.imu_rejected_out_of_range +
                               c.imu_rejected_stuck) +
                ", camera accepted " + std::to_string(c.camera_accepted) + ", gated " + std::to_string(c.camera_gated) +
                ", too late " + std::to_string(c.camera_too_late) + ", non-finite " +
                std::to_string(c.camera_rejected_non_finite) + ", implausible " +
                std::to_string(c.camera_rejected_implausible) + ", stuck " + std::to_string(c.camera_rejected_stuck) +
                ")");
    }
    health_pub_->publish(h);
  }

  std::string world_frame_, base_frame_;
  std::chrono::nanoseconds period_{5000000};
  est::BasePoseUkfParameters ukf_params_;
  std::mutex mutex_;
  StampGate imu_stamps_, camera_stamps_;
  est::BasePoseUkf ukf_;
  std::vector<est::ImuSample> imu_pending_;
  std::vector<est::CameraSample> camera_pending_;
  std::shared_ptr<Publisher<nav_msgs::msg::OdometryPubSubType>> odom_pub_;
  std::shared_ptr<Publisher<msg::EstimatorHealthPubSubType>> health_pub_;
};

}  // namespace

void registerComponents() {
  ComponentRegistry::instance().add<BasePoseEstimatorNode>(
      "ironflight/BasePoseEstimator",
      "base pose/twist UKF from /imu and the delayed /camera/odom -> /estimation/base (+ health)");
}

}  // namespace ironflight::base_estimator_node
