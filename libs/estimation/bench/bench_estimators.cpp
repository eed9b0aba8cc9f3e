// bench_estimators: accuracy and cost of the base pose UKF and the thrust UKF
// against a truth source (today the synthetic generator; the Simbody plant
// will implement TruthSource later).
//
// Usage: bench_estimators [--key=value ...]
//   --truth=synthetic            truth source
//   --duration=20 --seed=1
//   --gyro_noise=0.005           [rad/s] per IMU sample
//   --accel_noise=0.05           [m/s^2] per IMU sample
//   --imu_rate=400 --camera_rate=200 --camera_latency=0.02
//   --camera_position_noise=0.002 [m]   --camera_orientation_noise_deg=0.1
//   --force_noise=1.0            [N]    --vibration_noise_ratio=0.01 [N/N]
//   --rpm_noise=0.2              [kRPM] --jet_model_error=0.0 (throttle-gain error of the truth turbines)
//   --jets_yaml=models/ironflight-mk3/jets.yaml
// Prints `key: value` lines: figures, their ratio to the goal, the truth source.
// Step costs are wall-clock medians over all advance() calls of one estimator
// (base: IMU at 400 Hz, half of the steps also fuse a camera sample; thrust:
// all four jets), so they include any interference from other processes.
#include "ironflight/estimation/base_pose_ukf.hpp"
#include "ironflight/estimation/synthetic_truth.hpp"
#include "ironflight/estimation/thrust_ukf.hpp"
#include "ironflight/jet_model/jet_model.hpp"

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

// The seam for the plant: only this factory knows the concrete sources.
std::unique_ptr<TruthSource> makeTruthSource(const std::string& name, const SyntheticTruthParameters& p) {
  if (name == "synthetic") return std::make_unique<SyntheticTruthSource>(p);
  throw std::invalid_argument("unknown truth source '" + name + "' (available: synthetic)");
}

}  // namespace

int main(int argc, char** argv) {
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
    const std::string source_name = args.text("truth", "synthetic");
    args.rejectUnknown();

    std::unique_ptr<TruthSource> source = makeTruthSource(source_name, truth);
    BasePoseUkf base;
    base.initialize(basePoseParametersFor(truth));
    ThrustUkf thrust;
    thrust.initialize(thrustParametersFor(truth), 0.0);

    const double base_settle = 1.0, thrust_settle = 0.5;
    double sp = 0.0, so = 0.0, sv = 0.0, st = 0.0;
    long nb = 0, nt = 0;
    std::vector<double> base_us, thrust_us, base_camera_us, base_imu_only_us;
    using Clock = std::chrono::steady_clock;
    TruthFrame f;
    while (source->next(f)) {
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
          ++nt;
        }
      }
    }
    if (nb == 0 || nt == 0) throw std::runtime_error("no estimate to score (run too short?)");
    const Goals goal;
    const double position = std::sqrt(sp / nb);
    const double orientation = std::sqrt(so / nb) * kRadToDeg;
    const double velocity = std::sqrt(sv / nb);
    const double thrust_percent = 100.0 * std::sqrt(st / nt) / kPeakThrust;
    const double base_step = median(base_us), thrust_step = median(thrust_us);
    const bool met = position <= goal.position_m && orientation <= goal.orientation_deg &&
                     velocity <= goal.velocity_mps && thrust_percent <= goal.thrust_percent &&
                     base_step <= goal.step_us && thrust_step <= goal.step_us;

    std::printf("truth_source: %s\n", source->name().c_str());
    std::printf("duration_s: %.1f\n", truth.duration);
    std::printf("base_position_rmse_m: %.6f\n", position);
    std::printf("base_position_ratio_to_goal: %.3f\n", position / goal.position_m);
    std::printf("base_orientation_rmse_deg: %.6f\n", orientation);
    std::printf("base_orientation_ratio_to_goal: %.3f\n", orientation / goal.orientation_deg);
    std::printf("base_velocity_rmse_mps: %.6f\n", velocity);
    std::printf("base_velocity_ratio_to_goal: %.3f\n", velocity / goal.velocity_mps);
    std::printf("thrust_rmse_percent_of_peak: %.6f\n", thrust_percent);
    std::printf("thrust_ratio_to_goal: %.3f\n", thrust_percent / goal.thrust_percent);
    std::printf("base_step_us: %.3f\n", base_step);
    std::printf("base_step_ratio_to_goal: %.3f\n", base_step / goal.step_us);
    std::printf("base_step_with_camera_us: %.3f\n", median(base_camera_us));
    std::printf("base_step_imu_only_us: %.3f\n", median(base_imu_only_us));
    std::printf("thrust_step_us: %.3f\n", thrust_step);
    std::printf("thrust_step_ratio_to_goal: %.3f\n", thrust_step / goal.step_us);
    std::printf("base_health_at_end: %s\n", toString(base.getOutput().health));
    std::printf("goals_met: %s\n", met ? "yes" : "no");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_estimators: %s\n", e.what());
    return 2;
  }
}
