#include "ironflight/estimation/base_pose_ukf.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ironflight::estimation {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

const char* toString(EstimatorHealth h) {
  switch (h) {
    case EstimatorHealth::Ok: return "ok";
    case EstimatorHealth::Degraded: return "degraded";
    case EstimatorHealth::Failed: return "failed";
  }
  return "unknown";
}

// ---------------------------------------------------------------- state space

BasePoseState BasePoseSpace::plus(const Point& x, const Tangent& d) {
  Point y;
  y.position = x.position + d.segment<3>(0);
  y.orientation = (x.orientation * so3::exp(d.segment<3>(3))).normalized();
  y.velocity = x.velocity + d.segment<3>(6);
  y.gyro_bias = x.gyro_bias + d.segment<3>(9);
  y.accel_bias = x.accel_bias + d.segment<3>(12);
  return y;
}

BasePoseSpace::Tangent BasePoseSpace::minus(const Point& y, const Point& x) {
  Tangent d;
  d.segment<3>(0) = y.position - x.position;
  d.segment<3>(3) = so3::log(x.orientation.conjugate() * y.orientation);
  d.segment<3>(6) = y.velocity - x.velocity;
  d.segment<3>(9) = y.gyro_bias - x.gyro_bias;
  d.segment<3>(12) = y.accel_bias - x.accel_bias;
  return d;
}

bool BasePoseSpace::isFinite(const Point& x) {
  return x.position.allFinite() && x.orientation.coeffs().allFinite() && x.velocity.allFinite() &&
         x.gyro_bias.allFinite() && x.accel_bias.allFinite();
}

namespace {

// Camera measurement: camera pose in world and (optionally) its twist.
struct CameraPrediction {
  Vector3d position;
  Quaterniond orientation;
  Vector3d linear_velocity;
  Vector3d angular_velocity;
};
template <bool kWithTwist>
struct CameraSpace {
  static constexpr int kDim = kWithTwist ? 12 : 6;
  static constexpr bool kIsLinear = false;
  using Point = CameraPrediction;
  using Tangent = Eigen::Matrix<double, kDim, 1>;
  static Point plus(const Point& x, const Tangent& d) {
    Point y = x;
    y.position += d.template segment<3>(0);
    y.orientation = (x.orientation * so3::exp(d.template segment<3>(3))).normalized();
    if constexpr (kWithTwist) {
      y.linear_velocity += d.template segment<3>(6);
      y.angular_velocity += d.template segment<3>(9);
    }
    return y;
  }
  static Tangent minus(const Point& a, const Point& b) {
    Tangent d;
    d.template segment<3>(0) = a.position - b.position;
    d.template segment<3>(3) = so3::log(b.orientation.conjugate() * a.orientation);
    if constexpr (kWithTwist) {
      d.template segment<3>(6) = a.linear_velocity - b.linear_velocity;
      d.template segment<3>(9) = a.angular_velocity - b.angular_velocity;
    }
    return d;
  }
  static bool isFinite(const Point& x) {
    return x.position.allFinite() && x.orientation.coeffs().allFinite() && x.linear_velocity.allFinite() &&
           x.angular_velocity.allFinite();
  }
};

bool finite(const Quaterniond& q) { return q.coeffs().allFinite() && q.norm() > 0.5; }

bool cameraSampleFinite(const CameraSample& c) {
  return std::isfinite(c.stamp) && c.position_world.allFinite() && finite(c.orientation_world) &&
         c.linear_velocity_world.allFinite() && c.angular_velocity_world.allFinite();
}

}  // namespace

// ------------------------------------------------------------------ parameters

void validate(const BasePoseUkfParameters& p) {
  auto fail = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument("base pose UKF parameters: " + field + " " + why);
  };
  auto positive = [&](double v, const char* field) {
    if (!(std::isfinite(v) && v > 0.0)) fail(field, "must be finite and > 0");
  };
  auto nonNegative = [&](double v, const char* field) {
    if (!(std::isfinite(v) && v >= 0.0)) fail(field, "must be finite and >= 0");
  };
  auto pose = [&](const Pose& x, const char* field) {
    if (!x.position.allFinite() || !x.orientation.coeffs().allFinite() || std::abs(x.orientation.norm() - 1.0) > 1e-6)
      fail(field, "must be finite with a unit quaternion");
  };
  pose(p.imu_in_base, "imu_in_base");
  pose(p.camera_in_base, "camera_in_base");
  if (!p.gravity_world.allFinite()) fail("gravity_world", "must be finite");
  positive(p.gyro_noise_density, "gyro_noise_density");
  positive(p.accel_noise_density, "accel_noise_density");
  nonNegative(p.gyro_bias_random_walk, "gyro_bias_random_walk");
  nonNegative(p.accel_bias_random_walk, "accel_bias_random_walk");
  positive(p.nominal_imu_rate_hz, "nominal_imu_rate_hz");
  positive(p.max_angular_rate, "max_angular_rate");
  positive(p.max_specific_force, "max_specific_force");
  positive(p.angular_acceleration_time_constant, "angular_acceleration_time_constant");
  positive(p.camera_position_std, "camera_position_std");
  positive(p.camera_orientation_std, "camera_orientation_std");
  positive(p.camera_linear_velocity_std, "camera_linear_velocity_std");
  positive(p.camera_angular_velocity_std, "camera_angular_velocity_std");
  positive(p.camera_pose_twist_gate_nis, "camera_pose_twist_gate_nis");
  positive(p.camera_pose_gate_nis, "camera_pose_gate_nis");
  if (p.reset_after_consecutive_rejections < 0) fail("reset_after_consecutive_rejections", "must be >= 0");
  if (p.inconsistent_after_resets < 0) fail("inconsistent_after_resets", "must be >= 0");
  positive(p.inconsistent_reset_window, "inconsistent_reset_window");
  positive(p.camera_workspace_bound, "camera_workspace_bound");
  positive(p.camera_max_speed, "camera_max_speed");
  if (p.camera_stuck_after < 0) fail("camera_stuck_after", "must be >= 0");
  if (p.imu_stuck_after < 0) fail("imu_stuck_after", "must be >= 0");
  nonNegative(p.ahrs_tilt_std, "ahrs_tilt_std");
  if (p.ahrs_tilt_every_n_samples < 1) fail("ahrs_tilt_every_n_samples", "must be >= 1");
  positive(p.ahrs_tilt_gate_nis, "ahrs_tilt_gate_nis");
  positive(p.initial_position_std, "initial_position_std");
  positive(p.initial_orientation_std, "initial_orientation_std");
  positive(p.initial_velocity_std, "initial_velocity_std");
  positive(p.initial_gyro_bias_std, "initial_gyro_bias_std");
  positive(p.initial_accel_bias_std, "initial_accel_bias_std");
  nonNegative(p.fusion_delay, "fusion_delay");
  if (p.fusion_delay > 1.0) fail("fusion_delay", "must be <= 1 s");
  if (p.imu_buffer_capacity < 4) fail("imu_buffer_capacity", "must be >= 4");
  if (p.compensate_latency && static_cast<double>(p.imu_buffer_capacity) < 2.0 * p.fusion_delay * p.nominal_imu_rate_hz)
    fail("imu_buffer_capacity", "must hold at least twice fusion_delay * nominal_imu_rate_hz samples");
  if (p.camera_queue_capacity < 1) fail("camera_queue_capacity", "must be >= 1");
  positive(p.max_prediction_step, "max_prediction_step");
  positive(p.imu_timeout, "imu_timeout");
  positive(p.camera_timeout, "camera_timeout");
  positive(p.max_position_std, "max_position_std");
  positive(p.max_orientation_std, "max_orientation_std");
  validate(p.ukf, BasePoseSpace::kDim);
}

// ------------------------------------------------------------------ kinematics

BasePoseState BasePoseUkf::propagate(const BasePoseUkfParameters& p, const BasePoseState& x, const ImuInput& u,
                                     double dt) {
  const Matrix3d R_bi = p.imu_in_base.orientation.toRotationMatrix();
  const Vector3d omega = R_bi * (u.angular_velocity - x.gyro_bias);
  Vector3d specific_force = R_bi * (u.linear_acceleration - x.accel_bias);
  if (p.compensate_imu_lever_arm) {
    // The IMU sits at r in the base: f_imu = f_base + domega x r + omega x (omega x r).
    const Vector3d& r = p.imu_in_base.position;
    const Vector3d domega = R_bi * u.angular_acceleration;
    specific_force -= domega.cross(r) + omega.cross(omega.cross(r));
  }
  BasePoseState y = x;
  const Quaterniond half_step = so3::exp(0.5 * dt * omega);
  const Quaterniond q_mid = x.orientation * half_step;
  const Vector3d a = q_mid * specific_force + p.gravity_world;
  y.position = x.position + dt * x.velocity + 0.5 * dt * dt * a;
  y.velocity = x.velocity + dt * a;
  y.orientation = (q_mid * half_step).normalized();
  return y;
}

BasePoseUkf::Filter::Covariance BasePoseUkf::processNoise(double dt) const {
  const auto& p = parameters_;
  Filter::Covariance Q = Filter::Covariance::Zero();
  const double qa = p.accel_noise_density * p.accel_noise_density;
  const double qg = p.gyro_noise_density * p.gyro_noise_density;
  const Matrix3d I = Matrix3d::Identity();
  Q.block<3, 3>(0, 0) = qa * dt * dt * dt / 3.0 * I;
  Q.block<3, 3>(0, 6) = Q.block<3, 3>(6, 0) = qa * dt * dt / 2.0 * I;
  Q.block<3, 3>(6, 6) = qa * dt * I;
  Q.block<3, 3>(3, 3) = qg * dt * I;
  Q.block<3, 3>(9, 9) = p.gyro_bias_random_walk * p.gyro_bias_random_walk * dt * I;
  Q.block<3, 3>(12, 12) = p.accel_bias_random_walk * p.accel_bias_random_walk * dt * I;
  return Q;
}

// ------------------------------------------------------------------- interface

void BasePoseUkf::initialize(const BasePoseUkfParameters& parameters) {
  validate(parameters);
  parameters_ = parameters;
  configured_ = true;
  ukf_ = Filter();
  imu_.clear();
  camera_queue_.clear();
  have_imu_ = false;
  last_imu_stamp_ = last_camera_accepted_ = last_camera_processed_stamp_ = -1e300;
  consecutive_camera_rejections_ = 0;
  camera_reset_stamps_.clear();
  camera_repeats_ = {};
  imu_repeats_ = {};
  imu_stuck_ = false;
  last_camera_refusal_ = CameraRefusal::None;
  last_camera_refusal_stamp_ = -1e300;
  fused_imu_samples_ = 0;
  filter_time_ = 0.0;
  output_ = BasePoseEstimate();
}

void BasePoseUkf::setInitialState(double stamp, const BasePoseState& state) {
  if (!configured_) throw std::logic_error("base pose UKF: setInitialState before initialize");
  if (!BasePoseSpace::isFinite(state) || !std::isfinite(stamp))
    throw std::invalid_argument("base pose UKF: initial state is not finite");
  const auto& p = parameters_;
  Eigen::Matrix<double, 15, 1> sd;
  sd << Vector3d::Constant(p.initial_position_std), Vector3d::Constant(p.initial_orientation_std),
      Vector3d::Constant(p.initial_velocity_std), Vector3d::Constant(p.initial_gyro_bias_std),
      Vector3d::Constant(p.initial_accel_bias_std);
  BasePoseState x = state;
  x.orientation.normalize();
  ukf_.initialize(p.ukf, x, sd.cwiseAbs2().asDiagonal());
  filter_time_ = stamp;
  last_camera_accepted_ = stamp;
}

void BasePoseUkf::setImu(const ImuSample& s) {
  if (!configured_) throw std::logic_error("base pose UKF: setImu before initialize");
  if (!std::isfinite(s.stamp) || !s.angular_velocity.allFinite() || !s.linear_acceleration.allFinite()) {
    ++output_.counters.imu_rejected_non_finite;
    return;
  }
  if (s.angular_velocity.cwiseAbs().maxCoeff() > parameters_.max_angular_rate ||
      s.linear_acceleration.cwiseAbs().maxCoeff() > parameters_.max_specific_force) {
    ++output_.counters.imu_rejected_out_of_range;
    return;
  }
  // Frozen IMU: the same gyro and accelerometer bits again, with a new stamp.
  const int repeats = imu_repeats_.add(s, [](const ImuSample& a, const ImuSample& b) {
    return a.angular_velocity == b.angular_velocity && a.linear_acceleration == b.linear_acceleration;
  });
  imu_stuck_ = parameters_.imu_stuck_after > 0 && repeats >= parameters_.imu_stuck_after;
  if (imu_stuck_) {
    ++output_.counters.imu_rejected_stuck;
    return;
  }
  if (have_imu_ && s.stamp <= last_imu_stamp_) {
    ++output_.counters.imu_rejected_out_of_order;
    return;
  }
  BufferedImu b;
  b.sample = s;
  if (!finite(s.orientation_ahrs)) b.sample.orientation_ahrs = Quaterniond(NAN, NAN, NAN, NAN);
  if (have_imu_ && !imu_.empty()) {
    // Low-passed finite difference of the gyro (biases cancel in the difference).
    const BufferedImu& last = imu_.back();
    const double dt = s.stamp - last.sample.stamp;
    const Vector3d raw = (s.angular_velocity - last.sample.angular_velocity) / dt;
    const double k = dt / (parameters_.angular_acceleration_time_constant + dt);
    b.angular_acceleration = last.angular_acceleration + k * (raw - last.angular_acceleration);
  }
  if (imu_.size() >= parameters_.imu_buffer_capacity) {
    imu_.pop_front();
    ++output_.counters.imu_dropped_buffer_full;
  }
  imu_.push_back(b);
  have_imu_ = true;
  last_imu_stamp_ = s.stamp;
  ++output_.counters.imu_samples;
}

void BasePoseUkf::setCamera(const CameraSample& c) {
  if (!configured_) throw std::logic_error("base pose UKF: setCamera before initialize");
  if (!cameraSampleFinite(c)) {
    ++output_.counters.camera_rejected_non_finite;
    return;
  }
  const auto& p = parameters_;
  // Implausible (garbage such as 1e9): refused outright, so it can neither be
  // fused nor, gated 40 times, re-initialise the filter at a garbage pose.
  if (c.position_world.cwiseAbs().maxCoeff() > p.camera_workspace_bound ||
      c.linear_velocity_world.cwiseAbs().maxCoeff() > p.camera_max_speed ||
      c.angular_velocity_world.cwiseAbs().maxCoeff() > p.max_angular_rate ||
      std::abs(c.orientation_world.norm() - 1.0) > 0.01) {
    ++output_.counters.camera_rejected_implausible;
    last_camera_refusal_ = CameraRefusal::Implausible;
    last_camera_refusal_stamp_ = c.stamp;
    return;
  }
  // Frozen camera: the same pose bits again, with a new stamp.
  const int repeats = camera_repeats_.add(c, [](const CameraSample& a, const CameraSample& b) {
    return a.position_world == b.position_world && a.orientation_world.coeffs() == b.orientation_world.coeffs();
  });
  if (p.camera_stuck_after > 0 && repeats >= p.camera_stuck_after) {
    ++output_.counters.camera_rejected_stuck;
    last_camera_refusal_ = CameraRefusal::Stuck;
    last_camera_refusal_stamp_ = c.stamp;
    return;
  }
  if (camera_queue_.size() >= parameters_.camera_queue_capacity) {
    camera_queue_.erase(camera_queue_.begin());
    ++output_.counters.camera_dropped_queue_full;
  }
  CameraSample sample = c;
  sample.orientation_world.normalize();
  auto it = std::upper_bound(camera_queue_.begin(), camera_queue_.end(), sample.stamp,
                             [](double t, const CameraSample& x) { return t < x.stamp; });
  camera_queue_.insert(it, sample);
}

BasePoseUkf::ImuInput BasePoseUkf::imuAt(double t) const {
  ImuInput u;
  if (imu_.empty()) return u;
  auto fill = [&u](const BufferedImu& b) {
    u.angular_velocity = b.sample.angular_velocity;
    u.linear_acceleration = b.sample.linear_acceleration;
    u.angular_acceleration = b.angular_acceleration;
  };
  if (t <= imu_.front().sample.stamp) {
    fill(imu_.front());
    return u;
  }
  if (t >= imu_.back().sample.stamp) {
    fill(imu_.back());
    return u;
  }
  auto it =
      std::lower_bound(imu_.begin(), imu_.end(), t, [](const BufferedImu& b, double x) { return b.sample.stamp < x; });
  const BufferedImu& b1 = *it;
  const BufferedImu& b0 = *(it - 1);
  const double span = b1.sample.stamp - b0.sample.stamp;
  const double w = span > 0.0 ? (t - b0.sample.stamp) / span : 1.0;
  u.angular_velocity = (1.0 - w) * b0.sample.angular_velocity + w * b1.sample.angular_velocity;
  u.linear_acceleration = (1.0 - w) * b0.sample.linear_acceleration + w * b1.sample.linear_acceleration;
  u.angular_acceleration = (1.0 - w) * b0.angular_acceleration + w * b1.angular_acceleration;
  return u;
}

void BasePoseUkf::predictFilterTo(double t) {
  while (t - filter_time_ > 1e-9) {
    const double t1 = std::min(t, filter_time_ + parameters_.max_prediction_step);
    const double dt = t1 - filter_time_;
    // Trapezoidal input over the interval (both ends interpolated from the buffer).
    const ImuInput u0 = imuAt(filter_time_), u1 = imuAt(t1);
    ImuInput u;
    u.angular_velocity = 0.5 * (u0.angular_velocity + u1.angular_velocity);
    u.linear_acceleration = 0.5 * (u0.linear_acceleration + u1.linear_acceleration);
    u.angular_acceleration = 0.5 * (u0.angular_acceleration + u1.angular_acceleration);
    const auto& p = parameters_;
    ukf_.predict([&](const BasePoseState& x) { return propagate(p, x, u, dt); }, processNoise(dt));
    filter_time_ = t1;
  }
  filter_time_ = std::max(filter_time_, t);
}

bool BasePoseUkf::initializeFromCamera(const CameraSample& c, const Filter::Covariance* keep) {
  const auto& p = parameters_;
  BasePoseState x;
  x.orientation = (c.orientation_world * p.camera_in_base.orientation.conjugate()).normalized();
  x.position = c.position_world - x.orientation * p.camera_in_base.position;
  const Vector3d omega_base = x.orientation.conjugate() * c.angular_velocity_world;
  x.velocity = p.use_camera_twist
                   ? Vector3d(c.linear_velocity_world - x.orientation * omega_base.cross(p.camera_in_base.position))
                   : Vector3d::Zero();
  Eigen::Matrix<double, 15, 1> sd;
  sd << Vector3d::Constant(p.initial_position_std), Vector3d::Constant(p.initial_orientation_std),
      Vector3d::Constant(p.initial_velocity_std), Vector3d::Constant(p.initial_gyro_bias_std),
      Vector3d::Constant(p.initial_accel_bias_std);
  Filter::Covariance P = sd.cwiseAbs2().asDiagonal();
  if (keep != nullptr && ukf_.initialized()) {
    x.gyro_bias = ukf_.state().gyro_bias;
    x.accel_bias = ukf_.state().accel_bias;
    P.block<6, 6>(9, 9) = keep->block<6, 6>(9, 9);
    ukf_.setState(x, P);
  } else {
    ukf_.initialize(p.ukf, x, P);
  }
  filter_time_ = c.stamp;
  last_camera_accepted_ = c.stamp;
  consecutive_camera_rejections_ = 0;
  return true;
}

bool BasePoseUkf::cameraLostAt(double t) const { return t - last_camera_accepted_ > parameters_.camera_timeout; }

bool BasePoseUkf::imuCameraInconsistent() {
  const auto& p = parameters_;
  while (!camera_reset_stamps_.empty() && camera_reset_stamps_.front() < filter_time_ - p.inconsistent_reset_window)
    camera_reset_stamps_.pop_front();
  return p.inconsistent_after_resets > 0 &&
         static_cast<int>(camera_reset_stamps_.size()) >= p.inconsistent_after_resets;
}

void BasePoseUkf::fuseCamera(const CameraSample& c) {
  const auto& p = parameters_;
  last_camera_processed_stamp_ = c.stamp;
  const Matrix3d R_bi = p.imu_in_base.orientation.toRotationMatrix();
  const Vector3d gyro = imuAt(c.stamp).angular_velocity;
  const Vector3d r_c = p.camera_in_base.position;
  const Quaterniond q_bc = p.camera_in_base.orientation;
  auto predict = [&](const BasePoseState& x) {
    CameraPrediction z;
    z.position = x.position + x.orientation * r_c;
    z.orientation = (x.orientation * q_bc).normalized();
    const Vector3d omega = R_bi * (gyro - x.gyro_bias);
    z.linear_velocity = x.velocity + x.orientation * omega.cross(r_c);
    z.angular_velocity = x.orientation * omega;
    return z;
  };
  CameraPrediction z;
  z.position = c.position_world;
  z.orientation = c.orientation_world;
  z.linear_velocity = c.linear_velocity_world;
  z.angular_velocity = c.angular_velocity_world;
  bool accepted;
  double nis;
  const double gyro_sample_var = p.gyro_noise_density * p.gyro_noise_density * p.nominal_imu_rate_hz;
  if (p.use_camera_twist) {
    Eigen::Matrix<double, 12, 1> sd2;
    sd2 << Vector3d::Constant(p.camera_position_std * p.camera_position_std),
        Vector3d::Constant(p.camera_orientation_std * p.camera_orientation_std),
        Vector3d::Constant(p.camera_linear_velocity_std * p.camera_linear_velocity_std),
        Vector3d::Constant(p.camera_angular_velocity_std * p.camera_angular_velocity_std + gyro_sample_var);
    const auto r = ukf_.update<CameraSpace<true>>(predict, z, Eigen::Matrix<double, 12, 12>(sd2.asDiagonal()),
                                                  p.camera_pose_twist_gate_nis);
    accepted = r.accepted();
    nis = r.nis;
  } else {
    Eigen::Matrix<double, 6, 1> sd2;
    sd2 << Vector3d::Constant(p.camera_position_std * p.camera_position_std),
        Vector3d::Constant(p.camera_orientation_std * p.camera_orientation_std);
    const auto r = ukf_.update<CameraSpace<false>>(predict, z, Eigen::Matrix<double, 6, 6>(sd2.asDiagonal()),
                                                   p.camera_pose_gate_nis);
    accepted = r.accepted();
    nis = r.nis;
  }
  output_.last_camera_nis = nis;
  if (accepted) {
    ++output_.counters.camera_accepted;
    last_camera_accepted_ = c.stamp;
    consecutive_camera_rejections_ = 0;
    return;
  }
  ++output_.counters.camera_gated;
  last_camera_refusal_ = CameraRefusal::Gated;
  last_camera_refusal_stamp_ = c.stamp;
  ++consecutive_camera_rejections_;
  if (p.reset_after_consecutive_rejections > 0 &&
      consecutive_camera_rejections_ >= p.reset_after_consecutive_rejections) {
    // The camera keeps disagreeing with a confident filter: trust the camera.
    const Filter::Covariance P = ukf_.covariance();
    initializeFromCamera(c, &P);
    ++output_.counters.resets_from_camera;
    camera_reset_stamps_.push_back(c.stamp);
  }
}

void BasePoseUkf::fuseAhrsTilt(const ImuSample& s) {
  const auto& p = parameters_;
  if (!finite(s.orientation_ahrs)) return;
  // Up direction in the base frame, from the AHRS (its yaw reference is irrelevant).
  const Quaterniond q_ab = s.orientation_ahrs * p.imu_in_base.orientation.conjugate();
  const Vector3d up = Vector3d::UnitZ();
  const Vector3d measured = q_ab.conjugate() * up;
  const Vector3d up_world = -p.gravity_world.normalized();
  const auto r = ukf_.update<EuclideanSpace<3>>(
      [&](const BasePoseState& x) { return Vector3d(x.orientation.conjugate() * up_world); }, measured,
      Matrix3d::Identity() * p.ahrs_tilt_std * p.ahrs_tilt_std, p.ahrs_tilt_gate_nis);
  if (r.accepted()) ++output_.counters.ahrs_tilt_updates;
}

void BasePoseUkf::advance(double now) {
  if (!configured_) throw std::logic_error("base pose UKF: advance before initialize");
  if (!std::isfinite(now)) throw std::invalid_argument("base pose UKF: advance time is not finite");
  const auto& p = parameters_;
  const double horizon = p.compensate_latency ? now - p.fusion_delay : now;
  if (!p.compensate_latency) {
    // Uncompensated: a camera sample counts as taken when it is processed.
    for (auto& c : camera_queue_) c.stamp = now;
  }
  if (!ukf_.initialized()) {
    // Start from the newest camera sample inside the fusion horizon.
    int chosen = -1;
    for (int i = 0; i < static_cast<int>(camera_queue_.size()); ++i)
      if (camera_queue_[i].stamp <= horizon) chosen = i;
    if (chosen >= 0 && have_imu_) {
      initializeFromCamera(camera_queue_[chosen], nullptr);
      camera_queue_.erase(camera_queue_.begin(), camera_queue_.begin() + chosen + 1);
    }
  }
  if (ukf_.initialized()) {
    const bool imu_stale = !have_imu_ || now - last_imu_stamp_ > p.imu_timeout;
    while (true) {
      // Next IMU sample after the filter time, inside the horizon.
      auto it = std::upper_bound(imu_.begin(), imu_.end(), filter_time_ + 1e-9,
                                 [](double t, const BufferedImu& b) { return t < b.sample.stamp; });
      const BufferedImu* next_imu = (it != imu_.end() && it->sample.stamp <= horizon) ? &*it : nullptr;
      if (!camera_queue_.empty()) {
        const CameraSample& c = camera_queue_.front();
        if (c.stamp < filter_time_ - 1e-9) {
          ++output_.counters.camera_too_late;
          last_camera_refusal_ = CameraRefusal::TooLate;
          last_camera_refusal_stamp_ = c.stamp;
          camera_queue_.erase(camera_queue_.begin());
          continue;
        }
        const bool imu_covers = last_imu_stamp_ >= c.stamp - 1e-9 || imu_stale;
        if (c.stamp <= horizon && imu_covers && (next_imu == nullptr || c.stamp <= next_imu->sample.stamp)) {
          const CameraSample sample = c;
          camera_queue_.erase(camera_queue_.begin());
          predictFilterTo(sample.stamp);
          fuseCamera(sample);
          continue;
        }
      }
      if (next_imu == nullptr) break;
      const ImuSample s = next_imu->sample;
      predictFilterTo(s.stamp);
      ++fused_imu_samples_;
      if (p.ahrs_tilt_std > 0.0 && fused_imu_samples_ % p.ahrs_tilt_every_n_samples == 0 &&
          (!p.ahrs_tilt_only_without_camera || cameraLostAt(filter_time_)))
        fuseAhrsTilt(s);
    }
    // Keep one sample at or before the filter time for interpolation.
    while (imu_.size() >= 2 && imu_[1].sample.stamp <= filter_time_) imu_.pop_front();
  }
  publish(now);
}

void BasePoseUkf::publish(double now) {
  const auto& p = parameters_;
  BasePoseEstimate& o = output_;
  o.time = now;
  o.fusion_time = filter_time_;
  o.initialized = ukf_.initialized();
  if (!o.initialized) {
    o.health = EstimatorHealth::Failed;
    o.reason = have_imu_ ? "not initialised: waiting for a camera sample" : "not initialised: no IMU";
    return;
  }
  // Output predictor: integrate the buffered IMU from the fusion time to now (mean only).
  BasePoseState x = ukf_.state();
  double t = filter_time_;
  for (const auto& b : imu_) {
    const double t1 = std::min(b.sample.stamp, now);
    if (t1 <= t + 1e-9) continue;
    const ImuInput u0 = imuAt(t), u1 = imuAt(t1);
    ImuInput u;
    u.angular_velocity = 0.5 * (u0.angular_velocity + u1.angular_velocity);
    u.linear_acceleration = 0.5 * (u0.linear_acceleration + u1.linear_acceleration);
    u.angular_acceleration = 0.5 * (u0.angular_acceleration + u1.angular_acceleration);
    x = propagate(p, x, u, t1 - t);
    t = t1;
    if (t >= now) break;
  }
  if (now > t + 1e-9 && have_imu_) {
    // Beyond the newest IMU sample: hold it (bounded by the IMU timeout check below).
    x = propagate(p, x, imuAt(now), now - t);
  }
  const Filter::Covariance P = ukf_.covariance() + processNoise(std::max(0.0, now - filter_time_));

  const Matrix3d R = x.orientation.toRotationMatrix();
  const Matrix3d R_bi = p.imu_in_base.orientation.toRotationMatrix();
  o.position_world = x.position;
  o.orientation_world = x.orientation;
  o.linear_velocity_world = x.velocity;
  o.linear_velocity_base = R.transpose() * x.velocity;
  o.angular_velocity_base =
      have_imu_ ? Vector3d(R_bi * (imu_.back().sample.angular_velocity - x.gyro_bias)) : Vector3d::Zero();
  o.gyro_bias = x.gyro_bias;
  o.accel_bias = x.accel_bias;
  // First-order maps from the tangent [dp, dtheta_body, dv, dbg, dba].
  Eigen::Matrix<double, 6, 15> Jpose = Eigen::Matrix<double, 6, 15>::Zero();
  Jpose.block<3, 3>(0, 0) = Matrix3d::Identity();
  Jpose.block<3, 3>(3, 3) = R;  // body-side rotation error -> world axes
  o.pose_covariance = Jpose * P * Jpose.transpose();
  Eigen::Matrix<double, 6, 15> Jtwist = Eigen::Matrix<double, 6, 15>::Zero();
  Jtwist.block<3, 3>(0, 6) = R.transpose();
  Jtwist.block<3, 3>(0, 3) = so3::hat(o.linear_velocity_base);
  Jtwist.block<3, 3>(3, 9) = -R_bi;
  o.twist_covariance = Jtwist * P * Jtwist.transpose();
  o.twist_covariance.block<3, 3>(3, 3) +=
      Matrix3d::Identity() * p.gyro_noise_density * p.gyro_noise_density * p.nominal_imu_rate_hz;

  // Health.
  const double position_std = std::sqrt(P.block<3, 3>(0, 0).diagonal().maxCoeff());
  const double orientation_std = std::sqrt(P.block<3, 3>(3, 3).diagonal().maxCoeff());
  std::ostringstream why;
  if (!have_imu_ || now - last_imu_stamp_ > p.imu_timeout) {
    o.health = EstimatorHealth::Failed;
    if (imu_stuck_) why << "IMU stuck (" << imu_repeats_.length << " bit-identical samples in a row, rejected): ";
    why << "no IMU sample for " << (have_imu_ ? now - last_imu_stamp_ : INFINITY) << " s";
  } else if (!BasePoseSpace::isFinite(x) || !P.allFinite()) {
    o.health = EstimatorHealth::Failed;
    why << "diverged: non-finite state or covariance";
  } else if (position_std > p.max_position_std || orientation_std > p.max_orientation_std) {
    o.health = EstimatorHealth::Failed;
    why << "diverged: position std " << position_std << " m, orientation std " << orientation_std << " rad";
  } else if (imuCameraInconsistent()) {
    o.health = EstimatorHealth::Failed;
    why << "IMU and camera inconsistent: " << camera_reset_stamps_.size()
        << " re-initialisations from the camera within " << p.inconsistent_reset_window << " s (the camera gated "
        << p.reset_after_consecutive_rejections
        << " times in a row before each; a biased or wrong IMU, or a wrong camera)";
  } else if (cameraLostAt(filter_time_)) {
    o.health = EstimatorHealth::Degraded;
    const double lost_for = filter_time_ - last_camera_accepted_;
    const bool refused = last_camera_refusal_stamp_ > last_camera_accepted_ + p.camera_timeout;
    if (refused && last_camera_refusal_ == CameraRefusal::Stuck)
      why << "camera stuck (bit-identical pose repeated, samples rejected) for " << lost_for << " s";
    else if (refused && last_camera_refusal_ == CameraRefusal::Implausible)
      why << "camera samples implausible (beyond camera_workspace_bound " << p.camera_workspace_bound
          << " m or camera_max_speed) for " << lost_for << " s";
    else if (refused && last_camera_refusal_ == CameraRefusal::TooLate)
      why << "camera samples too late (older than fusion_delay " << p.fusion_delay << " s on arrival) for " << lost_for
          << " s";
    else if (last_camera_processed_stamp_ > last_camera_accepted_ + p.camera_timeout)
      why << "camera samples rejected for " << lost_for << " s";
    else why << "camera lost for " << filter_time_ - last_camera_accepted_ << " s: IMU-only prediction";
  } else {
    o.health = EstimatorHealth::Ok;
  }
  o.reason = why.str();
}

}  // namespace ironflight::estimation
