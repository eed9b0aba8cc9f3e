#include "ironflight/plant/plant_parameters.hpp"

#include "ironflight/config/yaml_reader.hpp"

#include <filesystem>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace ironflight::plant {

namespace {

// What a value of type T must be, for the error message.
template <class T>
const char* expectedValue() {
  if constexpr (std::is_same_v<T, bool>) return "true or false";
  else if constexpr (std::is_integral_v<T>) return "an integer";
  else if constexpr (std::is_floating_point_v<T>) return "a number";
  else if constexpr (std::is_same_v<T, std::string>) return "a string";
  else return "a list";
}

// The project's reader with the plant file's shapes: dotted paths built from
// a prefix, 3-vectors, noise groups and paths beside the file.
struct Reader : config::YamlReader<> {
  using config::YamlReader<>::fail;
  [[noreturn]] void fail(const YAML::Node& node, const std::string& field, const std::string& what) const {
    fail(node, "'" + field + "' " + what);
  }

  template <class T>
  void get(const YAML::Node& parent, const std::string& key, const std::string& path, T& out) const {
    read(parent, key, path + key, out, expectedValue<T>());
  }

  void vec3(const YAML::Node& parent, const std::string& key, const std::string& path, Eigen::Vector3d& out) const {
    const YAML::Node node = parent[key];
    if (!node.IsDefined() || node.IsNull()) return;
    const std::vector<double> v = numbers(node, path + key, 3);
    out = Eigen::Vector3d(v[0], v[1], v[2]);
  }

  void noise(const YAML::Node& parent, const std::string& key, const std::string& path, NoiseParameters3& out) const {
    const YAML::Node node = parent[key];
    if (!node.IsDefined()) return;
    const std::string p = path + key + ".";
    get(node, "white_std", p, out.white_std);
    get(node, "bias_std", p, out.bias_std);
    get(node, "vibration_std_per_newton", p, out.vibration_std_per_newton);
  }

  std::string resolve(const std::string& path) const {
    if (path.empty() || std::filesystem::path(path).is_absolute()) return path;
    return (std::filesystem::path(file).parent_path() / path).lexically_normal().string();
  }
};

}  // namespace

PlantParameters loadPlantParameters(const std::string& yaml_file) {
  const Reader r{{yaml_file}};
  const YAML::Node root = r.load();
  PlantParameters p;
  r.get(root, "urdf_file", "", p.urdf_file);
  if (p.urdf_file.empty()) r.fail(root, "urdf_file", "is missing");
  p.urdf_file = r.resolve(p.urdf_file);
  r.get(root, "root_link", "", p.root_link);
  r.get(root, "gravity", "", p.gravity);
  r.get(root, "integration_step", "", p.integration_step);
  r.get(root, "seed", "", p.seed);

  if (const auto n = root["initial"]; n.IsDefined()) {
    r.vec3(n, "base_position", "initial.", p.initial.base_position);
    r.vec3(n, "base_rpy", "initial.", p.initial.base_rpy);
    r.get(n, "place_on_ground", "initial.", p.initial.place_on_ground);
    r.get(n, "joint_positions", "initial.", p.initial.joint_positions);
  }
  if (const auto n = root["joint_control"]; n.IsDefined()) {
    auto& j = p.joint_control;
    const std::string s = "joint_control.";
    r.get(n, "rate", s, j.rate);
    r.get(n, "natural_frequency", s, j.natural_frequency);
    r.get(n, "damping_ratio", s, j.damping_ratio);
    r.get(n, "min_stiffness", s, j.min_stiffness);
    r.get(n, "max_natural_frequency", s, j.max_natural_frequency);
    r.get(n, "max_effort", s, j.max_effort);
    r.get(n, "max_velocity", s, j.max_velocity);
    r.get(n, "limit_stiffness", s, j.limit_stiffness);
    r.get(n, "limit_damping", s, j.limit_damping);
    r.get(n, "locked_joints", s, j.locked_joints);
  }
  if (const auto n = root["jets"]; n.IsDefined()) {
    auto& j = p.jets;
    const std::string s = "jets.";
    r.get(n, "model_file", s, j.model_file);
    if (!j.model_file.empty()) {
      j.model_file = r.resolve(j.model_file);
      try {
        j.model = jet_model::loadJetModelParameters(j.model_file);
      } catch (const std::exception& e) {
        r.fail(n["model_file"], "jets.model_file", std::string("cannot be loaded: ") + e.what());
      }
    }
    r.get(n, "controller_rate", s, j.controller_rate);
    r.get(n, "startup_time", s, j.startup_time);
    r.get(n, "shutdown_time_constant", s, j.shutdown_time_constant);
    r.get(n, "flameout_time_constant", s, j.flameout_time_constant);
    r.get(n, "start_failure_time", s, j.start_failure_time);
    r.get(n, "start_running", s, j.start_running);
    r.get(n, "command_loss_idle_after", s, j.command_loss_idle_after);
    r.get(n, "command_loss_off_after", s, j.command_loss_off_after);
    const auto list = n["jets"];
    if (list.IsDefined() && !list.IsSequence()) r.fail(list, "jets.jets", "must be a list");
    for (size_t i = 0; list.IsDefined() && i < list.size(); ++i) {
      const std::string f = "jets.jets[" + std::to_string(i) + "].";
      JetParameters jet;
      r.get(list[i], "frame", f, jet.frame);
      if (jet.frame.empty()) r.fail(list[i], f + "frame", "is missing");
      r.get(list[i], "ft_frame", f, jet.ft_frame);
      r.get(list[i], "turbine_link", f, jet.turbine_link);
      r.get(list[i], "thrust_gain", f, jet.thrust_gain);
      j.jets.push_back(jet);
    }
    if (!j.jets.empty() && j.model_file.empty())
      r.fail(n, "jets.model_file", "is missing (needed when jets are listed)");
  }
  if (const auto n = root["contact"]; n.IsDefined()) {
    auto& c = p.contact;
    const std::string s = "contact.";
    r.get(n, "sphere_radius", s, c.sphere_radius);
    r.get(n, "stiffness", s, c.stiffness);
    r.get(n, "dissipation", s, c.dissipation);
    r.get(n, "static_friction", s, c.static_friction);
    r.get(n, "dynamic_friction", s, c.dynamic_friction);
    r.get(n, "tangential_stiffness", s, c.tangential_stiffness);
    r.get(n, "tangential_damping", s, c.tangential_damping);
    r.get(n, "ground_height", s, c.ground_height);
    const auto feet = n["feet"];
    for (size_t i = 0; feet.IsDefined() && i < feet.size(); ++i) {
      const std::string f = "contact.feet[" + std::to_string(i) + "].";
      FootParameters foot;
      r.get(feet[i], "name", f, foot.name);
      const auto points = feet[i]["points"];
      if (!points.IsDefined() || !points.IsSequence()) r.fail(feet[i], f + "points", "must be a list");
      for (size_t k = 0; k < points.size(); ++k) {
        ContactPoint pt;
        const std::string pf = f + "points[" + std::to_string(k) + "].";
        r.get(points[k], "frame", pf, pt.frame);
        if (pt.frame.empty()) r.fail(points[k], pf + "frame", "is missing");
        r.vec3(points[k], "offset", pf, pt.offset);
        foot.points.push_back(pt);
      }
      c.feet.push_back(foot);
    }
  }
  if (const auto list = root["cables"]; list.IsDefined()) {
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string f = "cables[" + std::to_string(i) + "].";
      CableParameters c;
      r.get(list[i], "name", f, c.name);
      r.vec3(list[i], "anchor", f, c.anchor);
      r.get(list[i], "attach_frame", f, c.attach_frame);
      r.vec3(list[i], "attach_offset", f, c.attach_offset);
      r.get(list[i], "rest_length", f, c.rest_length);
      r.get(list[i], "initial_slack", f, c.initial_slack);
      r.get(list[i], "stiffness", f, c.stiffness);
      r.get(list[i], "damping", f, c.damping);
      r.get(list[i], "anchor_above_attach", f, c.anchor_above_attach);
      p.cables.push_back(c);
    }
  }
  if (const auto n = root["wind"]; n.IsDefined()) {
    auto& w = p.wind;
    const std::string s = "wind.";
    r.get(n, "link", s, w.link);
    r.vec3(n, "steady_force", s, w.steady_force);
    r.get(n, "gust_std", s, w.gust_std);
    r.get(n, "gust_time_constant", s, w.gust_time_constant);
    r.get(n, "vertical_ratio", s, w.vertical_ratio);
    r.get(n, "update_rate", s, w.update_rate);
  }
  if (const auto n = root["sensors"]; n.IsDefined()) {
    auto& sp = p.sensors;
    if (const auto m = n["imu"]; m.IsDefined()) {
      const std::string s = "sensors.imu.";
      r.get(m, "frame", s, sp.imu.frame);
      r.get(m, "rate", s, sp.imu.rate);
      r.noise(m, "gyro", s, sp.imu.gyro);
      r.noise(m, "accelerometer", s, sp.imu.accelerometer);
      r.get(m, "orientation_std", s, sp.imu.orientation_std);
    }
    if (const auto m = n["camera"]; m.IsDefined()) {
      const std::string s = "sensors.camera.";
      r.get(m, "frame", s, sp.camera.frame);
      r.get(m, "rate", s, sp.camera.rate);
      r.get(m, "latency", s, sp.camera.latency);
      r.get(m, "position_std", s, sp.camera.position_std);
      r.get(m, "orientation_std", s, sp.camera.orientation_std);
      r.get(m, "linear_velocity_std", s, sp.camera.linear_velocity_std);
      r.get(m, "angular_velocity_std", s, sp.camera.angular_velocity_std);
    }
    if (const auto m = n["ft"]; m.IsDefined()) {
      r.get(m, "rate", "sensors.ft.", sp.ft.rate);
      r.noise(m, "force", "sensors.ft.", sp.ft.force);
      r.noise(m, "torque", "sensors.ft.", sp.ft.torque);
    }
    if (const auto m = n["joints"]; m.IsDefined()) {
      const std::string s = "sensors.joints.";
      r.get(m, "rate", s, sp.joints.rate);
      r.get(m, "position_std", s, sp.joints.position_std);
      r.get(m, "velocity_std", s, sp.joints.velocity_std);
      r.get(m, "effort_std", s, sp.joints.effort_std);
    }
    if (const auto m = n["rpm"]; m.IsDefined()) {
      r.get(m, "rate", "sensors.rpm.", sp.rpm.rate);
      r.get(m, "std_krpm", "sensors.rpm.", sp.rpm.std_krpm);
    }
  }
  return p;
}

}  // namespace ironflight::plant
