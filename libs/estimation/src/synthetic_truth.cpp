#include "ironflight/estimation/synthetic_truth.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ironflight::estimation {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

namespace {

constexpr double kTwoPi = 2.0 * M_PI;
const Vector3d kGravity(0.0, 0.0, -9.80665);

struct Smoothstep {
  double s, ds, dds;
};
Smoothstep quintic(double t, double t0, double duration) {
  const double tau = std::clamp((t - t0) / duration, 0.0, 1.0);
  if (tau <= 0.0 || tau >= 1.0) return {tau, 0.0, 0.0};
  const double t2 = tau * tau, t3 = t2 * tau;
  return {10 * t3 - 15 * t3 * tau + 6 * t3 * t2, (30 * t2 - 60 * t3 + 30 * t2 * t2) / duration,
          (60 * tau - 180 * t2 + 120 * t3) / (duration * duration)};
}

struct Attitude {
  Quaterniond q;
  Vector3d omega_body;
};
Attitude attitudeAt(const FlightTrajectoryParameters& p, double t) {
  const Vector3d w = kTwoPi * p.attitude_frequency_hz;
  const Vector3d& A = p.attitude_amplitude;
  const double phase_pitch = 0.5;
  const double roll = A.x() * std::sin(w.x() * t), droll = A.x() * w.x() * std::cos(w.x() * t);
  const double pitch = A.y() * std::sin(w.y() * t + phase_pitch);
  const double dpitch = A.y() * w.y() * std::cos(w.y() * t + phase_pitch);
  const double yaw = p.initial_yaw + p.yaw_rate * t + A.z() * std::sin(w.z() * t);
  const double dyaw = p.yaw_rate + A.z() * w.z() * std::cos(w.z() * t);
  Attitude a;
  a.q = Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3d::UnitY()) *
                    Eigen::AngleAxisd(roll, Vector3d::UnitX()));
  const double sr = std::sin(roll), cr = std::cos(roll), sp = std::sin(pitch), cp = std::cos(pitch);
  a.omega_body = Vector3d(droll - dyaw * sp, dpitch * cr + dyaw * sr * cp, -dpitch * sr + dyaw * cr * cp);
  return a;
}

}  // namespace

BaseTruth flightTruthAt(const FlightTrajectoryParameters& p, double t) {
  BaseTruth b;
  b.time = t;
  const Smoothstep rise = quintic(t, p.takeoff_start, p.takeoff_duration);
  const Vector3d w = kTwoPi * p.sway_frequency_hz;
  for (int i = 0; i < 3; ++i) {
    const double A = p.sway_amplitude(i);
    b.position(i) = p.start_position(i) + A * std::sin(w(i) * t);
    b.velocity(i) = A * w(i) * std::cos(w(i) * t);
    b.acceleration(i) = -A * w(i) * w(i) * std::sin(w(i) * t);
  }
  b.position.z() += p.takeoff_height * rise.s;
  b.velocity.z() += p.takeoff_height * rise.ds;
  b.acceleration.z() += p.takeoff_height * rise.dds;
  const Attitude a = attitudeAt(p, t);
  b.orientation = a.q;
  b.angular_velocity = a.omega_body;
  const double h = 1e-4;  // central difference: O(h^2) ~ 1e-9 rad/s^2 here
  b.angular_acceleration = (attitudeAt(p, t + h).omega_body - attitudeAt(p, t - h).omega_body) / (2.0 * h);
  return b;
}

double throttleAt(const jet_model::JetModelParameters& model, const ThrottleProfileParameters& p, int jet, double t) {
  if (jet < 0 || jet >= kJetCount) throw std::out_of_range("throttleAt: jet index out of range");
  if (t < p.idle_until) return 0.0;
  const Smoothstep ramp = quintic(t, p.idle_until, p.spool_duration);
  const double hover = p.hover_thrust[jet];
  double target = model.thrust_min + (hover - model.thrust_min) * ramp.s;
  const double after = t - (p.idle_until + p.spool_duration);
  if (after > 0.0) {
    target += p.modulation_amplitude * std::sin(kTwoPi * p.modulation_frequency_hz * after + 0.7 * jet) *
              std::min(1.0, after);
  }
  if (t >= p.step_time) target += (jet % 2 == 0 ? 1.0 : -1.0) * p.step_size;
  return steadyStateThrottle(model, std::clamp(target, model.thrust_min, model.thrust_max));
}

SyntheticTruthSource::SyntheticTruthSource(const SyntheticTruthParameters& parameters)
    : parameters_(parameters), rng_(parameters.seed) {
  const auto& s = parameters.sensors;
  if (!(s.imu_rate_hz > 0.0) || !(s.camera_rate_hz > 0.0) || s.camera_rate_hz > s.imu_rate_hz)
    throw std::invalid_argument("synthetic truth: need 0 < camera_rate_hz <= imu_rate_hz");
  if (!(s.camera_latency >= 0.0)) throw std::invalid_argument("synthetic truth: camera_latency must be >= 0");
  if (!(parameters.duration > 0.0)) throw std::invalid_argument("synthetic truth: duration must be > 0");
  jet_model::validate(parameters.jet_model);
  if (!(std::abs(parameters.jet_model_input_gain_error) < 0.5))
    throw std::invalid_argument("synthetic truth: jet_model_input_gain_error must be within (-0.5, 0.5)");
  truth_jet_model_ = parameters.jet_model;
  truth_jet_model_.B_U *= 1.0 + parameters.jet_model_input_gain_error;
  truth_jet_model_.B_T *= 1.0 + parameters.jet_model_input_gain_error;
  truth_jet_model_.B_D *= 1.0 + parameters.jet_model_input_gain_error;
  step_ = 1.0 / s.imu_rate_hz;
  camera_every_ = std::max<long>(1, std::lround(s.imu_rate_hz / s.camera_rate_hz));
  for (auto& j : jets_) j = {parameters.jet_model.thrust_min, 0.0};
}

ImuSample SyntheticTruthSource::makeImu(const BaseTruth& b) {
  const auto& s = parameters_.sensors;
  const Matrix3d R = b.orientation.toRotationMatrix();
  const Vector3d& r = s.imu_in_base.position;
  const Vector3d& w = b.angular_velocity;
  const Vector3d accel_imu_world = b.acceleration + R * (b.angular_acceleration.cross(r) + w.cross(w.cross(r)));
  const Vector3d specific_force_base = R.transpose() * (accel_imu_world - kGravity);
  const Quaterniond q_ib = s.imu_in_base.orientation.conjugate();
  ImuSample m;
  m.stamp = b.time;
  m.angular_velocity = q_ib * w + s.gyro_bias + s.gyro_noise_std * gauss3();
  m.linear_acceleration = q_ib * specific_force_base + s.accel_bias + s.accel_noise_std * gauss3();
  m.orientation_ahrs = (Quaterniond(Eigen::AngleAxisd(s.ahrs_yaw_offset, Vector3d::UnitZ())) * b.orientation *
                        s.imu_in_base.orientation * so3::exp(s.ahrs_orientation_std * gauss3()))
                           .normalized();
  return m;
}

CameraSample SyntheticTruthSource::makeCamera(const BaseTruth& b) {
  const auto& s = parameters_.sensors;
  const Vector3d& r = s.camera_in_base.position;
  CameraSample c;
  c.stamp = b.time;
  c.position_world = b.position + b.orientation * r + s.camera_position_std * gauss3();
  c.orientation_world =
      (b.orientation * s.camera_in_base.orientation * so3::exp(s.camera_orientation_std * gauss3())).normalized();
  c.linear_velocity_world =
      b.velocity + b.orientation * b.angular_velocity.cross(r) + s.camera_linear_velocity_std * gauss3();
  c.angular_velocity_world = b.orientation * b.angular_velocity + s.camera_angular_velocity_std * gauss3();
  return c;
}

ForceTorqueSample SyntheticTruthSource::makeForceTorque(int jet, const BaseTruth& b, double thrust) {
  const auto& s = parameters_.sensors;
  ForceTorqueSample f;
  f.stamp = b.time;
  f.sensor_orientation_world = (b.orientation * s.force_torque_in_base[jet]).normalized();
  f.turbine_acceleration_world = b.acceleration;
  const Vector3d n = s.jet_axis_sensor.normalized();
  const double std_per_axis = s.force_std + s.vibration_std_per_newton * std::abs(thrust);
  f.force = (thrust + s.force_bias_along_axis[jet]) * n +
            s.turbine_mass * (f.sensor_orientation_world.conjugate() * (kGravity - b.acceleration)) +
            std_per_axis * gauss3();
  f.force = f.force.cwiseMax(-s.force_range).cwiseMin(s.force_range);
  f.torque = 0.05 * gauss3();
  return f;
}

RpmSample SyntheticTruthSource::makeRpm(int jet, double time, double thrust) {
  RpmSample r;
  r.stamp = time;
  r.krpm = jet_model::krpmFromThrust(parameters_.jet_model, thrust) + parameters_.sensors.rpm_std * gauss();
  return r;
}

bool SyntheticTruthSource::next(TruthFrame& frame) {
  const double t = index_ * step_;
  if (t > parameters_.duration + 1e-9) return false;
  const auto& s = parameters_.sensors;
  frame = TruthFrame();
  frame.time = t;
  frame.base = flightTruthAt(parameters_.trajectory, t);
  frame.imu = makeImu(frame.base);
  if (index_ % camera_every_ == 0) {
    const bool dropped = std::any_of(s.camera_dropouts.begin(), s.camera_dropouts.end(),
                                     [t](const TimeWindow& w) { return w.contains(t); });
    if (!dropped) in_flight_.push_back(makeCamera(frame.base));
  }
  // Deliver what has been in flight for at least the latency.
  auto delivered = std::partition(in_flight_.begin(), in_flight_.end(),
                                  [&](const CameraSample& c) { return c.stamp + s.camera_latency > t + 1e-9; });
  frame.camera.assign(delivered, in_flight_.end());
  in_flight_.erase(delivered, in_flight_.end());
  std::sort(frame.camera.begin(), frame.camera.end(),
            [](const CameraSample& a, const CameraSample& b) { return a.stamp < b.stamp; });
  for (int j = 0; j < kJetCount; ++j) {
    frame.jets[j] = jets_[j];
    frame.throttle[j] = throttleAt(parameters_.jet_model, parameters_.throttle, j, t);
    frame.force_torque[j] = makeForceTorque(j, frame.base, jets_[j].thrust);
    const bool rpm_dropped =
        std::any_of(s.rpm_dropouts.begin(), s.rpm_dropouts.end(),
                    [&](const SyntheticSensorParameters::JetWindow& w) { return w.jet == j && w.window.contains(t); });
    if (!rpm_dropped) frame.rpm[j] = makeRpm(j, t, jets_[j].thrust);
    // Truth moves on with the throttle held over the step.
    jets_[j] = jet_model::integrate(truth_jet_model_, jets_[j], frame.throttle[j], step_);
  }
  ++index_;
  return true;
}

BasePoseUkfParameters basePoseParametersFor(const SyntheticTruthParameters& truth) {
  const auto& s = truth.sensors;
  BasePoseUkfParameters p;
  p.imu_in_base = s.imu_in_base;
  p.camera_in_base = s.camera_in_base;
  p.gravity_world = kGravity;
  p.nominal_imu_rate_hz = s.imu_rate_hz;
  p.gyro_noise_density = s.gyro_noise_std / std::sqrt(s.imu_rate_hz);
  p.accel_noise_density = s.accel_noise_std / std::sqrt(s.imu_rate_hz);
  p.camera_position_std = s.camera_position_std;
  p.camera_orientation_std = s.camera_orientation_std;
  p.camera_linear_velocity_std = s.camera_linear_velocity_std;
  p.camera_angular_velocity_std = s.camera_angular_velocity_std;
  p.ahrs_tilt_std = std::max(2.0 * s.ahrs_orientation_std, 1e-3);
  p.fusion_delay = s.camera_latency + 0.01;  // margin over the simulated latency
  p.imu_buffer_capacity =
      std::max<std::size_t>(64, static_cast<std::size_t>(std::ceil(4.0 * p.fusion_delay * s.imu_rate_hz)));
  return p;
}

ThrustUkfParameters thrustParametersFor(const SyntheticTruthParameters& truth) {
  const auto& s = truth.sensors;
  ThrustUkfParameters p;
  p.gravity_world = kGravity;
  for (int j = 0; j < kJetCount; ++j) {
    p.jet_models[j] = truth.jet_model;
    auto& js = p.sensors[j];
    js.jet_axis_sensor = s.jet_axis_sensor.normalized();
    js.turbine_mass = s.turbine_mass;
    js.force_std = s.force_std;
    js.vibration_std_per_newton = s.vibration_std_per_newton;
    js.force_saturation = std::min(s.force_range, 1e6);
    js.rpm_std = s.rpm_std;
  }
  return p;
}

}  // namespace ironflight::estimation
