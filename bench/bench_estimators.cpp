// bench_estimators: accuracy and cost of the base pose UKF and the thrust UKF
// against a truth source: the Simbody plant (ironflight_plant, no DDS; built
// in when the plant is part of the build) and the synthetic generator.
//
// Usage: bench_estimators [--key=value ...]
//   --truth=both|plant|synthetic truth source(s) (both by default when the plant is built in)
//   Plant run (figures printed without prefix):
//   --plant_duration=10 --plant_seed=1
//   --plant_config=models/ironflight-mk3/plant.yaml (jets forced to start running)
//   --plant_throttle_input=command|held  thrust UKF input: the command (as the
//                                component) or the throttle the ECUs hold (10 Hz sample-and-hold)
//   Synthetic run (figures printed with the prefix synthetic_):
//   --duration=20 --seed=1
//   --gyro_noise=0.005           [rad/s] per IMU sample
//   --accel_noise=0.05           [m/s^2] per IMU sample
//   --imu_rate=400 --camera_rate=200 --camera_latency=0.02
//   --camera_position_noise=0.002 [m]   --camera_orientation_noise_deg=0.1
//   --force_noise=1.0            [N]    --vibration_noise_ratio=0.01 [N/N]
//   --rpm_noise=0.2              [kRPM] --jet_model_error=0.0 (throttle-gain error of the truth turbines)
//   --jets_yaml=models/ironflight-mk3/jets.yaml
// Prints `key: value` lines: figures, their ratio to the goal, the truth source.
// Plant run: the robot stands on the ground with the four jets running and
// modulated open-loop (about 60-80 % of its weight carried by the jets), sensors
// as in plant.yaml (IMU and FT vibration grow with the thrust, camera 10 ms
// late, RPM at 10 Hz); the estimators get the sensor placement from the model
// (extrinsics, FT orientations, turbine masses) and the noise figures of
// plant.yaml; the FT sensor orientation in world is the model's kinematics.
// Step costs are wall-clock medians over all advance() calls of one estimator
// (base: IMU at 400 Hz, half of the steps also fuse a camera sample; thrust:
// all four jets), so they include any interference from other processes.
#include "ironflight/estimation/base_pose_ukf.hpp"
#include "ironflight/estimation/synthetic_truth.hpp"
#include "ironflight/estimation/thrust_ukf.hpp"
#include "ironflight/jet_model/jet_model.hpp"
#ifdef IRONFLIGHT_BENCH_WITH_PLANT
#include "ironflight/plant/plant.hpp"
#include "ironflight/plant/plant_parameters.hpp"
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

using namespace ironflight::estimation;

namespace {

constexpr double kPeakThrust = 250.0;  // [N] JetCat P250 rating
constexpr double kRadToDeg = 180.0 / M_PI;

struct Goals {
  double position_m = 0.01, orientation_deg = 0.5, velocity_mps = 0.02, thrust_percent = 1.0, step_us = 20.0;
};

class Arguments {
 public:
  Arguments(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
      std::string a = argv[i];
      const auto eq = a.find('=');
      if (a.rfind("--", 0) != 0 || eq == std::string::npos)
        throw std::invalid_argument("bad argument '" + a + "': expected --key=value");
      values_[a.substr(2, eq - 2)] = a.substr(eq + 1);
    }
  }
  double number(const std::string& key, double fallback) {
    used_.push_back(key);
    auto it = values_.find(key);
    if (it == values_.end()) return fallback;
    try {
      std::size_t pos = 0;
      const double v = std::stod(it->second, &pos);
      if (pos != it->second.size()) throw std::invalid_argument("");
      return v;
    } catch (const std::exception&) {
      throw std::invalid_argument("--" + key + " must be a number, got '" + it->second + "'");
    }
  }
  std::string text(const std::string& key, const std::string& fallback) {
    used_.push_back(key);
    auto it = values_.find(key);
    return it == values_.end() ? fallback : it->second;
  }
  void rejectUnknown() const {
    for (const auto& [k, v] : values_)
      if (std::find(used_.begin(), used_.end(), k) == used_.end())
        throw std::invalid_argument("unknown option --" + k);
  }

 private:
  std::map<std::string, std::string> values_;
  std::vector<std::string> used_;
};

std::string sourceDir() {
  const char* d = std::getenv("IRONFLIGHT_SOURCE_DIR");
  return d ? d : ".";
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// One scored run: a truth source and the estimator parameters that match it.
struct Scenario {
  std::unique_ptr<TruthSource> source;
  BasePoseUkfParameters base;
  ThrustUkfParameters thrust;
  double duration = 0.0;
};

struct Figures {
  double position = 0.0, orientation_deg = 0.0, velocity = 0.0, thrust_percent = 0.0;
  double thrust_max_error = 0.0, thrust_max_error_time = 0.0;
  int thrust_max_error_jet = 0;
  double base_step = 0.0, base_step_camera = 0.0, base_step_imu_only = 0.0, thrust_step = 0.0;
  std::string base_health;
};

#ifdef IRONFLIGHT_BENCH_WITH_PLANT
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
      turbine_mass_[j] = plant_.robotModel().link(jet.turbine_link.empty() ? jet.frame : jet.turbine_link)
                             .mass_properties.mass;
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
#endif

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

bool print(const std::string& prefix, const std::string& source, double duration, const Figures& r) {
  const Goals goal;
  const char* p = prefix.c_str();
  const bool met = r.position <= goal.position_m && r.orientation_deg <= goal.orientation_deg &&
                   r.velocity <= goal.velocity_mps && r.thrust_percent <= goal.thrust_percent &&
                   r.base_step <= goal.step_us && r.thrust_step <= goal.step_us;
  std::printf("%struth_source: %s\n", p, source.c_str());
  std::printf("%sduration_s: %.1f\n", p, duration);
  std::printf("%sbase_position_rmse_m: %.6f\n", p, r.position);
  std::printf("%sbase_position_ratio_to_goal: %.3f\n", p, r.position / goal.position_m);
  std::printf("%sbase_orientation_rmse_deg: %.6f\n", p, r.orientation_deg);
  std::printf("%sbase_orientation_ratio_to_goal: %.3f\n", p, r.orientation_deg / goal.orientation_deg);
  std::printf("%sbase_velocity_rmse_mps: %.6f\n", p, r.velocity);
  std::printf("%sbase_velocity_ratio_to_goal: %.3f\n", p, r.velocity / goal.velocity_mps);
  std::printf("%sthrust_rmse_percent_of_peak: %.6f\n", p, r.thrust_percent);
  std::printf("%sthrust_ratio_to_goal: %.3f\n", p, r.thrust_percent / goal.thrust_percent);
  std::printf("%sthrust_max_error_n: %.3f\n", p, r.thrust_max_error);
  std::printf("%sthrust_max_error_at: jet %d, t = %.4f s\n", p, r.thrust_max_error_jet, r.thrust_max_error_time);
  std::printf("%sbase_step_us: %.3f\n", p, r.base_step);
  std::printf("%sbase_step_ratio_to_goal: %.3f\n", p, r.base_step / goal.step_us);
  std::printf("%sbase_step_with_camera_us: %.3f\n", p, r.base_step_camera);
  std::printf("%sbase_step_imu_only_us: %.3f\n", p, r.base_step_imu_only);
  std::printf("%sthrust_step_us: %.3f\n", p, r.thrust_step);
  std::printf("%sthrust_step_ratio_to_goal: %.3f\n", p, r.thrust_step / goal.step_us);
  std::printf("%sbase_health_at_end: %s\n", p, r.base_health.c_str());
  std::printf("%sgoals_met: %s\n", p, met ? "yes" : "no");
  return met;
}

}  // namespace

constexpr const char* kUsage =
    "usage: bench_estimators [--key=value ...]\n"
    "  Accuracy and step cost of the base pose UKF and the thrust UKF against the Simbody plant's\n"
    "  truth and a synthetic one; prints key: value figures and their ratios to the goals.\n"
    "  --truth=both|plant|synthetic  --plant_duration=10 --plant_seed=1\n"
    "  --plant_config=models/ironflight-mk3/plant.yaml  --plant_throttle_input=command|held\n"
    "  --duration=20 --seed=1 --gyro_noise=0.005 --accel_noise=0.05 --imu_rate=400\n"
    "  --camera_rate=200 --camera_latency=0.02 --camera_position_noise=0.002\n"
    "  --camera_orientation_noise_deg=0.1 --force_noise=1.0 --vibration_noise_ratio=0.01\n"
    "  --rpm_noise=0.2 --jet_model_error=0.0 --jets_yaml=models/ironflight-mk3/jets.yaml\n"
    "  (units and meanings: the top of libs/estimation/bench/bench_estimators.cpp, docs/estimation.md)\n";

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
  }
  try {
    Arguments args(argc, argv);
    SyntheticTruthParameters truth;
    truth.duration = args.number("duration", 20.0);
    truth.seed = static_cast<std::uint32_t>(args.number("seed", 1));
    auto& s = truth.sensors;
    s.gyro_noise_std = args.number("gyro_noise", 0.005);
    s.accel_noise_std = args.number("accel_noise", 0.05);
    s.imu_rate_hz = args.number("imu_rate", 400.0);
    s.camera_rate_hz = args.number("camera_rate", 200.0);
    s.camera_latency = args.number("camera_latency", 0.02);
    s.camera_position_std = args.number("camera_position_noise", 0.002);
    s.camera_orientation_std = args.number("camera_orientation_noise_deg", 0.1) / kRadToDeg;
    s.force_std = args.number("force_noise", 1.0);
    s.vibration_std_per_newton = args.number("vibration_noise_ratio", 0.01);
    s.rpm_std = args.number("rpm_noise", 0.2);
    truth.jet_model_input_gain_error = args.number("jet_model_error", 0.0);
    std::string yaml = args.text("jets_yaml", "models/ironflight-mk3/jets.yaml");
    if (!yaml.empty() && yaml[0] != '/') yaml = sourceDir() + "/" + yaml;
    truth.jet_model = ironflight::jet_model::loadJetModelParameters(yaml);
#ifdef IRONFLIGHT_BENCH_WITH_PLANT
    const std::string source_name = args.text("truth", "both");
    const double plant_duration = args.number("plant_duration", 10.0);
    const long plant_seed = static_cast<long>(args.number("plant_seed", 1));
    std::string plant_config = args.text("plant_config", "models/ironflight-mk3/plant.yaml");
    if (!plant_config.empty() && plant_config[0] != '/') plant_config = sourceDir() + "/" + plant_config;
    const std::string throttle_input = args.text("plant_throttle_input", "command");
    if (throttle_input != "command" && throttle_input != "held")
      throw std::invalid_argument("--plant_throttle_input must be command or held, got '" + throttle_input + "'");
#else
    const std::string source_name = args.text("truth", "synthetic");
#endif
    args.rejectUnknown();
    if (source_name != "both" && source_name != "plant" && source_name != "synthetic")
      throw std::invalid_argument("unknown truth source '" + source_name + "' (available: both, plant, synthetic)");

    bool met = true;
    if (source_name == "both" || source_name == "plant") {
#ifdef IRONFLIGHT_BENCH_WITH_PLANT
      Scenario plant = plantScenario(plant_config, plant_duration, plant_seed, truth.jet_model, throttle_input == "held");
      const Figures f = score(plant);
      met = print("", "plant", plant_duration, f) && met;
      std::printf("thrust_throttle_input: %s\n", throttle_input.c_str());
#else
      throw std::invalid_argument("--truth=" + source_name + ": this build has no plant (ironflight_plant)");
#endif
    }
    if (source_name == "both" || source_name == "synthetic") {
      Scenario synthetic;
      synthetic.source = std::make_unique<SyntheticTruthSource>(truth);
      synthetic.base = basePoseParametersFor(truth);
      synthetic.thrust = thrustParametersFor(truth);
      synthetic.duration = truth.duration;
      const Figures f = score(synthetic);
      met = print("synthetic_", "synthetic", truth.duration, f) && met;
    }
    std::printf("all_goals_met: %s\n", met ? "yes" : "no");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_estimators: %s\n", e.what());
    return 2;
  }
}
