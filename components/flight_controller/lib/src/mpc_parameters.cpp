// Validation of MpcParameters, the warped horizon and the YAML loader.
#include "ironflight/flight_control/mpc_parameters.hpp"

#include "ironflight/config/yaml_reader.hpp"

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <vector>

namespace ironflight::flight_control {

const std::array<const char*, kNumJoints> kArmJointNames = {"l_shoulder_pitch", "l_shoulder_roll",  "l_shoulder_yaw",
                                                            "l_elbow",          "r_shoulder_pitch", "r_shoulder_roll",
                                                            "r_shoulder_yaw",   "r_elbow"};

namespace {

[[noreturn]] void bad(const std::string& field, const std::string& why, double value) {
  std::ostringstream s;
  s << "MpcParameters." << field << " " << why << " (got " << value << ")";
  throw std::invalid_argument(s.str());
}
void positive(const std::string& f, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) bad(f, "must be > 0 and finite", v);
}
void nonNegative(const std::string& f, double v) {
  if (!(v >= 0.0) || !std::isfinite(v)) bad(f, "must be >= 0 and finite", v);
}
template <typename V>
void nonNegativeVector(const std::string& f, const V& v) {
  for (int i = 0; i < v.size(); ++i) nonNegative(f + "[" + std::to_string(i) + "]", v[i]);
}
template <typename V>
void positiveVector(const std::string& f, const V& v) {
  for (int i = 0; i < v.size(); ++i) positive(f + "[" + std::to_string(i) + "]", v[i]);
}

// Ratio r of the geometric fine steps: first·(rⁿ − 1)/(r − 1) = duration.
double warpRatio(int n, double first, double duration) {
  auto sum = [&](double r) {
    double s = 0.0, d = first;
    for (int i = 0; i < n; ++i, d *= r) s += d;
    return s;
  };
  double lo = 1.0, hi = 2.0;
  while (sum(hi) < duration) hi *= 2.0;
  if (sum(lo) > duration) lo = 1e-6;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (sum(mid) < duration ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

std::vector<double> horizonStepDurations(const HorizonParameters& h) {
  if (h.fine_steps < 1) bad("horizon.fine_steps", "must be >= 1", h.fine_steps);
  if (h.coarse_steps < 0) bad("horizon.coarse_steps", "must be >= 0", h.coarse_steps);
  positive("horizon.first_step", h.first_step);
  positive("horizon.fine_duration", h.fine_duration);
  if (h.first_step * h.fine_steps > h.fine_duration * (1.0 + 1e-9) && h.fine_steps > 1)
    bad("horizon.first_step", "times fine_steps must not exceed fine_duration (steps only grow)", h.first_step);
  if (h.fine_steps == 1 && std::abs(h.first_step - h.fine_duration) > 1e-12)
    bad("horizon.first_step", "must equal fine_duration when fine_steps is 1", h.first_step);
  std::vector<double> dt;
  const double r = h.fine_steps > 1 ? warpRatio(h.fine_steps, h.first_step, h.fine_duration) : 1.0;
  double d = h.first_step, sum = 0.0;
  for (int i = 0; i < h.fine_steps; ++i, d *= r) {
    dt.push_back(d);
    sum += d;
  }
  dt.back() += h.fine_duration - sum;  // exact sum despite rounding
  if (h.coarse_steps > 0) positive("horizon.coarse_step", h.coarse_step);
  for (int i = 0; i < h.coarse_steps; ++i) dt.push_back(h.coarse_step);
  return dt;
}

void validate(const MpcParameters& p) {
  horizonStepDurations(p.horizon);
  positive("horizon.throttle_period", p.horizon.throttle_period);
  const int nodes = p.horizon.fine_steps + p.horizon.coarse_steps;
  if (p.horizon.joint_control_nodes < 0 || p.horizon.joint_control_nodes > nodes)
    bad("horizon.joint_control_nodes", "must be in [0, fine_steps + coarse_steps] (0 = all)",
        p.horizon.joint_control_nodes);
  positive("horizon.mpc_period", p.horizon.mpc_period);
  if (p.horizon.mpc_period > p.horizon.first_step * (1.0 + 1e-9))
    bad("horizon.mpc_period", "must be <= horizon.first_step", p.horizon.mpc_period);
  try {
    jet_model::validate(p.jets);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("MpcParameters.jets: ") + e.what());
  }
  const auto& j = p.joints;
  for (int i = 0; i < kNumJoints; ++i) {
    const std::string n = "[" + std::to_string(i) + "]";
    if (!std::isfinite(j.position_min[i])) bad("joints.position_min" + n, "must be finite", j.position_min[i]);
    if (!std::isfinite(j.position_max[i])) bad("joints.position_max" + n, "must be finite", j.position_max[i]);
    if (!(j.position_min[i] < j.position_max[i]))
      bad("joints.position_max" + n, "must be > position_min" + n, j.position_max[i]);
    positive("joints.velocity_max" + n, j.velocity_max[i]);
    if (!std::isfinite(j.posture[i])) bad("joints.posture" + n, "must be finite", j.posture[i]);
  }
  if (!std::isfinite(j.max_increment)) bad("joints.max_increment", "must be finite", j.max_increment);
  nonNegative("joints.limit_tolerance", j.limit_tolerance);
  nonNegative("throttle_min", p.throttle_min);
  if (!(p.throttle_max > p.throttle_min) || !std::isfinite(p.throttle_max))
    bad("throttle_max", "must be finite and > throttle_min", p.throttle_max);
  const auto& w = p.weights;
  nonNegativeVector("weights.com_position", w.com_position);
  nonNegativeVector("weights.linear_momentum", w.linear_momentum);
  nonNegativeVector("weights.rpy", w.rpy);
  nonNegativeVector("weights.angular_momentum", w.angular_momentum);
  nonNegativeVector("weights.com_error_integral", w.com_error_integral);
  nonNegativeVector("weights.rpy_error_integral", w.rpy_error_integral);
  nonNegative("weights.thrust_rate", w.thrust_rate);
  positiveVector("weights.joint_increment", w.joint_increment);
  nonNegativeVector("weights.joint_posture", w.joint_posture);
  positive("weights.throttle_smoothness", w.throttle_smoothness);
  nonNegative("weights.thrust_slack_linear", w.thrust_slack_linear);
  positive("weights.thrust_slack_quadratic", w.thrust_slack_quadratic);
  positive("gravity", p.gravity);
  positiveVector("com_integral_limit", p.com_integral_limit);
  positiveVector("rpy_integral_limit", p.rpy_integral_limit);
  nonNegative("fallback_max_duration", p.fallback_max_duration);
  if (!(p.max_abs_pitch > 0.0 && p.max_abs_pitch < 1.5))
    bad("max_abs_pitch", "must be in (0, 1.5) rad: the RPY map is singular at ±pi/2", p.max_abs_pitch);
  if (!(p.grounded_below_alpha >= 0.0 && p.grounded_below_alpha <= 1.0))
    bad("grounded_below_alpha", "must be in [0, 1]", p.grounded_below_alpha);
  if (!(p.grounded_posture_rate >= 0.0 && std::isfinite(p.grounded_posture_rate)))
    bad("grounded_posture_rate", "must be >= 0 [rad/s]", p.grounded_posture_rate);
  if (p.qp.max_iterations < 1) bad("qp.max_iterations", "must be >= 1", p.qp.max_iterations);
  positive("qp.eps_abs", p.qp.eps_abs);
  positive("qp.eps_rel", p.qp.eps_rel);
}

// ---------------------------------------------------------------- YAML loader

namespace {

// The project's reader plus the MPC file's two shapes: vectors given as one
// value or N values, and maps of named sections.
struct Loader : config::YamlReader<> {
  template <int N>
  void vector(const YAML::Node& n, const std::string& field, Eigen::Matrix<double, N, 1>& out) const {
    if (n.IsScalar()) {  // one value for every entry
      out.setConstant(number(n, field));
      return;
    }
    const std::vector<double> v = numbers(n, field, N);
    for (int i = 0; i < N; ++i) out[i] = v[i];
  }
  // Visits a map, refusing unknown keys.
  void map(const YAML::Node& n, const std::string& prefix,
           const std::map<std::string, std::function<void(const YAML::Node&, const std::string&)>>& keys) const {
    std::set<std::string> names;
    for (const auto& kv : keys) names.insert(kv.first);
    allowOnly(n, prefix.empty() ? "the MPC parameters" : prefix, names);
    for (const auto& kv : n) {
      const std::string key = kv.first.as<std::string>();
      keys.at(key)(kv.second, prefix.empty() ? key : prefix + "." + key);
    }
  }
};

// A relative path named in `file`: first the working directory, then the file's directory.
std::string resolveBeside(const std::string& file, const std::string& path) {
  namespace fs = std::filesystem;
  fs::path r(path);
  if (!r.is_relative() || fs::exists(r)) return r.string();
  // Beside the file, else beside a folder above it: a path relative to the tree the file sits in (the repository,
  // an install's share/ironflight) is found wherever the program runs.
  for (fs::path dir = fs::path(file).parent_path(); !dir.empty(); dir = dir.parent_path()) {
    if (fs::exists(dir / path)) return (dir / path).string();
    if (dir == dir.parent_path()) break;
  }
  return (fs::path(file).parent_path() / path).string();
}

// Applies the keys of yaml_file over p: first those of its `base` file (if
// any, recursively), then its own. jets_file gets the resolved path of the
// last file that names one.
void applyMpcYaml(const std::string& yaml_file, MpcParameters& p, std::string& jets_file, int depth) {
  constexpr int kMaxBaseDepth = 8;
  const Loader L{{yaml_file}};
  const YAML::Node root = L.load();
  if (root && root.IsMap() && root["base"]) {
    const YAML::Node base = root["base"];
    if (!base.IsScalar()) L.fail(base, "'base' must be the path of another MPC YAML file");
    if (depth >= kMaxBaseDepth)
      L.fail(base, "'base' nests more than " + std::to_string(kMaxBaseDepth) + " files deep (a cycle?)");
    const std::string base_file = resolveBeside(yaml_file, base.as<std::string>());
    if (!std::filesystem::exists(base_file)) L.fail(base, "'base' names '" + base_file + "', which does not exist");
    applyMpcYaml(base_file, p, jets_file, depth + 1);
  }
  if (root && !root.IsNull()) {
    auto scalar = [&](auto& target, const char* expected) {
      return [&L, &target, expected](const YAML::Node& n, const std::string& f) {
        target = L.as<std::decay_t<decltype(target)>>(n, f, expected);
      };
    };
    auto num = [&](double& target) { return scalar(target, "a number"); };
    auto integer = [&](int& target) { return scalar(target, "an integer"); };
    auto boolean = [&](bool& target) { return scalar(target, "true or false"); };
    auto v3 = [&](Eigen::Vector3d& target) {
      return [&L, &target](const YAML::Node& n, const std::string& f) { L.vector<3>(n, f, target); };
    };
    auto v8 = [&](JointVector& target) {
      return [&L, &target](const YAML::Node& n, const std::string& f) { L.vector<8>(n, f, target); };
    };
    L.map(root, "",
          {{"base", [](const YAML::Node&, const std::string&) {}},  // applied above
           {"jets_file", [&](const YAML::Node& n,
                             const std::string&) { jets_file = resolveBeside(yaml_file, n.as<std::string>()); }},
           {"horizon",
            [&](const YAML::Node& n, const std::string& f) {
              auto& h = p.horizon;
              L.map(n, f,
                    {{"fine_steps", integer(h.fine_steps)},
                     {"first_step", num(h.first_step)},
                     {"fine_duration", num(h.fine_duration)},
                     {"coarse_steps", integer(h.coarse_steps)},
                     {"coarse_step", num(h.coarse_step)},
                     {"throttle_period", num(h.throttle_period)},
                     {"mpc_period", num(h.mpc_period)},
                     {"joint_control_nodes", integer(h.joint_control_nodes)}});
            }},
           {"joints",
            [&](const YAML::Node& n, const std::string& f) {
              auto& j = p.joints;
              L.map(n, f,
                    {{"position_min", v8(j.position_min)},
                     {"position_max", v8(j.position_max)},
                     {"velocity_max", v8(j.velocity_max)},
                     {"max_increment", num(j.max_increment)},
                     {"limit_tolerance", num(j.limit_tolerance)},
                     {"posture", v8(j.posture)}});
            }},
           {"throttle_min", num(p.throttle_min)},
           {"throttle_max", num(p.throttle_max)},
           {"weights",
            [&](const YAML::Node& n, const std::string& f) {
              auto& w = p.weights;
              L.map(n, f,
                    {{"com_position", v3(w.com_position)},
                     {"linear_momentum", v3(w.linear_momentum)},
                     {"rpy", v3(w.rpy)},
                     {"angular_momentum", v3(w.angular_momentum)},
                     {"com_error_integral", v3(w.com_error_integral)},
                     {"rpy_error_integral", v3(w.rpy_error_integral)},
                     {"thrust_rate", num(w.thrust_rate)},
                     {"joint_increment", v8(w.joint_increment)},
                     {"joint_posture", v8(w.joint_posture)},
                     {"throttle_smoothness", num(w.throttle_smoothness)},
                     {"thrust_slack_linear", num(w.thrust_slack_linear)},
                     {"thrust_slack_quadratic", num(w.thrust_slack_quadratic)}});
            }},
           {"gravity", num(p.gravity)},
           {"com_integral_limit", v3(p.com_integral_limit)},
           {"rpy_integral_limit", v3(p.rpy_integral_limit)},
           {"fallback_max_duration", num(p.fallback_max_duration)},
           {"max_abs_pitch", num(p.max_abs_pitch)},
           {"grounded_below_alpha", num(p.grounded_below_alpha)},
           {"grounded_posture_rate", num(p.grounded_posture_rate)},
           {"qp", [&](const YAML::Node& n, const std::string& f) {
              L.map(n, f,
                    {{"max_iterations", integer(p.qp.max_iterations)},
                     {"eps_abs", num(p.qp.eps_abs)},
                     {"eps_rel", num(p.qp.eps_rel)},
                     {"warm_start_margin", num(p.qp.warm_start_margin)},
                     {"scaling_iterations", integer(p.qp.scaling_iterations)},
                     {"max_refinement_steps", integer(p.qp.max_refinement_steps)},
                     {"warm_start_active_set", boolean(p.qp.warm_start_active_set)}});
            }}});
  }
}

}  // namespace

MpcParameters loadMpcParameters(const std::string& yaml_file) {
  MpcParameters p;
  std::string jets_file;
  applyMpcYaml(yaml_file, p, jets_file, 0);
  if (jets_file.empty())
    throw std::runtime_error(yaml_file + ": field 'jets_file' is required (the turbine model YAML)");
  try {
    p.jets = jet_model::loadJetModelParameters(jets_file);
  } catch (const std::exception& e) {
    throw std::runtime_error(yaml_file + ": field 'jets_file': " + e.what());
  }
  try {
    validate(p);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(yaml_file + ": " + e.what());
  }
  return p;
}

}  // namespace ironflight::flight_control
