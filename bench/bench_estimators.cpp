// bench_estimators: accuracy and cost of the base pose UKF and the thrust UKF
// against a truth source: the Simbody plant (ironflight_plant, no DDS) and the
// synthetic generator. The scenarios and the scoring are
// tests/estimation_closed_loop/estimator_scoring.hpp, which the ctest test
// test_estimators_on_plant_truth runs with the accuracy goals as limits.
//
// Usage: bench_estimators [--key=value ...]
//   --truth=both|plant|synthetic truth source(s) (both by default)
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
// Step costs are wall-clock medians over all advance() calls of one estimator
// (base: IMU at 400 Hz, half of the steps also fuse a camera sample; thrust:
// all four jets), so they include any interference from other processes.
#include "estimator_scoring.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>
#include "ironflight/testing/paths.hpp"

using namespace ironflight::estimation;
using namespace ironflight::estimation_scoring;

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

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
      if (std::find(used_.begin(), used_.end(), k) == used_.end()) throw std::invalid_argument("unknown option --" + k);
  }

 private:
  std::map<std::string, std::string> values_;
  std::vector<std::string> used_;
};

using ironflight::testing::sourceDir;

bool print(const std::string& prefix, const std::string& source, double duration, const Figures& r) {
  const EstimatorGoals goal;
  const char* p = prefix.c_str();
  const bool met = accuracyGoalsMet(r, goal) && stepGoalsMet(r, goal);
  std::printf("%struth_source: %s\n", p, source.c_str());
  std::printf("%sduration_s: %.1f\n", p, duration);
  std::printf("%sbase_position_rmse_m: %.6f\n", p, r.position);
  std::printf("%sbase_position_ratio_to_goal: %.3f\n", p, r.position / goal.position_m);
  std::printf("%sbase_orientation_rmse_deg: %.6f\n", p, r.orientation_deg);
  std::printf("%sbase_orientation_ratio_to_goal: %.3f\n", p, r.orientation_deg / goal.orientation_deg);
  std::printf("%sbase_velocity_rmse_mps: %.6f\n", p, r.velocity);
  std::printf("%sbase_velocity_ratio_to_goal: %.3f\n", p, r.velocity / goal.velocity_mps);
  std::printf("%sthrust_rmse_percent_of_peak: %.6f\n", p, r.thrust_percent);
  std::printf("%sthrust_ratio_to_goal: %.3f\n", p, r.thrust_percent / goal.thrust_percent_of_peak);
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
    "  (units and meanings: the top of bench/bench_estimators.cpp, docs/estimation.md)\n";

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
    const std::string source_name = args.text("truth", "both");
    const double plant_duration = args.number("plant_duration", 10.0);
    const long plant_seed = static_cast<long>(args.number("plant_seed", 1));
    std::string plant_config = args.text("plant_config", "models/ironflight-mk3/plant.yaml");
    if (!plant_config.empty() && plant_config[0] != '/') plant_config = sourceDir() + "/" + plant_config;
    const std::string throttle_input = args.text("plant_throttle_input", "command");
    if (throttle_input != "command" && throttle_input != "held")
      throw std::invalid_argument("--plant_throttle_input must be command or held, got '" + throttle_input + "'");
    args.rejectUnknown();
    if (source_name != "both" && source_name != "plant" && source_name != "synthetic")
      throw std::invalid_argument("unknown truth source '" + source_name + "' (available: both, plant, synthetic)");

    bool met = true;
    if (source_name == "both" || source_name == "plant") {
      Scenario plant =
          plantScenario(plant_config, plant_duration, plant_seed, truth.jet_model, throttle_input == "held");
      const Figures f = score(plant);
      met = print("", "plant", plant_duration, f) && met;
      std::printf("thrust_throttle_input: %s\n", throttle_input.c_str());
    }
    if (source_name == "both" || source_name == "synthetic") {
      Scenario synthetic = syntheticScenario(truth);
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
