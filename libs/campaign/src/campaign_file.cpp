#include "ironflight/campaign/campaign_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <set>

#include "ironflight/campaign/figures.hpp"
#include "ironflight/config/yaml_reader.hpp"

namespace ironflight::campaign {
namespace fs = std::filesystem;
using Reader = config::YamlReader<CampaignError>;

namespace {

const std::set<std::string> kTextParameters = {"fault", "fault.phase", "robot.payload_link"};
const std::set<std::string> kPhases = {"takeoff", "climb", "hover"};

// A time-constant scale: the plant's slow_spool fault, which only slows a turbine down (>= 1).
bool slowsOnly(const std::string& name) { return name.find("time_constant_scale") != std::string::npos; }

// A uniform double in [0, 1) from the top 53 bits: the same on every standard library (unlike std::*_distribution).
double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// The value at fraction `u` in [0, 1) of a parameter's range or list.
Value valueAt(const ParameterSpec& p, double u) {
  if (!p.is_range) {
    const auto k = static_cast<std::size_t>(std::floor(u * static_cast<double>(p.values.size())));
    return p.values[std::min(k, p.values.size() - 1)];
  }
  if (p.integer) {
    const double v = p.min + std::floor(u * (p.max - p.min + 1.0));
    return Value::of(std::min(v, p.max));
  }
  return Value::of(p.min + u * (p.max - p.min));
}

// The grid points of one parameter.
std::vector<Value> gridPoints(const ParameterSpec& p) {
  if (!p.is_range) return p.values;
  std::vector<Value> out;
  for (int i = 0; i < p.steps; ++i) {
    double v = p.steps == 1 ? p.min : p.min + (p.max - p.min) * i / (p.steps - 1);
    if (p.integer) v = std::round(v);
    out.push_back(Value::of(v));
  }
  return out;
}

Value readValue(const Reader& r, const YAML::Node& n, const ParameterSpec& p) {
  if (!n.IsScalar()) r.fail(n, "values of '" + p.name + "' must be scalars");
  if (kTextParameters.count(p.name)) return Value::of(n.as<std::string>());
  const double v = r.number(n, p.name);
  if (p.integer && v != std::floor(v)) r.fail(n, "'" + p.name + "' takes whole numbers");
  return Value::of(v);
}

ParameterSpec readParameter(const Reader& r, const std::string& name, const YAML::Node& key, const YAML::Node& n,
                            SampleMethod method) {
  const auto& known = knownParameters();
  if (std::find(known.begin(), known.end(), name) == known.end()) {
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    r.fail(key, "unknown parameter '" + name + "' (known: " + list + ")");
  }
  ParameterSpec p;
  p.name = name;
  p.line = key.Mark().line + 1;
  p.integer = name == "seed";
  r.allowOnly(n, "parameter '" + name + "'", {"min", "max", "steps", "values"});
  if (n["values"]) {
    if (n["min"] || n["max"] || n["steps"]) r.fail(n, "parameter '" + name + "': either min/max or values, not both");
    const YAML::Node list = n["values"];
    if (!list.IsSequence() || list.size() == 0) r.fail(list, "'" + name + ".values' must be a non-empty list");
    for (const auto& e : list) {
      p.values.push_back(readValue(r, e, p));
      if (slowsOnly(name) && p.values.back().number < 1.0)
        r.fail(e, "'" + name + "' must be at least 1 (the plant's slow_spool only slows a turbine)");
    }
    return p;
  }
  if (kTextParameters.count(name)) r.fail(n, "parameter '" + name + "' takes a 'values:' list of names");
  p.is_range = true;
  p.min = r.number(r.need(n, "min", "parameter '" + name + "'"), name + ".min");
  p.max = r.number(r.need(n, "max", "parameter '" + name + "'"), name + ".max");
  if (!(p.min <= p.max)) r.fail(n, "parameter '" + name + "': min must not exceed max");
  if (slowsOnly(name) && p.min < 1.0)
    r.fail(n["min"], "'" + name + "' must be at least 1 (the plant's slow_spool only slows a turbine)");
  if (p.integer && (p.min != std::floor(p.min) || p.max != std::floor(p.max)))
    r.fail(n, "parameter '" + name + "' takes whole numbers");
  if (n["steps"]) {
    p.steps = r.as<int>(n["steps"], name + ".steps", "a whole number");
    if (p.steps < 1) r.fail(n["steps"], "'" + name + ".steps' must be at least 1");
  } else if (p.integer) {
    p.steps = static_cast<int>(p.max - p.min + 1.0);
  } else if (method == SampleMethod::Grid) {
    r.fail(n, "parameter '" + name + "': a grid needs 'steps' for a range");
  }
  return p;
}

FaultSpec readFault(const Reader& r, const std::string& name, const YAML::Node& n) {
  const std::string what = "fault '" + name + "'";
  r.allowOnly(n, what, {"target", "kind", "magnitude", "duration", "expect", "rules", "timeout"});
  FaultSpec f;
  f.name = name;
  f.line = n.Mark().line + 1;
  f.target = r.str(n, "target", what, true);
  f.kind = r.str(n, "kind", what, true);
  f.magnitude = r.num(n, "magnitude", 0.0);
  f.duration = r.num(n, "duration", 0.0);
  f.expect = r.str(n, "expect", what, true);
  if (f.expect != "land" && f.expect != "jets_shutdown")
    r.fail(n["expect"], what + ": 'expect' must be land or jets_shutdown");
  f.rules = r.list(n, "rules");
  f.timeout = r.num(n, "timeout", 0.5);
  if (!(f.timeout > 0.0)) r.fail(n["timeout"], what + ": 'timeout' must be positive");
  return f;
}

}  // namespace

const std::vector<std::string>& knownParameters() {
  static const std::vector<std::string> names = {
      "seed",
      "wind.steady_force_x",
      "wind.steady_force_y",
      "wind.steady_force_z",
      "wind.gust_std",
      "robot.mass_offset",
      "robot.payload_link",
      "robot.inertia_scale",
      "jets.thrust_gain",
      "jet_0.thrust_gain",
      "jet_1.thrust_gain",
      "jet_2.thrust_gain",
      "jet_3.thrust_gain",
      "jets.time_constant_scale",
      "jet_0.time_constant_scale",
      "jet_1.time_constant_scale",
      "jet_2.time_constant_scale",
      "jet_3.time_constant_scale",
      "sensors.noise_scale",
      "sensors.camera_latency",
      "fault",
      "fault.phase",
      "fault.onset",
  };
  return names;
}

CampaignFile loadCampaignFile(const std::string& path) {
  const Reader r{path};
  const YAML::Node root = r.load();
  if (!root.IsMap()) r.fail(root, "a campaign file is a mapping (name, base, samples, parameters, figures)");
  r.allowOnly(root, "the campaign",
              {"name", "description", "base", "samples", "parameters", "figures", "faults", "timeout"});
  CampaignFile c;
  c.file = path;
  c.name = r.str(root, "name", "the campaign", true);
  if (c.name.empty() ||
      c.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") != std::string::npos)
    r.fail(root["name"], "'name' must be letters, digits, '_' or '-' (it names the campaign's folder)");
  const std::string base = r.str(root, "base", "the campaign", true);
  fs::path base_path = fs::path(base).is_absolute() ? fs::path(base) : fs::path(path).parent_path() / base;
  if (!fs::is_regular_file(base_path))
    r.fail(root["base"], "base launch config '" + base_path.string() + "' not found");
  c.base = fs::absolute(base_path).lexically_normal().string();
  c.timeout_s = r.num(root, "timeout", 600.0);
  if (!(c.timeout_s > 0.0)) r.fail(root["timeout"], "'timeout' must be positive (wall seconds per sample)");

  const YAML::Node samples = r.need(root, "samples", "the campaign");
  r.allowOnly(samples, "samples", {"count", "method", "seed"});
  const std::string method = r.str(samples, "method", "samples", true);
  if (method == "grid") c.method = SampleMethod::Grid;
  else if (method == "random") c.method = SampleMethod::Random;
  else if (method == "latin_hypercube") c.method = SampleMethod::LatinHypercube;
  else r.fail(samples["method"], "unknown sampling method '" + method + "' (grid, random, latin_hypercube)");
  if (samples["count"]) {
    c.count = r.as<int>(samples["count"], "samples.count", "a whole number");
    if (c.count < 1) r.fail(samples["count"], "'samples.count' must be at least 1");
  } else if (c.method != SampleMethod::Grid) {
    r.fail(samples, "samples needs 'count' (random and latin_hypercube)");
  }
  if (samples["seed"]) c.seed = r.as<std::uint64_t>(samples["seed"], "samples.seed", "a non-negative whole number");

  if (root["faults"]) {
    const YAML::Node faults = root["faults"];
    if (!faults.IsMap()) r.fail(faults, "'faults' must be a mapping from fault names to fault steps");
    for (const auto& kv : faults) {
      const std::string name = kv.first.as<std::string>();
      c.faults[name] = readFault(r, name, kv.second);
    }
  }

  const YAML::Node params = r.need(root, "parameters", "the campaign");
  if (!params.IsMap() || params.size() == 0) r.fail(params, "'parameters' must be a non-empty mapping");
  for (const auto& kv : params) {
    ParameterSpec p = readParameter(r, kv.first.as<std::string>(), kv.first, kv.second, c.method);
    if (p.name == "fault")
      for (std::size_t i = 0; i < p.values.size(); ++i)
        if (!c.faults.count(p.values[i].text))
          r.fail(kv.second["values"][i], "fault '" + p.values[i].text + "' is not in the campaign's 'faults:'");
    if (p.name == "fault.phase")
      for (std::size_t i = 0; i < p.values.size(); ++i)
        if (!kPhases.count(p.values[i].text))
          r.fail(kv.second["values"][i], "unknown phase '" + p.values[i].text + "' (takeoff, climb, hover)");
    c.parameters.push_back(std::move(p));
  }
  const auto has = [&](const std::string& n) {
    return std::any_of(c.parameters.begin(), c.parameters.end(), [&](const ParameterSpec& p) { return p.name == n; });
  };
  if ((has("fault.phase") || has("fault.onset")) && !has("fault"))
    r.fail(params, "'fault.phase' and 'fault.onset' need a 'fault' parameter");

  if (c.method == SampleMethod::Grid) {
    long long product = 1;
    for (const auto& p : c.parameters) {
      product *= static_cast<long long>(p.is_range ? p.steps : p.values.size());
      if (product > 1000000) r.fail(params, "the grid has more than 1000000 points");
    }
    if (samples["count"] && c.count != product)
      r.fail(samples["count"], "'samples.count' is " + std::to_string(c.count) + " but the grid has " +
                                   std::to_string(product) + " points (leave it out for a grid)");
    c.count = static_cast<int>(product);
  }

  const YAML::Node figures = r.need(root, "figures", "the campaign");
  if (!figures.IsSequence()) r.fail(figures, "'figures' must be a list of summary keys");
  const auto& known = knownFigures();
  for (const auto& f : figures) {
    const std::string name = r.scalar(f, "figures[]");
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      r.fail(f, "unknown figure '" + name + "' (known: " + list + ")");
    }
    c.figures.push_back(name);
  }
  return c;
}

std::string sampleName(int index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "s%05d", index);
  return buf;
}

std::vector<Sample> expandSamples(const CampaignFile& c) {
  std::vector<Sample> out(static_cast<std::size_t>(c.count));
  for (int i = 0; i < c.count; ++i) {
    out[i].index = i;
    out[i].name = sampleName(i);
  }
  std::mt19937_64 rng(c.seed);
  switch (c.method) {
    case SampleMethod::Grid: {
      // Odometer order: the last parameter varies fastest.
      std::vector<std::vector<Value>> points;
      for (const auto& p : c.parameters) points.push_back(gridPoints(p));
      for (int i = 0; i < c.count; ++i) {
        long long rest = i;
        for (std::size_t k = points.size(); k-- > 0;) {
          const auto n = static_cast<long long>(points[k].size());
          out[i].parameters[c.parameters[k].name] = points[k][static_cast<std::size_t>(rest % n)];
          rest /= n;
        }
      }
      break;
    }
    case SampleMethod::Random:
      for (int i = 0; i < c.count; ++i)
        for (const auto& p : c.parameters) out[i].parameters[p.name] = valueAt(p, unit(rng));
      break;
    case SampleMethod::LatinHypercube:
      // Each parameter: one sample per stratum [k/n, (k+1)/n), strata shuffled (Fisher-Yates) per parameter.
      for (const auto& p : c.parameters) {
        std::vector<int> strata(static_cast<std::size_t>(c.count));
        for (int k = 0; k < c.count; ++k) strata[k] = k;
        for (int k = c.count - 1; k > 0; --k) {
          const int j = static_cast<int>(std::floor(unit(rng) * (k + 1)));
          std::swap(strata[k], strata[std::min(j, k)]);
        }
        for (int i = 0; i < c.count; ++i) {
          const double u = (strata[i] + unit(rng)) / c.count;
          out[i].parameters[p.name] = valueAt(p, std::min(u, std::nextafter(1.0, 0.0)));
        }
      }
      break;
  }
  return out;
}

YAML::Node valueNode(const Value& v) {
  if (v.is_text) return YAML::Node(v.text);
  if (v.number == std::floor(v.number) && std::fabs(v.number) < 9e15)
    return YAML::Node(static_cast<long long>(v.number));
  return YAML::Node(v.number);
}

std::string samplesToYaml(const std::string& campaign_name, const std::vector<Sample>& samples) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap << YAML::Key << "campaign" << YAML::Value << campaign_name;
  out << YAML::Key << "samples" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : samples) {
    out << YAML::BeginMap << YAML::Key << "index" << YAML::Value << s.index << YAML::Key << "name" << YAML::Value
        << s.name << YAML::Key << "parameters" << YAML::Value << YAML::Flow << YAML::BeginMap;
    for (const auto& [k, v] : s.parameters) out << YAML::Key << k << YAML::Value << valueNode(v);
    out << YAML::EndMap << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

ParameterMap readParameterMap(const std::string& file, const YAML::Node& n) {
  const Reader r{file};
  if (!n.IsMap()) r.fail(n, "'parameters' must be a mapping");
  ParameterMap m;
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (!kv.second.IsScalar()) r.fail(kv.second, "parameter '" + k + "' must be a number or a string");
    if (kTextParameters.count(k)) m[k] = Value::of(kv.second.as<std::string>());
    else m[k] = Value::of(r.number(kv.second, k));
  }
  return m;
}

std::vector<Sample> loadSamplesYaml(const std::string& path) {
  const Reader r{path};
  const YAML::Node root = r.load();
  const YAML::Node list = r.need(root, "samples", "samples.yaml");
  if (!list.IsSequence()) r.fail(list, "'samples' must be a list");
  std::vector<Sample> out;
  for (const auto& e : list) {
    Sample s;
    s.index = r.as<int>(r.need(e, "index", "a sample"), "index", "a whole number");
    s.name = r.str(e, "name", "a sample", true);
    s.parameters = readParameterMap(path, r.need(e, "parameters", "a sample"));
    if (s.index != static_cast<int>(out.size()))
      r.fail(e, "samples out of order: expected index " + std::to_string(out.size()));
    out.push_back(std::move(s));
  }
  return out;
}

std::pair<int, int> chunkRange(int n, int k, int m) {
  if (m < 1 || k < 0 || k >= m) throw std::invalid_argument("chunk " + std::to_string(k) + " of " + std::to_string(m));
  const auto first = static_cast<int>(static_cast<long long>(k) * n / m);
  const auto last = static_cast<int>(static_cast<long long>(k + 1) * n / m);
  return {first, last};
}

}  // namespace ironflight::campaign
