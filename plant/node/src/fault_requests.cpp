#include "ironflight/plant_node/fault_requests.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace ironflight::plant_node {

namespace {
std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

double number(const std::string& field, const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(v)) throw std::invalid_argument("");
    return v;
  } catch (const std::exception&) {
    throw std::invalid_argument("fault " + field + ": '" + text + "' is not a finite number");
  }
}

// "jet/2" -> "jet_2" (the message's documented form); the plant's own names pass.
std::string plantTarget(const std::string& target) {
  std::string t = trim(target);
  if (t.empty()) throw std::invalid_argument("fault target is empty");
  const auto slash = t.find('/');
  if (slash != std::string::npos) t[slash] = '_';
  return t;
}
}  // namespace

plant::FaultRequest makeFaultRequest(const std::string& target, const std::string& kind_name, double start_time,
                                     double duration, double magnitude) {
  plant::FaultRequest f;
  f.target = plantTarget(target);
  const std::string kind = trim(kind_name);
  if (!std::isfinite(start_time) || start_time < 0.0)
    throw std::invalid_argument("fault start time must be >= 0 s (got " + std::to_string(start_time) + ")");
  if (!std::isfinite(duration) || duration < 0.0)
    throw std::invalid_argument("fault duration must be >= 0 s, 0 = permanent (got " + std::to_string(duration) + ")");
  if (!std::isfinite(magnitude)) throw std::invalid_argument("fault magnitude must be finite");
  f.start_time = start_time;
  f.duration = duration;
  f.magnitude = magnitude;
  if (kind == "bias") {
    f.kind = plant::FaultKind::Wrong;  // value + magnitude
  } else if (kind == "scale") {
    f.kind = plant::FaultKind::Wrong;  // value * magnitude
    f.scale = magnitude;
    f.magnitude = 0.0;
  } else if (kind == "gust_x" || kind == "gust_y" || kind == "gust_z") {
    f.kind = plant::FaultKind::Gust;
    f.direction = kind == "gust_x"   ? Eigen::Vector3d::UnitX()
                  : kind == "gust_y" ? Eigen::Vector3d::UnitY()
                                     : Eigen::Vector3d::UnitZ();
  } else {
    try {
      f.kind = plant::faultKindFromString(kind);
    } catch (const std::invalid_argument&) {
      throw std::invalid_argument(
          "unknown fault kind '" + kind +
          "' (off, stuck, garbage, wrong, bias, scale, delayed, intermittent, flameout, stuck_throttle, thrust_loss, "
          "start_failure, gust, gust_x, gust_y, gust_z, snag, slow, slow_spool)");
    }
  }
  return f;
}

plant::FaultRequest faultFromSpec(const std::string& spec) {
  std::vector<std::string> fields;
  std::stringstream ss(spec);
  std::string field;
  while (std::getline(ss, field, ':')) fields.push_back(trim(field));
  if (!spec.empty() && spec.back() == ':') fields.push_back("");
  if (fields.size() < 3 || fields.size() > 5)
    throw std::invalid_argument("fault '" + spec + "': expected target:kind:start[:duration[:magnitude]]");
  const double start = number("start", fields[2]);
  const double duration = fields.size() > 3 ? number("duration", fields[3]) : 0.0;
  const double magnitude = fields.size() > 4 ? number("magnitude", fields[4]) : 0.0;
  return makeFaultRequest(fields[0], fields[1], start, duration, magnitude);
}

plant::FaultRequest faultFromYaml(const YAML::Node& node) {
  if (node.IsScalar()) return faultFromSpec(node.Scalar());
  if (!node.IsMap())
    throw std::invalid_argument("a fault is a string \"target:kind:start[:duration[:magnitude]]\" or a map");
  auto scalar = [&](const char* key) -> std::string {
    const YAML::Node v = node[key];
    if (!v.IsScalar()) throw std::invalid_argument(std::string("fault field '") + key + "' must be a scalar");
    return v.Scalar();
  };
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    static const char* known[] = {"target", "kind", "start", "duration", "magnitude", "scale", "direction"};
    bool ok = false;
    for (const char* k : known) ok = ok || key == k;
    if (!ok)
      throw std::invalid_argument("unknown fault field '" + key +
                                  "' (target, kind, start, duration, magnitude, scale, direction)");
  }
  for (const char* required : {"target", "kind", "start"})
    if (!node[required]) throw std::invalid_argument(std::string("fault: missing field '") + required + "'");
  plant::FaultRequest f = makeFaultRequest(scalar("target"), scalar("kind"), number("start", scalar("start")),
                                           node["duration"] ? number("duration", scalar("duration")) : 0.0,
                                           node["magnitude"] ? number("magnitude", scalar("magnitude")) : 0.0);
  if (node["scale"]) f.scale = number("scale", scalar("scale"));
  if (node["direction"]) {
    const YAML::Node d = node["direction"];
    if (!d.IsSequence() || d.size() != 3) throw std::invalid_argument("fault field 'direction' must be [x, y, z]");
    for (int i = 0; i < 3; ++i) {
      if (!d[i].IsScalar()) throw std::invalid_argument("fault field 'direction' must be [x, y, z]");
      f.direction[i] = number("direction", d[i].Scalar());
    }
  }
  return f;
}

plant::FaultRequest faultFromMessage(const ironflight_msgs::msg::FaultInjection& m) {
  const double start = static_cast<double>(m.start_time().sec()) + 1e-9 * m.start_time().nanosec();
  const double duration = static_cast<double>(m.duration().sec()) + 1e-9 * m.duration().nanosec();
  return makeFaultRequest(m.target(), m.kind(), start, duration, m.magnitude());
}

std::string describe(const plant::FaultRequest& f) {
  std::ostringstream o;
  o << f.target << " " << plant::toString(f.kind) << " at " << f.start_time << " s";
  if (f.duration > 0.0) o << " for " << f.duration << " s";
  else o << " (permanent)";
  if (f.magnitude != 0.0) o << ", magnitude " << f.magnitude;
  if (f.scale != 1.0) o << ", scale " << f.scale;
  return o.str();
}

}  // namespace ironflight::plant_node
