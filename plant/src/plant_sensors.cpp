// Sensors: IMU, tracking camera, jet-mount FT, joint states and turbine RPM,
// with noise, bias, vibration, latency and the sensor faults' effects; their
// delivery and the public take*/latest* accessors.
#include "plant_impl.hpp"

#include <algorithm>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace ironflight::plant {

namespace {

constexpr int kGarbageCycle = 4;
double garbageValue(long long n) {
  switch (n % kGarbageCycle) {
    case 0: return std::numeric_limits<double>::quiet_NaN();
    case 1: return std::numeric_limits<double>::infinity();
    case 2: return -std::numeric_limits<double>::infinity();
    default: return 1e9;
  }
}

template <class Sample>
std::vector<Sample> drain(std::vector<Sample>& v) {
  std::vector<Sample> out;
  out.swap(v);
  return out;
}

}  // namespace

void Plant::Impl::buildSensors() {
  const auto& sp = p.sensors;
  imu_frame = frameRef(sp.imu.frame, "sensors.imu.frame");
  camera_frame = frameRef(sp.camera.frame, "sensors.camera.frame");
  imu_period = detail::periodSteps(sp.imu.rate, h, "sensors.imu.rate");
  camera_period = detail::periodSteps(sp.camera.rate, h, "sensors.camera.rate");
  ft_period = detail::periodSteps(sp.ft.rate, h, "sensors.ft.rate");
  joint_sensor_period = detail::periodSteps(sp.joints.rate, h, "sensors.joints.rate");
  rpm_period = detail::periodSteps(sp.rpm.rate, h, "sensors.rpm.rate");
  if (sp.camera.latency < 0.0) throw std::invalid_argument("plant parameters: sensors.camera.latency must be >= 0");
}

template <class Sample>
void Plant::Impl::emit(Channel<Sample>& ch, Sample sample, double latency, const SensorEffect& e,
                       const std::function<void(Sample&, const SensorEffect&)>& wrong,
                       const std::function<void(Sample&, double)>& garbage) {
  if (e.off) return;
  if (e.slow_rate > 0.0 && ch.last_produced_stamp &&
      sample.stamp - *ch.last_produced_stamp < 1.0 / e.slow_rate - 1e-9) {
    return;  // rate drop: this sample is not produced
  }
  ch.last_produced_stamp = sample.stamp;
  if (e.drop_probability > 0.0) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    if (u(ch.rng) < e.drop_probability) return;
  }
  if (e.stuck && ch.last_emitted) {
    const double stamp = sample.stamp;
    sample = *ch.last_emitted;
    sample.stamp = stamp;
  } else {
    if (e.wrong) wrong(sample, e);
    if (e.garbage) garbage(sample, garbageValue(ch.garbage_count++));
  }
  ch.last_emitted = sample;
  ch.pending.emplace_back(sample.stamp + latency + e.extra_delay, sample);
}

template <class Sample>
void Plant::Impl::deliver(Channel<Sample>& ch) {
  const double t = now() + 1e-12;
  while (!ch.pending.empty() && ch.pending.front().first <= t) {
    ch.latest = ch.pending.front().second;
    ch.delivered.push_back(std::move(ch.pending.front().second));
    ch.pending.pop_front();
  }
}

// ---------------------------------------------------------------------------
std::vector<Vector6d> Plant::Impl::computeFtWrenches(const SimTK::State& s) const {
  using SimTK::Vec3;
  system->realize(s, SimTK::Stage::Acceleration);
  std::vector<Vector6d> out(jets.size(), Vector6d::Zero());
  for (size_t i = 0; i < jets.size(); ++i) {
    const auto& jet = jets[i];
    const auto& mb = mobod(jet.frame.body);
    const SimTK::Transform& X_GB = mb.getBodyTransform(s);
    const SimTK::Transform X_GS = X_GB * jet.ft.body_from_frame;
    const Vec3 nozzle = X_GB * jet.frame.body_from_frame.p();
    const Vec3 thrust = X_GB.R() * (jet.frame.body_from_frame.R() * Vec3(0, 0, -1)) * jet.applied_thrust;
    const Vec3 com = X_GB * jet.turbine_com;
    const Vec3 a_com = mb.findStationAccelerationInGround(s, jet.turbine_com);
    const Vec3 w = mb.getBodyAngularVelocity(s), alpha = mb.getBodyAngularAcceleration(s);
    const SimTK::Mat33 I_G = X_GB.R() * jet.turbine_inertia * ~X_GB.R();
    // Newton-Euler on the turbine: what it does not get from thrust and
    // gravity it gets from the mount; the sensor reports the reaction.
    const Vec3 inertial = jet.turbine_mass * (gravity - a_com);
    const Vec3 force = thrust + inertial;
    const Vec3 torque = SimTK::cross(nozzle - X_GS.p(), thrust) + SimTK::cross(com - X_GS.p(), inertial) -
                        (I_G * alpha + SimTK::cross(w, I_G * w));
    out[i].head<3>() = toEigen(~X_GS.R() * force);
    out[i].tail<3>() = toEigen(~X_GS.R() * torque);
  }
  return out;
}

void Plant::Impl::sampleSensors() {
  const double t = now();
  const auto& sp = p.sensors;
  const bool imu_due = step % imu_period == 0, camera_due = step % camera_period == 0;
  const bool ft_due = step % ft_period == 0 && !jets.empty();
  const bool joints_due = step % joint_sensor_period == 0, rpm_due = step % rpm_period == 0;
  if (!(imu_due || camera_due || ft_due || joints_due || rpm_due)) return;
  // Accelerations (one more force evaluation) only for the IMU and FT
  // sensors; joint states, camera and RPM need positions and velocities.
  if (imu_due || ft_due) {
    state.invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
    system->realize(state, SimTK::Stage::Acceleration);
  } else {
    system->realize(state, SimTK::Stage::Velocity);
  }
  const double thrust = totalThrust();

  if (imu_due) {
    const auto& mb = mobod(imu_frame.body);
    const SimTK::Transform X_GI = frameInGround(state, imu_frame);
    const Eigen::Matrix3d R = toEigen(X_GI.R());
    ImuSample s;
    s.stamp = t;
    s.orientation = Eigen::Quaterniond(R);
    s.angular_velocity = R.transpose() * toEigen(mb.getBodyAngularVelocity(state));
    s.linear_acceleration =
        R.transpose() * toEigen(mb.findStationAccelerationInGround(state, imu_frame.body_from_frame.p()) - gravity);
    const auto& g = sp.imu.gyro;
    const auto& a = sp.imu.accelerometer;
    s.orientation = perturb(s.orientation, imu.rng, sp.imu.orientation_std);
    s.angular_velocity += gyro_bias + gaussian3(imu.rng, g.white_std + g.vibration_std_per_newton * thrust);
    s.linear_acceleration += accel_bias + gaussian3(imu.rng, a.white_std + a.vibration_std_per_newton * thrust);
    emit<ImuSample>(
        imu, s, 0.0, effectFor(kImu, 0),
        [](ImuSample& x, const SensorEffect& e) {
          x.angular_velocity = x.angular_velocity * e.scale + Eigen::Vector3d::Constant(e.bias);
          x.linear_acceleration = x.linear_acceleration * e.scale + Eigen::Vector3d::Constant(e.bias);
        },
        [](ImuSample& x, double v) {
          x.angular_velocity.setConstant(v);
          x.linear_acceleration.setConstant(v);
          x.orientation.coeffs().setConstant(v);
        });
  }
  if (camera_due) {
    const auto& mb = mobod(camera_frame.body);
    const SimTK::Transform X_GC = frameInGround(state, camera_frame);
    const auto& cp = sp.camera;
    CameraSample s;
    s.stamp = t;
    s.position = toEigen(X_GC.p()) + gaussian3(camera.rng, cp.position_std);
    s.orientation = perturb(Eigen::Quaterniond(toEigen(X_GC.R())), camera.rng, cp.orientation_std);
    s.linear_velocity = toEigen(mb.findStationVelocityInGround(state, camera_frame.body_from_frame.p())) +
                        gaussian3(camera.rng, cp.linear_velocity_std);
    s.angular_velocity = toEigen(mb.getBodyAngularVelocity(state)) + gaussian3(camera.rng, cp.angular_velocity_std);
    emit<CameraSample>(
        camera, s, cp.latency, effectFor(kCamera, 0),
        [](CameraSample& x, const SensorEffect& e) {
          x.position = x.position * e.scale + Eigen::Vector3d::Constant(e.bias);
          x.linear_velocity = x.linear_velocity * e.scale + Eigen::Vector3d::Constant(e.bias);
          x.angular_velocity = x.angular_velocity * e.scale;
        },
        [](CameraSample& x, double v) {
          x.position.setConstant(v);
          x.linear_velocity.setConstant(v);
          x.angular_velocity.setConstant(v);
          x.orientation.coeffs().setConstant(v);
        });
  }
  if (ft_due) {
    const auto wrenches = computeFtWrenches(state);
    const auto& fp = sp.ft;
    for (size_t i = 0; i < jets.size(); ++i) {
      FtSample s;
      s.stamp = t;
      s.jet = static_cast<int>(i);
      s.wrench = wrenches[i] + ft_bias[i];
      s.wrench.head<3>() += gaussian3(ft[i].rng, fp.force.white_std + fp.force.vibration_std_per_newton * thrust);
      s.wrench.tail<3>() += gaussian3(ft[i].rng, fp.torque.white_std + fp.torque.vibration_std_per_newton * thrust);
      emit<FtSample>(
          ft[i], s, 0.0, effectFor(kFt, static_cast<int>(i)),
          [](FtSample& x, const SensorEffect& e) { x.wrench = x.wrench * e.scale + Vector6d::Constant(e.bias); },
          [](FtSample& x, double v) { x.wrench.setConstant(v); });
    }
  }
  if (joints_due) {
    const auto& jp = sp.joints;
    JointStateSample s;
    s.stamp = t;
    for (size_t i = 0; i < model.joints.size(); ++i) {
      const auto& mb = mobod(model.joints[i].child_body);
      s.position.push_back(mb.getOneQ(state, 0) + gaussian(joint_sensor.rng, jp.position_std));
      s.velocity.push_back(mb.getOneU(state, 0) + gaussian(joint_sensor.rng, jp.velocity_std));
      s.effort.push_back(torque[i] + damping_torque[i] + gaussian(joint_sensor.rng, jp.effort_std));
    }
    emit<JointStateSample>(
        joint_sensor, s, 0.0, effectFor(kJoints, 0),
        [](JointStateSample& x, const SensorEffect& e) {
          for (auto& v : x.position) v = v * e.scale + e.bias;
        },
        [](JointStateSample& x, double v) {
          std::fill(x.position.begin(), x.position.end(), v);
          std::fill(x.velocity.begin(), x.velocity.end(), v);
        });
  }
  if (rpm_due) {
    const auto& m = p.jets.model;
    for (size_t i = 0; i < jets.size(); ++i) {
      const auto& jet = jets[i];
      // RPM follows the turbine's own (model) thrust: a thrust-gain mismatch
      // is invisible in the RPM, as on the real engine.
      double krpm = 0.0;
      if (jet.status == TurbineStatus::Starting) {
        krpm = m.idle_krpm * (m.thrust_min > 0.0 ? jet.x.thrust / m.thrust_min : 1.0);
      } else if (jet.x.thrust >= m.thrust_min && jet.x.thrust > 0.0) {
        krpm = jet_model::krpmFromThrust(m, jet.x.thrust);
      } else if (m.thrust_min > 0.0) {
        krpm = m.idle_krpm * jet.x.thrust / m.thrust_min;
      }
      RpmSample s;
      s.stamp = t;
      s.jet = static_cast<int>(i);
      s.krpm = krpm + (krpm > 0.0 ? gaussian(rpm[i].rng, sp.rpm.std_krpm) : 0.0);
      emit<RpmSample>(
          rpm[i], s, 0.0, effectFor(kRpm, static_cast<int>(i)),
          [](RpmSample& x, const SensorEffect& e) { x.krpm = x.krpm * e.scale + e.bias; },
          [](RpmSample& x, double v) { x.krpm = v; });
    }
  }
}

void Plant::Impl::deliverSamples() {
  deliver(imu);
  deliver(camera);
  deliver(joint_sensor);
  for (auto& c : ft) deliver(c);
  for (auto& c : rpm) deliver(c);
}

// ---------------------------------------------------------------------------
std::vector<ImuSample> Plant::takeImuSamples() {
  detail::requireInitialized(impl_.get());
  return drain(impl_->imu.delivered);
}
std::vector<CameraSample> Plant::takeCameraSamples() {
  detail::requireInitialized(impl_.get());
  return drain(impl_->camera.delivered);
}
std::vector<JointStateSample> Plant::takeJointStateSamples() {
  detail::requireInitialized(impl_.get());
  return drain(impl_->joint_sensor.delivered);
}
std::vector<FtSample> Plant::takeFtSamples() {
  detail::requireInitialized(impl_.get());
  std::vector<FtSample> out;
  for (auto& c : impl_->ft) {
    for (auto& s : c.delivered) out.push_back(s);
    c.delivered.clear();
  }
  std::stable_sort(out.begin(), out.end(), [](const FtSample& a, const FtSample& b) { return a.stamp < b.stamp; });
  return out;
}
std::vector<RpmSample> Plant::takeRpmSamples() {
  detail::requireInitialized(impl_.get());
  std::vector<RpmSample> out;
  for (auto& c : impl_->rpm) {
    for (auto& s : c.delivered) out.push_back(s);
    c.delivered.clear();
  }
  std::stable_sort(out.begin(), out.end(), [](const RpmSample& a, const RpmSample& b) { return a.stamp < b.stamp; });
  return out;
}
std::optional<ImuSample> Plant::latestImu() const {
  detail::requireInitialized(impl_.get());
  return impl_->imu.latest;
}
std::optional<CameraSample> Plant::latestCamera() const {
  detail::requireInitialized(impl_.get());
  return impl_->camera.latest;
}
std::optional<JointStateSample> Plant::latestJointState() const {
  detail::requireInitialized(impl_.get());
  return impl_->joint_sensor.latest;
}

std::vector<Vector6d> Plant::trueFtWrenches() const {
  detail::requireInitialized(impl_.get());
  impl_->state.invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
  return impl_->computeFtWrenches(impl_->state);
}

}  // namespace ironflight::plant
