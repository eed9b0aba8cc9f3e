#include "ironflight/framework/launch_config.hpp"

#include <algorithm>
#include <fstream>
#include <iomanip>
#include <regex>
#include <set>
#include <sstream>

#include "ironflight/framework/names.hpp"
#include "ironflight/config/yaml_reader.hpp"

namespace ironflight::framework {

namespace {

using Reader = config::YamlReader<LaunchError>;

// A ROS 2 parameter file (`<node>: {ros__parameters: {...}}`), the entries
// for the node `fq_name` in file order: `/**` (every node), the fully
// qualified name, or that name without its leading slash. `path` relative to
// the launch config's folder. Throws LaunchError naming the file and line.
ParameterOverrides loadParameterFile(const std::string& path, const std::string& launch_file,
                                     const std::string& fq_name, const std::string& where) {
  std::string resolved = path;
  if (!path.empty() && path[0] != '/') {
    const auto slash = launch_file.find_last_of('/');
    if (slash != std::string::npos) resolved = launch_file.substr(0, slash + 1) + path;
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(resolved);
  } catch (const YAML::BadFile&) {
    throw LaunchError(where + ": cannot open parameter file '" + resolved + "'");
  } catch (const YAML::Exception& e) {
    throw LaunchError(resolved + ":" + std::to_string(e.mark.line + 1) + ": invalid YAML: " + e.msg);
  }
  const Reader r{resolved};
  if (!root || !root.IsMap()) throw LaunchError(resolved + ":1: a parameter file maps node names to ros__parameters");
  ParameterOverrides out;
  bool matched = false;
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (key != "/**" && key != fq_name && "/" + key != fq_name) continue;
    r.allowOnly(kv.second, "'" + key + "'", {"ros__parameters"});
    const YAML::Node params = kv.second["ros__parameters"];
    if (!params.IsMap()) r.fail(params, "'" + key + ".ros__parameters' must be a mapping");
    try {
      for (auto& [name, source] : parameterOverridesFromYaml(params, resolved)) out[name] = source;
    } catch (const ParameterError& e) {
      throw LaunchError(e.what());
    }
    matched = true;
  }
  if (!matched)
    throw LaunchError(where + ": parameter file '" + resolved + "' has no entry for " + fq_name + " (nor /**)");
  return out;
}

void checkEnclaveName(const Reader& r, const YAML::Node& at, const std::string& enclave) {
  if (enclave == "/") return;
  try {
    validateFullyQualifiedName(enclave);
  } catch (const NameError& e) {
    r.fail(at, "enclave '" + enclave + "': " + e.what());
  }
}

SecurityConfig readSecurity(const Reader& r, const YAML::Node& sec) {
  r.allowOnly(sec, "security", {"keystore", "strategy", "enclave", "enclaves"});
  SecurityConfig s;
  s.present = true;
  s.line = static_cast<int>(sec.Mark().line + 1);
  try {
    s.keystore = substituteEnvironment(r.str(sec, "keystore", "security", true), r.file + ":" + std::to_string(s.line));
  } catch (const ParameterError& e) {
    throw LaunchError(e.what());
  }
  if (s.keystore.empty()) r.fail(sec["keystore"], "security keystore must not be empty");
  try {
    s.strategy = parseSecurityStrategy(r.str(sec, "strategy", "", false, "Enforce"));
  } catch (const std::invalid_argument& e) {
    r.fail(sec["strategy"], e.what());
  }
  s.enclave = r.str(sec, "enclave", "", false, "/");
  checkEnclaveName(r, sec["enclave"], s.enclave);
  if (const YAML::Node e = sec["enclaves"]) {
    if (!e.IsMap()) r.fail(e, "security enclaves maps component names to enclaves");
    for (const auto& kv : e) {
      const std::string enclave = kv.second.as<std::string>();
      checkEnclaveName(r, kv.second, enclave);
      s.enclaves[kv.first.as<std::string>()] = enclave;
    }
  }
  return s;
}

// Each process's enclave: the one its components name (they share one participant, so one enclave), else
// security.enclave.
void assignEnclaves(const Reader& r, const YAML::Node& root, LaunchConfig& c) {
  for (const auto& [comp, enclave] : c.security.enclaves)
    if (!c.processOf(comp))
      r.fail(root["security"]["enclaves"], "security enclaves names unknown component '" + comp + "'");
  for (auto& p : c.processes) {
    p.enclave.clear();
    for (const auto& comp : p.components) {
      const auto it = c.security.enclaves.find(comp);
      if (it == c.security.enclaves.end()) continue;
      if (!p.enclave.empty() && p.enclave != it->second)
        r.fail(root["security"]["enclaves"], "components of process '" + p.name + "' name enclaves '" + p.enclave +
                                                 "' and '" + it->second +
                                                 "': a process has one participant, so one enclave");
      p.enclave = it->second;
    }
    if (p.enclave.empty()) p.enclave = c.security.enclave;
  }
}

}  // namespace

const ComponentConfig& LaunchConfig::component(const std::string& n) const {
  for (const auto& c : components)
    if (c.name == n) return c;
  throw LaunchError(file + ": no component named '" + n + "'");
}

const ProcessConfig* LaunchConfig::processOf(const std::string& comp) const {
  for (const auto& p : processes)
    if (std::find(p.components.begin(), p.components.end(), comp) != p.components.end()) return &p;
  return nullptr;
}

LaunchConfig parseLaunchConfig(const std::string& text, const std::string& file) {
  Reader r{file};
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw LaunchError(file + ":" + std::to_string(e.mark.line + 1) + ": invalid YAML: " + e.msg);
  }
  if (!root || !root.IsMap()) throw LaunchError(file + ":1: a launch config is a YAML mapping");
  r.allowOnly(root, "the launch config",
              {"name", "description", "ros", "network", "security", "run", "plugins", "components", "processes",
               "lifecycle", "mission"});
  LaunchConfig c;
  c.file = file;
  c.name = r.str(root, "name", "the launch config", true);
  c.description = r.str(root, "description", "", false);
  if (root["ros"]) {
    const YAML::Node ros = root["ros"];
    r.allowOnly(ros, "ros", {"domain_id", "distro"});
    c.domain_id = static_cast<int>(r.num(ros, "domain_id", -1));
    if (ros["domain_id"] && (c.domain_id < 0 || c.domain_id > 232)) r.fail(ros["domain_id"], "domain_id must be 0-232");
    c.distro = r.str(ros, "distro", "", false, "humble");
    if (c.distro != "humble" && c.distro != "jazzy") r.fail(ros["distro"], "distro must be humble or jazzy");
  }
  if (root["network"]) {
    const YAML::Node net = root["network"];
    r.allowOnly(net, "network", {"interfaces", "peers", "shared_memory"});
    c.interfaces = r.list(net, "interfaces");
    c.peers = r.list(net, "peers");
    c.shared_memory = r.boolean(net, "shared_memory", true);
  }
  if (root["security"]) c.security = readSecurity(r, root["security"]);
  if (root["run"]) {
    const YAML::Node run = root["run"];
    r.allowOnly(run, "run", {"duration", "use_sim_time", "record"});
    c.duration_s = r.num(run, "duration", 0.0);
    if (c.duration_s < 0) r.fail(run["duration"], "duration must be >= 0");
    c.use_sim_time = r.boolean(run, "use_sim_time", false);
    if (run["record"]) {
      const YAML::Node rec = run["record"];
      r.allowOnly(rec, "run.record", {"enabled", "path", "topics", "exclude", "include_internal"});
      c.record.line = static_cast<int>(rec.Mark().line + 1);
      c.record.enabled = r.boolean(rec, "enabled", true);
      c.record.path = r.str(rec, "path", "", false, c.record.path);
      if (c.record.path.empty()) r.fail(rec["path"], "record path must not be empty");
      for (std::size_t pos = c.record.path.find("${"); pos != std::string::npos;
           pos = c.record.path.find("${", pos + 2)) {
        const auto end = c.record.path.find('}', pos);
        const std::string var =
            end == std::string::npos ? c.record.path.substr(pos) : c.record.path.substr(pos, end - pos + 1);
        if (var != "${name}" && var != "${stamp}")
          r.fail(rec["path"], "record path: unknown variable '" + var + "' (${name}, ${stamp})");
      }
      c.record.topics = r.list(rec, "topics");
      for (const auto& t : c.record.topics) {
        try {
          validateFullyQualifiedName(t);
        } catch (const NameError& e) {
          r.fail(rec["topics"], "record topic '" + t + "': " + e.what());
        }
      }
      c.record.exclude = r.str(rec, "exclude", "", false);
      c.record.include_internal = r.boolean(rec, "include_internal", false);
      try {
        std::regex check(c.record.exclude, std::regex::ECMAScript);
      } catch (const std::regex_error& e) {
        r.fail(rec["exclude"], "record exclude '" + c.record.exclude + "' is not a valid regex: " + e.what());
      }
    }
  }

  if (const YAML::Node plugins = root["plugins"]) {
    if (!plugins.IsSequence()) r.fail(plugins, "'plugins' must be a list of plugin libraries (paths or names)");
    for (const auto& p : plugins) {
      if (!p.IsScalar() || p.as<std::string>().empty())
        r.fail(p, "a plugin is a library path or a bare name (lib<name>.so on $IRONFLIGHT_PLUGIN_PATH)");
      c.plugins.push_back({p.as<std::string>(), static_cast<int>(p.Mark().line + 1)});
    }
  }

  const YAML::Node comps = root["components"];
  if (!comps) r.fail(root, "the launch config needs 'components'");
  if (!comps.IsSequence() || comps.size() == 0) r.fail(comps, "'components' must be a non-empty list");
  std::set<std::string> names;
  for (const auto& n : comps) {
    r.allowOnly(n, "a component",
                {"name", "type", "node_name", "namespace", "parameter_files", "parameters", "remappings"});
    ComponentConfig cc;
    cc.line = static_cast<int>(n.Mark().line + 1);
    cc.name = r.str(n, "name", "a component", true);
    if (!names.insert(cc.name).second) r.fail(n, "component '" + cc.name + "' is defined twice");
    cc.type = r.str(n, "type", "component '" + cc.name + "'", true);
    cc.node_name = r.str(n, "node_name", "", false, cc.name);
    cc.name_space = r.str(n, "namespace", "", false, "/");
    try {
      validateNodeName(cc.node_name);
      validateNamespace(cc.name_space);
    } catch (const NameError& e) {
      r.fail(n, std::string("component '") + cc.name + "': " + e.what());
    }
    // Parameter files first, in order, then the inline `parameters` (each value keeps its own file and line).
    const std::string fq_name = (cc.name_space == "/" ? "" : cc.name_space) + "/" + cc.node_name;
    for (const auto& pf : r.list(n, "parameter_files"))
      for (auto& [name, source] :
           loadParameterFile(pf, file, fq_name, file + ":" + std::to_string(n["parameter_files"].Mark().line + 1)))
        cc.parameters[name] = source;
    try {
      for (auto& [name, source] : parameterOverridesFromYaml(n["parameters"], file)) cc.parameters[name] = source;
    } catch (const ParameterError& e) {
      throw LaunchError(e.what());
    }
    if (c.use_sim_time && !cc.parameters.count("use_sim_time"))
      cc.parameters["use_sim_time"] = {YAML::Node(true), file, cc.line};
    cc.remappings = r.list(n, "remappings");
    for (const auto& rule : cc.remappings) {
      try {
        parseRemapRule(rule);
      } catch (const NameError& e) {
        r.fail(n["remappings"], std::string("component '") + cc.name + "': " + e.what());
      }
    }
    c.components.push_back(cc);
  }

  if (root["processes"]) {
    const YAML::Node procs = root["processes"];
    if (!procs.IsSequence() || procs.size() == 0) r.fail(procs, "'processes' must be a non-empty list");
    std::set<std::string> pnames, placed;
    for (const auto& p : procs) {
      r.allowOnly(p, "a process", {"name", "components", "network_namespace", "interfaces", "peers"});
      ProcessConfig pc;
      pc.line = static_cast<int>(p.Mark().line + 1);
      pc.name = r.str(p, "name", "a process", true);
      if (!pnames.insert(pc.name).second) r.fail(p, "process '" + pc.name + "' is defined twice");
      pc.network_namespace = r.str(p, "network_namespace", "", false);
      pc.interfaces = r.list(p, "interfaces");
      pc.peers = r.list(p, "peers");
      pc.components = r.list(p, "components");
      if (pc.components.empty()) r.fail(p, "process '" + pc.name + "' has no components");
      for (const auto& comp : pc.components) {
        if (!names.count(comp))
          r.fail(p["components"], "process '" + pc.name + "' names unknown component '" + comp + "'");
        if (!placed.insert(comp).second) r.fail(p["components"], "component '" + comp + "' is placed in two processes");
      }
      c.processes.push_back(pc);
    }
    for (const auto& cc : c.components)
      if (!placed.count(cc.name))
        throw LaunchError(file + ":" + std::to_string(cc.line) + ": component '" + cc.name + "' is in no process");
  } else {
    ProcessConfig all;
    all.name = "main";
    for (const auto& cc : c.components) all.components.push_back(cc.name);
    c.processes.push_back(all);
  }

  if (root["lifecycle"]) {
    const YAML::Node lc = root["lifecycle"];
    r.allowOnly(lc, "lifecycle", {"mode", "transition_timeout", "sequence"});
    c.lifecycle_mode = r.str(lc, "mode", "", false, "autostart");
    if (c.lifecycle_mode != "autostart" && c.lifecycle_mode != "manual")
      r.fail(lc["mode"], "lifecycle mode must be autostart or manual");
    c.transition_timeout_s = r.num(lc, "transition_timeout", 10.0);
    if (c.transition_timeout_s <= 0) r.fail(lc["transition_timeout"], "transition_timeout must be > 0");
    if (lc["sequence"]) {
      const YAML::Node seq = lc["sequence"];
      if (!seq.IsSequence()) r.fail(seq, "'sequence' must be a list of steps");
      for (const auto& s : seq) {
        r.allowOnly(s, "a lifecycle step", {"transition", "components"});
        LifecycleStep step;
        step.line = static_cast<int>(s.Mark().line + 1);
        step.transition = r.str(s, "transition", "a lifecycle step", true);
        static const std::set<std::string> ok = {"configure", "activate", "deactivate", "cleanup", "shutdown"};
        if (!ok.count(step.transition))
          r.fail(s["transition"],
                 "unknown transition '" + step.transition + "' (configure, activate, deactivate, cleanup, shutdown)");
        step.components = r.list(s, "components");
        if (step.components.empty()) r.fail(s, "a lifecycle step needs 'components'");
        for (const auto& comp : step.components)
          if (!names.count(comp)) r.fail(s["components"], "lifecycle step names unknown component '" + comp + "'");
        c.sequence.push_back(step);
      }
    }
  }
  assignEnclaves(r, root, c);
  if (c.sequence.empty()) {  // default: configure all, then activate all, in listed order
    LifecycleStep conf{"configure", {}, 0}, act{"activate", {}, 0};
    for (const auto& cc : c.components) {
      conf.components.push_back(cc.name);
      act.components.push_back(cc.name);
    }
    c.sequence = {conf, act};
  }
  c.extra = root["mission"];
  return c;
}

std::string expandRecordPath(const std::string& pattern, const std::string& launch_name, std::time_t now) {
  std::tm tm{};
  localtime_r(&now, &tm);
  std::ostringstream stamp;
  stamp << std::put_time(&tm, "%Y_%m_%d-%H_%M_%S");
  std::string out = pattern;
  for (const auto& [var, value] : {std::pair<std::string, std::string>{"${name}", launch_name},
                                   std::pair<std::string, std::string>{"${stamp}", stamp.str()}}) {
    for (auto pos = out.find(var); pos != std::string::npos; pos = out.find(var, pos + value.size()))
      out.replace(pos, var.size(), value);
  }
  return out;
}

LaunchConfig loadLaunchConfig(const std::string& file) {
  std::ifstream f(file);
  if (!f) throw LaunchError(file + ": cannot open launch config");
  std::stringstream ss;
  ss << f.rdbuf();
  return parseLaunchConfig(ss.str(), file);
}

}  // namespace ironflight::framework
