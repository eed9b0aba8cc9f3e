#include "ironflight/campaign/slurm.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "ironflight/campaign/campaign_dir.hpp"
#include "ironflight/campaign/campaign_file.hpp"
#include "ironflight/config/yaml_reader.hpp"

namespace ironflight::campaign {

namespace fs = std::filesystem;
using Reader = config::YamlReader<SlurmError>;

namespace {

std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

bool allDigits(const std::string& s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
}

int toTask(const std::string& s, const std::string& spec) {
  if (!allDigits(s)) throw SlurmError("malformed array task list '" + spec + "'");
  return std::stoi(s);
}

// Writes `text` to `path` through a temporary file and a rename, so readers never see half a file.
void writeAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw SlurmError(tmp.string() + ": cannot be written");
    f << text;
    if (!f.flush()) throw SlurmError(tmp.string() + ": cannot be written");
  }
  fs::rename(tmp, path);
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string scalarText(const YAML::Node& n) { return n && n.IsScalar() ? n.Scalar() : std::string(); }

}  // namespace

std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string sbatchScript(const SlurmJobSpec& spec) {
  if (spec.chunks < 1) throw SlurmError("a job array needs at least one chunk");
  std::ostringstream s;
  const std::string logs = (fs::path(spec.out_dir) / "slurm" / "logs").string();
  s << "#!/bin/bash\n"
    << "# Written by 'ironflight campaign submit': array task K runs chunk K of " << spec.chunks << " of the campaign\n"
    << "# (samples already done are skipped, so a resubmitted task only runs what is missing).\n"
    << "#SBATCH --job-name=" << spec.job_name << "\n"
    << "#SBATCH --output=" << logs << "/task_%A_%a.out\n"
    << "#SBATCH --chdir=" << spec.work_dir << "\n";
  if (!spec.partition.empty()) s << "#SBATCH --partition=" << spec.partition << "\n";
  if (!spec.time_limit.empty()) s << "#SBATCH --time=" << spec.time_limit << "\n";
  s << "set -euo pipefail\n"
    << "if [ -z \"${SLURM_ARRAY_TASK_ID:-}\" ]; then\n"
    << "  echo \"$0: run this through sbatch --array=0-" << spec.chunks - 1 << "\" >&2\n"
    << "  exit 2\n"
    << "fi\n"
    << "echo \"ironflight campaign: job ${SLURM_JOB_ID} task ${SLURM_ARRAY_TASK_ID} on $(hostname)\"\n"
    << "exec " << shellQuote(spec.ironflight) << " campaign run " << shellQuote(spec.campaign_file) << " --out "
    << shellQuote(spec.out_dir) << " -j \"${SLURM_CPUS_PER_TASK:-1}\" --chunk \"${SLURM_ARRAY_TASK_ID}\" --chunks "
    << spec.chunks << "\n";
  return s.str();
}

std::string arraySpec(std::vector<int> tasks) {
  std::sort(tasks.begin(), tasks.end());
  tasks.erase(std::unique(tasks.begin(), tasks.end()), tasks.end());
  std::string out;
  for (std::size_t i = 0; i < tasks.size();) {
    std::size_t j = i;
    while (j + 1 < tasks.size() && tasks[j + 1] == tasks[j] + 1) ++j;
    if (!out.empty()) out += ",";
    out += std::to_string(tasks[i]);
    if (j > i) out += "-" + std::to_string(tasks[j]);
    i = j + 1;
  }
  return out;
}

std::vector<int> parseArraySpec(const std::string& text) {
  std::string spec = trim(text);
  if (!spec.empty() && spec.front() == '[') spec = spec.substr(1);
  if (!spec.empty() && spec.back() == ']') spec.pop_back();
  const std::size_t limit = spec.find('%');  // "0-9%2": at most 2 at a time
  if (limit != std::string::npos) spec = spec.substr(0, limit);
  std::vector<int> out;
  std::stringstream parts(spec);
  std::string part;
  while (std::getline(parts, part, ',')) {
    const std::size_t colon = part.find(':');  // "0-9:2": every other one
    int step = 1;
    if (colon != std::string::npos) {
      step = toTask(part.substr(colon + 1), text);
      part = part.substr(0, colon);
      if (step < 1) throw SlurmError("malformed array task list '" + text + "'");
    }
    const std::size_t dash = part.find('-');
    if (dash == std::string::npos) {
      out.push_back(toTask(part, text));
      continue;
    }
    const int first = toTask(part.substr(0, dash), text), last = toTask(part.substr(dash + 1), text);
    if (last < first) throw SlurmError("malformed array task list '" + text + "'");
    for (int t = first; t <= last; t += step) out.push_back(t);
  }
  if (out.empty()) throw SlurmError("empty array task list '" + text + "'");
  return out;
}

std::string parseSbatchJobId(const std::string& out) {
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    line = trim(line);
    const std::string prefix = "Submitted batch job ";
    if (line.rfind(prefix, 0) == 0) line = trim(line.substr(prefix.size()));
    const std::string id = line.substr(0, line.find(';'));
    if (allDigits(id)) return id;
  }
  throw SlurmError("no job id in sbatch's output: '" + trim(out) + "'");
}

std::vector<ArrayTaskState> parseSqueue(const std::string& out) {
  std::vector<ArrayTaskState> states;
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    line = trim(line);
    if (line.empty()) continue;
    const std::size_t a = line.find('|'), b = line.find('|', a == std::string::npos ? a : a + 1);
    if (a == std::string::npos || b == std::string::npos)
      throw SlurmError("unexpected squeue line '" + line + "' (format " + kSqueueFormat + ")");
    const std::string tasks = trim(line.substr(a + 1, b - a - 1));
    if (tasks == "N/A") continue;
    states.push_back({trim(line.substr(0, a)), parseArraySpec(tasks), trim(line.substr(b + 1))});
  }
  return states;
}

bool isActiveState(const std::string& state) {
  static const std::set<std::string> kFinal = {"COMPLETED", "CANCELLED", "FAILED",   "TIMEOUT",       "NODE_FAIL",
                                               "PREEMPTED", "BOOT_FAIL", "DEADLINE", "OUT_OF_MEMORY", "REVOKED"};
  return !kFinal.count(state);
}

int chunkOfIndex(int index, int n, int m) {
  for (int k = 0; k < m; ++k) {
    const auto [first, last] = chunkRange(n, k, m);
    if (index >= first && index < last) return k;
  }
  throw SlurmError("sample index " + std::to_string(index) + " is outside 0.." + std::to_string(n - 1));
}

SlurmJobs readSlurmJobs(const std::string& path) {
  const Reader r{path};
  const YAML::Node root = r.load();
  r.allowOnly(root, "jobs.yaml", {"campaign_file", "chunks", "script", "submissions"});
  SlurmJobs jobs;
  jobs.campaign_file = r.str(root, "campaign_file", "jobs.yaml", true);
  jobs.chunks = r.as<int>(r.need(root, "chunks", "jobs.yaml"), "chunks", "an integer");
  jobs.script = r.str(root, "script", "jobs.yaml", false);
  const YAML::Node subs = root["submissions"];
  if (subs && !subs.IsSequence()) r.fail(subs, "'submissions' must be a list");
  for (const auto& s : subs) {
    r.allowOnly(s, "a submission", {"job_id", "tasks", "submitted"});
    SlurmSubmission sub;
    sub.job_id = r.str(s, "job_id", "a submission", true);
    const YAML::Node tasks = r.need(s, "tasks", "a submission");
    if (!tasks.IsSequence()) r.fail(tasks, "'tasks' must be a list of task ids");
    for (const auto& t : tasks) sub.tasks.push_back(r.as<int>(t, "tasks", "an integer"));
    sub.submitted = r.str(s, "submitted", "a submission", false);
    jobs.submissions.push_back(sub);
  }
  return jobs;
}

void writeSlurmJobs(const std::string& path, const SlurmJobs& jobs) {
  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "campaign_file" << YAML::Value << jobs.campaign_file << YAML::Key << "chunks"
    << YAML::Value << jobs.chunks << YAML::Key << "script" << YAML::Value << jobs.script << YAML::Key << "submissions"
    << YAML::Value << YAML::BeginSeq;
  for (const auto& s : jobs.submissions) {
    e << YAML::BeginMap << YAML::Key << "job_id" << YAML::Value << s.job_id << YAML::Key << "tasks" << YAML::Value
      << YAML::Flow << s.tasks << YAML::Key << "submitted" << YAML::Value << s.submitted << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;
  writeAtomically(path, std::string(e.c_str()) + "\n");
}

std::string campaignName(const std::string& dir) {
  const Reader r{(fs::path(dir) / "samples.yaml").string()};
  return r.str(r.load(), "campaign", "samples.yaml", true);
}

std::vector<SampleState> scanCampaign(const std::string& dir) {
  const fs::path table = fs::path(dir) / "samples.yaml";
  if (!fs::exists(table)) throw SlurmError(table.string() + ": not there (is " + dir + " a campaign directory?)");
  std::vector<SampleState> samples;
  for (const Sample& s : loadSamplesYaml(table.string())) {
    SampleState st;
    st.index = s.index;
    st.name = s.name;
    st.attempts = attemptCount(dir, s.name);
    const std::string result = resultPath(dir, s.name);
    if (fs::exists(result)) {
      const SampleResult r = readResult(result);
      if (r.index != st.index || r.name != st.name)
        throw SlurmError(result + ": the result of sample " + std::to_string(r.index) + " '" + r.name + "', not of " +
                         st.name + " (index " + std::to_string(st.index) + ")");
      st.verdict = r.verdict;
      st.result = YAML::LoadFile(result);
      st.done = true;
    }
    samples.push_back(std::move(st));
  }
  return samples;
}

std::vector<int> incompleteChunks(const std::vector<SampleState>& samples, int m, const std::vector<int>& active) {
  const int n = static_cast<int>(samples.size());
  std::set<int> chunks;
  // samples.yaml's indices are 0..n-1 (the runner's chunks are blocks of that range).
  for (const auto& s : samples)
    if (!s.done) chunks.insert(chunkOfIndex(s.index, n, m));
  for (int a : active) chunks.erase(a);
  return {chunks.begin(), chunks.end()};
}

std::map<std::string, int> verdictCounts(const std::vector<SampleState>& samples) {
  std::map<std::string, int> counts;
  for (const auto& s : samples)
    if (s.done) ++counts[s.verdict];
  return counts;
}

std::string resultsTableYaml(const std::string& campaign, const std::vector<SampleState>& samples) {
  int collected = 0;
  for (const auto& s : samples) collected += s.done ? 1 : 0;
  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "campaign" << YAML::Value << campaign << YAML::Key << "total" << YAML::Value
    << samples.size() << YAML::Key << "collected" << YAML::Value << collected;
  e << YAML::Key << "missing" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const auto& s : samples)
    if (!s.done) e << s.name;
  e << YAML::EndSeq;
  e << YAML::Key << "results" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : samples)
    if (s.done) e << s.result;
  e << YAML::EndSeq << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

std::string resultsTableCsv(const std::vector<SampleState>& samples) {
  std::set<std::string> parameters, figures;
  for (const auto& s : samples) {
    if (!s.done) continue;
    for (const auto& kv : s.result["parameters"]) parameters.insert(kv.first.as<std::string>());
    for (const auto& kv : s.result["figures"]) figures.insert(kv.first.as<std::string>());
  }
  std::ostringstream out;
  out << "index,name,verdict,reason,wall_time_s";
  for (const auto& p : parameters) out << "," << csvField("parameters." + p);
  for (const auto& f : figures) out << "," << csvField("figures." + f);
  out << "\n";
  for (const auto& s : samples) {
    if (!s.done) continue;
    out << s.index << "," << csvField(s.name) << "," << csvField(s.verdict) << ","
        << csvField(scalarText(s.result["reason"])) << "," << scalarText(s.result["wall_time_s"]);
    for (const auto& p : parameters) out << "," << csvField(scalarText(s.result["parameters"][p]));
    for (const auto& f : figures) out << "," << csvField(scalarText(s.result["figures"][f]));
    out << "\n";
  }
  return out.str();
}

}  // namespace ironflight::campaign
