#include "ironflight/campaign/sample_setup.hpp"

#include <tinyxml2.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ironflight/config/yaml_reader.hpp"

namespace ironflight::campaign {
namespace fs = std::filesystem;
using Reader = config::YamlReader<CampaignError>;

namespace {

constexpr int kJets = 4;
const char* const kDefaultPlantConfig = "models/ironflight-mk3/plant.yaml";
const char* const kDefaultModel = "models/ironflight-mk3/ironflight_mk3.urdf";

// A data path as the components resolve it (framework::resolveDataPath): working directory, then $IRONFLIGHT_SOURCE_DIR.
std::string resolveData(const std::string& path) {
  std::error_code ec;
  if (path.empty() || fs::path(path).is_absolute()) return path;
  if (fs::exists(path, ec)) return fs::absolute(path).lexically_normal().string();
  if (const char* root = std::getenv("IRONFLIGHT_SOURCE_DIR")) {
    const fs::path p = fs::path(root) / path;
    if (fs::exists(p, ec)) return p.lexically_normal().string();
  }
  return path;
}

std::string absoluteFrom(const fs::path& dir, const std::string& p) {
  if (p.empty() || fs::path(p).is_absolute()) return p;
  return (dir / p).lexically_normal().string();
}

double number(const ParameterMap& m, const std::string& key, double fallback) {
  const auto it = m.find(key);
  return it == m.end() || it->second.is_text ? fallback : it->second.number;
}

bool has(const ParameterMap& m, const std::string& key) { return m.count(key) > 0; }

void writeText(const fs::path& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw CampaignError("cannot write '" + path.string() + "'");
}

std::string emit(const YAML::Node& n) {
  YAML::Emitter out;
  out << n;
  return std::string(out.c_str()) + "\n";
}

// The node names a component's parameter-file entries may use.
std::vector<std::string> entryNames(const YAML::Node& component) {
  const std::string name =
      component["node_name"] ? component["node_name"].as<std::string>() : component["name"].as<std::string>();
  std::string ns = component["namespace"] ? component["namespace"].as<std::string>() : "";
  if (!ns.empty() && ns.back() == '/') ns.pop_back();
  const std::string fq = ns + "/" + name;
  return {"/**", fq, fq.substr(1)};
}

// The value a component gets for `key`: its inline `parameters`, else the last parameter file entry that sets it.
YAML::Node effectiveParameter(const YAML::Node& component, const std::string& key) {
  if (component["parameters"] && component["parameters"][key]) return component["parameters"][key];
  YAML::Node found(YAML::NodeType::Undefined);
  if (!component["parameter_files"]) return found;
  const auto names = entryNames(component);
  for (const auto& file : component["parameter_files"]) {
    const YAML::Node doc = Reader{file.as<std::string>()}.load();
    for (const auto& entry : doc) {
      const std::string node = entry.first.as<std::string>();
      if (std::find(names.begin(), names.end(), node) == names.end()) continue;
      const YAML::Node p = entry.second["ros__parameters"];
      if (p && p[key]) found = p[key];
    }
  }
  return found;
}

YAML::Node inlineParameters(YAML::Node component) {
  if (!component["parameters"]) component["parameters"] = YAML::Node(YAML::NodeType::Map);
  return component["parameters"];
}

// Multiplies every noise figure (keys containing "std") below `n`.
void scaleNoise(YAML::Node n, double scale) {
  if (!n.IsMap()) return;
  for (auto kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (kv.second.IsMap()) scaleNoise(kv.second, scale);
    else if (kv.second.IsScalar() && k.find("std") != std::string::npos) kv.second = kv.second.as<double>() * scale;
  }
}

bool needsPlantOverlay(const ParameterMap& p) {
  for (const auto& [k, v] : p)
    if (k.rfind("wind.", 0) == 0 || k.rfind("sensors.", 0) == 0 || (k.find("thrust_gain") != std::string::npos))
      return true;
  return false;
}

// plant.yaml with the sample's wind, jet gains and sensor noise; its file paths made absolute.
YAML::Node plantOverlay(const std::string& plant_yaml, const ParameterMap& p) {
  const Reader r{plant_yaml};
  YAML::Node pl = r.load();
  const fs::path dir = fs::path(plant_yaml).parent_path();
  if (pl["urdf_file"]) pl["urdf_file"] = absoluteFrom(dir, pl["urdf_file"].as<std::string>());
  if (pl["jets"] && pl["jets"]["model_file"])
    pl["jets"]["model_file"] = absoluteFrom(dir, pl["jets"]["model_file"].as<std::string>());
  const char* axes[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    const std::string key = std::string("wind.steady_force_") + axes[i];
    if (!has(p, key)) continue;
    YAML::Node f = pl["wind"]["steady_force"];
    if (!f.IsSequence() || f.size() != 3) {
      f = YAML::Node(YAML::NodeType::Sequence);
      for (int k = 0; k < 3; ++k) f.push_back(0.0);
    }
    f[i] = number(p, key, 0.0);
    pl["wind"]["steady_force"] = f;
  }
  if (has(p, "wind.gust_std")) pl["wind"]["gust_std"] = number(p, "wind.gust_std", 0.0);
  const double all_gain = number(p, "jets.thrust_gain", 1.0);
  YAML::Node jets = pl["jets"]["jets"];
  for (int i = 0; i < kJets; ++i) {
    const std::string key = "jet_" + std::to_string(i) + ".thrust_gain";
    if (!has(p, key) && !has(p, "jets.thrust_gain")) continue;
    if (!jets.IsSequence() || static_cast<int>(jets.size()) <= i)
      r.fail(pl["jets"], "the plant has no jet " + std::to_string(i) + " for '" + key + "'");
    const double base = jets[i]["thrust_gain"] ? jets[i]["thrust_gain"].as<double>() : 1.0;
    jets[i]["thrust_gain"] = base * all_gain * number(p, key, 1.0);
  }
  if (has(p, "sensors.noise_scale")) scaleNoise(pl["sensors"], number(p, "sensors.noise_scale", 1.0));
  if (has(p, "sensors.camera_latency")) pl["sensors"]["camera"]["latency"] = number(p, "sensors.camera_latency", 0.0);
  return pl;
}

// The URDF with a payload mass at a link's centre of mass and every link's inertia scaled.
std::string robotModel(const std::string& urdf, const ParameterMap& p) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(urdf.c_str()) != tinyxml2::XML_SUCCESS)
    throw CampaignError(urdf + ": cannot be read as a URDF (" + std::string(doc.ErrorStr()) + ")");
  tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) throw CampaignError(urdf + ": no <robot> element");
  const double offset = number(p, "robot.mass_offset", 0.0);
  const std::string payload_link =
      has(p, "robot.payload_link") ? p.at("robot.payload_link").text : std::string("chest");
  const double inertia_scale = number(p, "robot.inertia_scale", 1.0);
  bool payload_done = !has(p, "robot.mass_offset");
  for (auto* link = robot->FirstChildElement("link"); link; link = link->NextSiblingElement("link")) {
    auto* inertial = link->FirstChildElement("inertial");
    if (!inertial) continue;
    const char* name = link->Attribute("name");
    if (auto* inertia = inertial->FirstChildElement("inertia"); inertia && inertia_scale != 1.0)
      for (const char* a : {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"})
        inertia->SetAttribute(a, inertia->DoubleAttribute(a) * inertia_scale);
    if (name && payload_link == name && has(p, "robot.mass_offset")) {
      auto* mass = inertial->FirstChildElement("mass");
      if (!mass) throw CampaignError(urdf + ": link '" + payload_link + "' has no <mass> for robot.mass_offset");
      const double m = mass->DoubleAttribute("value") + offset;
      if (!(m > 0.0))
        throw CampaignError("robot.mass_offset " + std::to_string(offset) + " leaves link '" + payload_link +
                            "' without mass");
      mass->SetAttribute("value", m);
      payload_done = true;
    }
  }
  if (!payload_done)
    throw CampaignError(urdf + ": no link '" + payload_link + "' with an <inertial> for robot.mass_offset");
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

double flightParameter(const Reader& r, const YAML::Node& fc, const std::string& key, bool required) {
  const YAML::Node n = effectiveParameter(fc, key);
  if (!n.IsDefined()) {
    if (required) r.fail(fc, "the flight controller must set '" + key + "' for the campaign's fault phases");
    return 0.0;
  }
  return r.number(n, key);
}

// Seconds after the flight controller's activation at which `phase` starts (its takeoff, climb and square durations).
double phaseStart(const Reader& r, const YAML::Node& fc, const std::string& phase) {
  if (phase == "takeoff") return 0.0;
  const double takeoff = flightParameter(r, fc, "takeoff_duration", true);
  if (phase == "climb") return takeoff;
  const double climb = flightParameter(r, fc, "climb_duration", true);
  const double square = flightParameter(r, fc, "square_side", false) > 0.0
                            ? 4.0 * flightParameter(r, fc, "square_leg_duration", true)
                            : 0.0;
  return takeoff + climb + square;
}

// The default onset of a fault in each phase (s after the phase starts), as the fault matrix's cells.
double defaultOnset(const std::string& phase) { return phase == "takeoff" ? 5.0 : phase == "climb" ? 2.0 : 1.0; }

void applyFault(const Reader& r, YAML::Node root, const CampaignFile& c, const ParameterMap& p) {
  const FaultSpec& f = c.faults.at(p.at("fault").text);
  YAML::Node steps = root["mission"]["steps"];
  if (!steps || !steps.IsSequence())
    r.fail(root, "the base has no mission steps: a 'fault' parameter needs a mission with a fault step");
  std::size_t fi = steps.size();
  for (std::size_t i = 0; i < steps.size(); ++i)
    if (steps[i]["fault"]) {
      fi = i;
      break;
    }
  if (fi == steps.size()) r.fail(steps, "the base's mission has no fault step for the campaign's 'fault' parameter");
  YAML::Node fault(YAML::NodeType::Map);
  fault["fault"] = f.target;
  fault["kind"] = f.kind;
  if (f.magnitude != 0.0) fault["magnitude"] = f.magnitude;
  if (f.duration != 0.0) fault["duration"] = f.duration;
  fault.SetStyle(YAML::EmitterStyle::Flow);
  steps[fi] = fault;
  YAML::Node expect(YAML::NodeType::Map);
  expect["expect"] = f.expect;
  if (!f.rules.empty()) expect["rules"] = f.rules;
  expect["timeout"] = f.timeout;
  expect.SetStyle(YAML::EmitterStyle::Flow);
  if (fi + 1 < steps.size() && steps[fi + 1]["expect"]) {
    steps[fi + 1] = expect;
  } else {
    // Rebuild the list with the expect step right after the fault.
    YAML::Node rebuilt(YAML::NodeType::Sequence);
    for (std::size_t i = 0; i < steps.size(); ++i) {
      rebuilt.push_back(steps[i]);
      if (i == fi) rebuilt.push_back(expect);
    }
    root["mission"]["steps"] = rebuilt;
    steps = root["mission"]["steps"];
  }
  if (!has(p, "fault.phase") && !has(p, "fault.onset")) return;
  if (fi == 0 || !steps[fi - 1]["wait"] || steps[fi - 1]["wait"].as<std::string>() != "time")
    r.fail(steps[fi], "fault.phase / fault.onset need a 'wait: time' step right before the base's fault step");
  std::size_t fc_index = root["components"].size();
  for (std::size_t i = 0; i < root["components"].size(); ++i) {
    const YAML::Node comp = root["components"][i];
    if (comp["type"] && comp["type"].as<std::string>() == "ironflight/FlightController") fc_index = i;
  }
  if (fc_index == root["components"].size())
    r.fail(root["components"], "fault.phase needs a flight controller (ironflight/FlightController) in the base");
  const YAML::Node fc = root["components"][fc_index];
  const std::string phase = has(p, "fault.phase") ? p.at("fault.phase").text : std::string("takeoff");
  const double onset = number(p, "fault.onset", defaultOnset(phase));
  steps[fi - 1]["timeout"] = phaseStart(r, fc, phase) + onset;
}

}  // namespace

std::string writeSampleRun(const CampaignFile& c, const Sample& sample, const std::string& sample_dir) {
  const Reader r{c.base};
  YAML::Node root = r.load();
  const fs::path base_dir = fs::path(c.base).parent_path();
  const fs::path out_dir = fs::absolute(sample_dir);
  fs::create_directories(out_dir);
  const ParameterMap& p = sample.parameters;

  // Loopback only: the runner's ROS_DOMAIN_ID and the launcher's default network (127.0.0.1 and shared memory).
  if (root["ros"] && root["ros"]["domain_id"]) root["ros"].remove("domain_id");
  if (root["network"]) {
    root["network"].remove("interfaces");
    root["network"].remove("peers");
  }
  if (root["processes"])
    for (auto proc : root["processes"]) {
      if (proc["network_namespace"])
        r.fail(proc["network_namespace"], "campaign samples run on loopback: the base may not use network namespaces");
      proc.remove("interfaces");
      proc.remove("peers");
    }
  if (!root["components"] || !root["components"].IsSequence()) r.fail(root, "the base has no components");
  for (auto comp : root["components"])
    if (comp["parameter_files"]) {
      YAML::Node files(YAML::NodeType::Sequence);
      for (const auto& f : comp["parameter_files"]) files.push_back(absoluteFrom(base_dir, f.as<std::string>()));
      comp["parameter_files"] = files;
    }

  std::size_t plant_index = root["components"].size();
  for (std::size_t i = 0; i < root["components"].size(); ++i) {
    const YAML::Node comp = root["components"][i];
    if (comp["type"] && comp["type"].as<std::string>() == "ironflight/Plant") plant_index = i;
  }
  const bool have_plant = plant_index < root["components"].size();
  YAML::Node plant = have_plant ? root["components"][plant_index] : YAML::Node(YAML::NodeType::Map);
  const bool robot = has(p, "robot.mass_offset") || has(p, "robot.inertia_scale");
  bool time_constants = false;
  for (const auto& [k, v] : p) time_constants |= k.find("time_constant_scale") != std::string::npos;
  if (!have_plant && (needsPlantOverlay(p) || robot || time_constants || has(p, "seed")))
    r.fail(root["components"], "the base has no plant (ironflight/Plant) for the campaign's parameters");

  if (has(p, "seed")) inlineParameters(plant)["seed"] = static_cast<long long>(number(p, "seed", 1));

  std::string plant_yaml;
  {
    const YAML::Node n = effectiveParameter(plant, "plant_config");
    plant_yaml = resolveData(n.IsDefined() ? n.as<std::string>() : kDefaultPlantConfig);
  }
  if (needsPlantOverlay(p)) {
    const fs::path overlay = out_dir / "plant.yaml";
    writeText(overlay, "# plant parameters of campaign sample " + sample.name + " (from " + plant_yaml + ")\n" +
                           emit(plantOverlay(plant_yaml, p)));
    inlineParameters(plant)["plant_config"] = overlay.string();
  }
  if (robot) {
    const YAML::Node n = effectiveParameter(plant, "model");
    std::string urdf = n.IsDefined() ? n.as<std::string>() : kDefaultModel;
    if (urdf.empty()) {
      const YAML::Node pl = Reader{plant_yaml}.load();
      urdf = absoluteFrom(fs::path(plant_yaml).parent_path(), pl["urdf_file"].as<std::string>());
    }
    const fs::path model = out_dir / "robot.urdf";
    writeText(model, robotModel(resolveData(urdf), p));
    inlineParameters(plant)["model"] = model.string();
  }
  if (time_constants) {
    YAML::Node faults(YAML::NodeType::Sequence);
    if (const YAML::Node existing = effectiveParameter(plant, "faults"); existing.IsSequence())
      for (const auto& e : existing) faults.push_back(static_cast<const YAML::Node&>(e));
    const double all = number(p, "jets.time_constant_scale", 1.0);
    for (int i = 0; i < kJets; ++i) {
      const double scale = all * number(p, "jet_" + std::to_string(i) + ".time_constant_scale", 1.0);
      if (scale == 1.0) continue;
      if (!(scale >= 1.0))
        throw CampaignError(sample.name + ": jet " + std::to_string(i) + " time-constant scale " +
                            std::to_string(scale) + " < 1 (the plant's slow_spool only slows a turbine)");
      std::ostringstream s;
      s.precision(17);
      s << "jet_" << i << ":slow_spool:0:0:" << scale;
      faults.push_back(s.str());
    }
    if (faults.size() > 0) inlineParameters(plant)["faults"] = faults;
  }
  if (has(p, "fault")) applyFault(r, root, c, p);

  const fs::path launch = out_dir / "launch.yaml";
  writeText(launch, "# campaign " + c.name + ", sample " + sample.name + " (base " + c.base +
                        "; docs/campaigns.md)\n# Run: ironflight launch " + launch.string() + "\n" + emit(root));
  return launch.string();
}

}  // namespace ironflight::campaign
