#include "estimator_scoring.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "ironflight/plant/plant.hpp"
#include "ironflight/plant/plant_parameters.hpp"

namespace ironflight::estimation_scoring {

using namespace ironflight::estimation;

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

namespace pl = ironflight::plant;

// The Simbody plant as a truth source: one frame per IMU period (2.5 ms), the
// plant advanced by that much in lockstep, the samples delivered meanwhile
// handed over as they are (camera samples arrive `latency` after capture,
// FT at 200 Hz, RPM at 10 Hz).
class PlantTruthSource final : public TruthSource {
 public:
  // held_throttle: give the estimator the throttle the ECUs hold (sampled at
  // 10 Hz) instead of the command, to measure what the sample-and-hold costs.
  PlantTruthSource(const pl::PlantParameters& p, double duration, const ironflight::jet_model::JetModelParameters& jm,
                   bool held_throttle)
      : duration_(duration), jet_model_(jm), held_throttle_(held_throttle) {
    plant_.initialize(p);
    step_ = 1.0 / p.sensors.imu.rate;
    const Eigen::Isometry3d base = plant_.framePose(p.root_link);
    imu_in_base_ = base.inverse() * plant_.framePose(p.sensors.imu.frame);
    camera_in_base_ = base.inverse() * plant_.framePose(p.sensors.camera.frame);
    for (int j = 0; j < kJetCount; ++j) {
      const auto& jet = p.jets.jets.at(static_cast<std::size_t>(j));
      ft_frames_[j] = jet.ft_frame.empty() ? jet.frame : jet.ft_frame;
      turbine_mass_[j] =
          plant_.robotModel().link(jet.turbine_link.empty() ? jet.frame : jet.turbine_link).mass_properties.mass;
    }
  }
  std::string name() const override { return "plant"; }
  double timeStep() const override { return step_; }

  // Open-loop throttle: about 110 N per jet from 0.5 s, modulated +-20 N
  // (arms and chest in antiphase at 0.4 Hz, so the total thrust changes less
  // than each jet), and a +-15 N arm/chest step at 6 s.
  std::array<double, kJetCount> throttleAt(double t) const {
    std::array<double, kJetCount> u{};
    if (t < 0.5) return u;
    const double ramp = std::min(1.0, (t - 0.5) / 1.0);
    const double m = 20.0 * std::sin(2.0 * M_PI * 0.4 * (t - 0.5));
    const double step = t >= 6.0 ? 15.0 : 0.0;
    const double arm = 11.08 + ramp * (110.0 - 11.08) + m - step, chest = 11.08 + ramp * (110.0 - 11.08) - m + step;
    for (int j = 0; j < kJetCount; ++j)
      u[j] = ironflight::jet_model::steadyStateThrottle(jet_model_, j < 2 ? arm : chest);
    return u;
  }

  bool next(TruthFrame& f) override {
    if (index_ > 0) plant_.advance(step_);
    const double t = plant_.time();
    if (t > duration_ + 1e-9) return false;
    f = TruthFrame{};
    f.time = t;
    const pl::GroundTruth gt = plant_.groundTruth();
    f.base.time = t;
    f.base.position = gt.base_position;
    f.base.orientation = gt.base_orientation;
    f.base.velocity = gt.base_linear_velocity;
    f.base.angular_velocity = gt.base_orientation.conjugate() * gt.base_angular_velocity;
    for (int j = 0; j < kJetCount; ++j) f.jets[j].thrust = gt.thrust[static_cast<std::size_t>(j)];
    for (const auto& s : plant_.takeImuSamples()) {  // one per frame
      ImuSample i;
      i.stamp = s.stamp;
      i.orientation_ahrs = s.orientation;
      i.angular_velocity = s.angular_velocity;
      i.linear_acceleration = s.linear_acceleration;
      f.imu = i;
    }
    for (const auto& s : plant_.takeCameraSamples()) {
      CameraSample c;
      c.stamp = s.stamp;
      c.position_world = s.position;
      c.orientation_world = s.orientation;
      c.linear_velocity_world = s.linear_velocity;
      c.angular_velocity_world = s.angular_velocity;
      f.camera.push_back(c);
    }
    for (const auto& s : plant_.takeFtSamples()) {
      ForceTorqueSample ft;
      ft.stamp = s.stamp;
      ft.force = s.wrench.head<3>();
      ft.torque = s.wrench.tail<3>();
      ft.sensor_orientation_world = Eigen::Quaterniond(plant_.framePose(ft_frames_[s.jet]).linear()).normalized();
      f.force_torque[s.jet] = ft;
    }
    for (const auto& s : plant_.takeRpmSamples()) f.rpm[s.jet] = RpmSample{s.stamp, s.krpm};
    const auto command = throttleAt(t);
    plant_.setThrottleCommands(std::vector<double>(command.begin(), command.end()));
    f.throttle = command;
    if (held_throttle_) {
      // What the ECU holds once this command is in: the ECU samples at its own
      // rate, so the held value is known only after the advance; take the
      // value held now (exact except across an ECU tick inside the next frame).
      const pl::GroundTruth now = plant_.groundTruth();
      for (int j = 0; j < kJetCount; ++j) f.throttle[j] = now.throttle[static_cast<std::size_t>(j)];
    }
    ++index_;
    return true;
  }

  // Estimator parameters from the model (sensor placement) and plant.yaml (noise).
  BasePoseUkfParameters baseParameters(double total_thrust) const {
    const auto& s = plant_.parameters().sensors;
    BasePoseUkfParameters b;
    b.imu_in_base = {imu_in_base_.translation(), Eigen::Quaterniond(imu_in_base_.linear()).normalized()};
    b.camera_in_base = {camera_in_base_.translation(), Eigen::Quaterniond(camera_in_base_.linear()).normalized()};
    b.gravity_world = Eigen::Vector3d(0.0, 0.0, -plant_.parameters().gravity);
    const double sqrt_rate = std::sqrt(s.imu.rate);
    b.gyro_noise_density = (s.imu.gyro.white_std + s.imu.gyro.vibration_std_per_newton * total_thrust) / sqrt_rate;
    b.accel_noise_density =
        (s.imu.accelerometer.white_std + s.imu.accelerometer.vibration_std_per_newton * total_thrust) / sqrt_rate;
    b.nominal_imu_rate_hz = s.imu.rate;
    b.camera_position_std = s.camera.position_std;
    b.camera_orientation_std = s.camera.orientation_std;
    b.camera_linear_velocity_std = s.camera.linear_velocity_std;
    b.camera_angular_velocity_std = s.camera.angular_velocity_std;
    b.ahrs_tilt_std = 5.0 * s.imu.orientation_std;
    b.fusion_delay = s.camera.latency + 0.01;
    return b;
  }
  ThrustUkfParameters thrustParameters(double total_thrust) const {
    const auto& s = plant_.parameters().sensors;
    ThrustUkfParameters p;
    p.gravity_world = Eigen::Vector3d(0.0, 0.0, -plant_.parameters().gravity);
    p.compensate_inertial_force = false;  // no turbine acceleration input (as in the component)
    for (int j = 0; j < kJetCount; ++j) {
      p.jet_models[j] = jet_model_;
      auto& js = p.sensors[j];
      js.jet_axis_sensor = -Eigen::Vector3d::UnitZ();  // thrust along -z of the jet (and FT) frame
      js.turbine_mass = turbine_mass_[j];
      js.force_std = s.ft.force.white_std + s.ft.force.vibration_std_per_newton * total_thrust;
      js.vibration_std_per_newton = 0.0;
      js.rpm_std = s.rpm.std_krpm;
    }
    return p;
  }

 private:
  pl::Plant plant_;
  double duration_;
  ironflight::jet_model::JetModelParameters jet_model_;
  bool held_throttle_ = false;
  double step_ = 0.0025;
  long index_ = 0;
  Eigen::Isometry3d imu_in_base_, camera_in_base_;
  std::array<std::string, kJetCount> ft_frames_;
  std::array<double, kJetCount> turbine_mass_{};
};

}  // namespace

Scenario plantScenario(const std::string& config, double duration, long seed,
                       const ironflight::jet_model::JetModelParameters& jm, bool held_throttle) {
  pl::PlantParameters p = pl::loadPlantParameters(config);
  p.jets.start_running = true;  // the 6 s start-up sequence is not what is scored
  if (seed >= 0) p.seed = static_cast<unsigned long long>(seed);
  auto source = std::make_unique<PlantTruthSource>(p, duration, jm, held_throttle);
  Scenario s;
  const double total_thrust = 4 * 125.0;  // the profile's largest total thrust, for the vibration noise
  s.base = source->baseParameters(total_thrust);
  s.thrust = source->thrustParameters(total_thrust);
  s.duration = duration;
  s.source = std::move(source);
  return s;
}

Scenario syntheticScenario(const SyntheticTruthParameters& truth) {
  Scenario s;
  s.source = std::make_unique<SyntheticTruthSource>(truth);
  s.base = basePoseParametersFor(truth);
  s.thrust = thrustParametersFor(truth);
  s.duration = truth.duration;
  return s;
}

Figures score(Scenario& sc) {
  BasePoseUkf base;
  base.initialize(sc.base);
  ThrustUkf thrust;
  thrust.initialize(sc.thrust, 0.0);

  const double base_settle = 1.0, thrust_settle = 0.5;
  double sp = 0.0, so = 0.0, sv = 0.0, st = 0.0, st_max = 0.0, st_max_time = 0.0;
  int st_max_jet = 0;
  long nb = 0, nt = 0;
  std::vector<double> base_us, thrust_us, base_camera_us, base_imu_only_us;
  using Clock = std::chrono::steady_clock;
  TruthFrame f;
  while (sc.source->next(f)) {
    const auto t0 = Clock::now();
    if (f.imu) base.setImu(*f.imu);
    for (const auto& c : f.camera) base.setCamera(c);
    base.advance(f.time);
    const auto t1 = Clock::now();
    for (int j = 0; j < kJetCount; ++j) {
      if (f.force_torque[j]) thrust.setForceTorque(j, *f.force_torque[j]);
      if (f.rpm[j]) thrust.setRpm(j, *f.rpm[j]);
    }
    thrust.advance(f.time);
    for (int j = 0; j < kJetCount; ++j) thrust.setThrottle(j, f.throttle[j]);
    const auto t2 = Clock::now();
    base_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    (f.camera.empty() ? base_imu_only_us : base_camera_us).push_back(base_us.back());
    thrust_us.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());

    const BasePoseEstimate& b = base.getOutput();
    if (b.initialized && f.time >= base_settle) {
      sp += (b.position_world - f.base.position).squaredNorm();
      const double eo = so3::angleBetween(b.orientation_world, f.base.orientation);
      so += eo * eo;
      sv += (b.linear_velocity_world - f.base.velocity).squaredNorm();
      ++nb;
    }
    if (f.time >= thrust_settle) {
      for (int j = 0; j < kJetCount; ++j) {
        const double e = thrust.getOutput().jets[j].thrust - f.jets[j].thrust;
        st += e * e;
        if (std::abs(e) > st_max) {
          st_max = std::abs(e);
          st_max_time = f.time;
          st_max_jet = j;
        }
        ++nt;
      }
    }
  }
  if (nb == 0 || nt == 0) throw std::runtime_error("no estimate to score (run too short?)");
  Figures r;
  r.position = std::sqrt(sp / nb);
  r.orientation_deg = std::sqrt(so / nb) * kRadToDeg;
  r.velocity = std::sqrt(sv / nb);
  r.thrust_percent = 100.0 * std::sqrt(st / nt) / kPeakThrust;
  r.thrust_max_error = st_max;
  r.thrust_max_error_time = st_max_time;
  r.thrust_max_error_jet = st_max_jet;
  r.base_step = median(base_us);
  r.base_step_camera = median(base_camera_us);
  r.base_step_imu_only = median(base_imu_only_us);
  r.thrust_step = median(thrust_us);
  r.base_health = toString(base.getOutput().health);
  return r;
}

bool accuracyGoalsMet(const Figures& r, const EstimatorGoals& goal) {
  return r.position <= goal.position_m && r.orientation_deg <= goal.orientation_deg &&
         r.velocity <= goal.velocity_mps && r.thrust_percent <= goal.thrust_percent_of_peak;
}

bool stepGoalsMet(const Figures& r, const EstimatorGoals& goal) {
  return r.base_step <= goal.step_us && r.thrust_step <= goal.step_us;
}

}  // namespace ironflight::estimation_scoring
