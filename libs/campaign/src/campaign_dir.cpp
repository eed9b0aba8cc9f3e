#include "ironflight/campaign/campaign_dir.hpp"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ironflight/config/yaml_reader.hpp"

namespace ironflight::campaign {
namespace fs = std::filesystem;
using Reader = config::YamlReader<CampaignError>;

namespace {

std::string readText(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw CampaignError(path + ": cannot be read");
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// Writes `text` to a temporary file next to `path`, then renames it over `path` (readers see all or nothing).
void writeAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary);
    f << text;
    f.flush();
    if (!f) throw CampaignError("cannot write '" + tmp + "'");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw CampaignError("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
}

}  // namespace

std::string sampleDir(const std::string& dir, const std::string& name) { return dir + "/samples/" + name; }

std::string resultPath(const std::string& dir, const std::string& name) {
  return sampleDir(dir, name) + "/result.yaml";
}

std::vector<Sample> prepareCampaignDir(const CampaignFile& campaign, const std::string& dir) {
  fs::create_directories(dir + "/samples");
  const std::string text = readText(campaign.file);
  const std::string copy = dir + "/campaign.yaml";
  const std::vector<Sample> samples = expandSamples(campaign);
  const std::string table = samplesToYaml(campaign.name, samples);
  if (fs::exists(copy)) {
    if (readText(copy) != text)
      throw CampaignError(dir + " holds another campaign (" + copy + " differs from " + campaign.file +
                          "): choose another --out or remove it");
  } else {
    writeAtomically(copy, text);
  }
  const std::string samples_path = dir + "/samples.yaml";
  if (fs::exists(samples_path)) {
    if (readText(samples_path) != table)
      throw CampaignError(samples_path + " differs from the samples of " + campaign.file +
                          " (the sample expansion changed?): choose another --out");
  } else {
    writeAtomically(samples_path, table);
  }
  return samples;
}

std::string resultToYaml(const SampleResult& r) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "index" << YAML::Value << r.index;
  out << YAML::Key << "name" << YAML::Value << r.name;
  out << YAML::Key << "verdict" << YAML::Value << r.verdict;
  out << YAML::Key << "reason" << YAML::Value << YAML::DoubleQuoted << r.reason;
  out << YAML::Key << "parameters" << YAML::Value << YAML::Flow << YAML::BeginMap;
  for (const auto& [k, v] : r.parameters) out << YAML::Key << k << YAML::Value << valueNode(v);
  out << YAML::EndMap;
  out << YAML::Key << "figures" << YAML::Value << YAML::BeginMap;
  for (const auto& [k, v] : r.figures) out << YAML::Key << k << YAML::Value << v;
  out << YAML::EndMap;
  out << YAML::Key << "fired_rules" << YAML::Value << YAML::Flow << r.fired_rules;
  out << YAML::Key << "wall_time_s" << YAML::Value << r.wall_time_s;
  out << YAML::Key << "replay" << YAML::Value << YAML::DoubleQuoted << r.replay;
  out << YAML::Key << "recording" << YAML::Value << YAML::DoubleQuoted << r.recording;
  out << YAML::Key << "summary" << YAML::Value << YAML::DoubleQuoted << r.summary;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void writeResult(const std::string& dir, const SampleResult& r) {
  fs::create_directories(sampleDir(dir, r.name));
  writeAtomically(resultPath(dir, r.name), resultToYaml(r));
}

SampleResult readResult(const std::string& path) {
  const Reader rd{path};
  const YAML::Node n = rd.load();
  SampleResult r;
  r.index = rd.as<int>(rd.need(n, "index", "a result"), "index", "a whole number");
  r.name = rd.str(n, "name", "a result", true);
  r.verdict = rd.str(n, "verdict", "a result", true);
  if (r.verdict != "PASS" && r.verdict != "FAIL" && r.verdict != "ERROR")
    rd.fail(n["verdict"], "'verdict' must be PASS, FAIL or ERROR");
  r.reason = rd.str(n, "reason", "a result", false);
  if (n["parameters"]) r.parameters = readParameterMap(path, n["parameters"]);
  if (const YAML::Node f = n["figures"]; f && f.IsMap())
    for (const auto& kv : f) r.figures[kv.first.as<std::string>()] = rd.number(kv.second, kv.first.as<std::string>());
  r.fired_rules = rd.list(n, "fired_rules");
  r.wall_time_s = rd.num(n, "wall_time_s", 0.0);
  r.replay = rd.str(n, "replay", "a result", false);
  r.recording = rd.str(n, "recording", "a result", false);
  r.summary = rd.str(n, "summary", "a result", false);
  return r;
}

bool sampleDone(const std::string& dir, const std::string& name) { return fs::exists(resultPath(dir, name)); }

std::vector<Sample> pendingSamples(const std::string& dir, const std::vector<Sample>& samples, int first, int last) {
  std::vector<Sample> out;
  for (const auto& s : samples)
    if (s.index >= first && s.index < last && !sampleDone(dir, s.name)) out.push_back(s);
  return out;
}

void appendAttempt(const std::string& dir, const std::string& name) {
  fs::create_directories(sampleDir(dir, name));
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  std::ofstream f(sampleDir(dir, name) + "/attempts.log", std::ios::app);
  f << stamp << " host " << host << " pid " << ::getpid() << "\n";
  if (!f) throw CampaignError("cannot append to " + sampleDir(dir, name) + "/attempts.log");
}

int attemptCount(const std::string& dir, const std::string& name) {
  std::ifstream f(sampleDir(dir, name) + "/attempts.log");
  int n = 0;
  std::string line;
  while (std::getline(f, line))
    if (!line.empty()) ++n;
  return n;
}

}  // namespace ironflight::campaign
