// ironflight campaign submit|status|collect: a campaign as a Slurm job array
// (one task per chunk of samples, each running `ironflight campaign run
// --chunk K --chunks M`), its progress, and its results gathered into one
// table (libs/campaign slurm.hpp, docs/campaigns.md "Running on Slurm").
#include <CLI/CLI.hpp>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

#include "cli.hpp"
#include "ironflight/campaign/campaign_dir.hpp"
#include "ironflight/campaign/campaign_file.hpp"
#include "ironflight/campaign/slurm.hpp"

namespace ironflight::cli {

namespace fs = std::filesystem;
namespace cp = ironflight::campaign;

namespace {

struct Captured {
  int rc = -1;
  std::string out;  // stdout and stderr
};

// Runs argv (PATH lookup) with stdout+stderr captured; rc 127 when it cannot be started.
Captured runCaptured(const std::vector<std::string>& argv) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    close(fds[0]);
    close(fds[1]);
    std::vector<char*> cargs;
    for (const auto& a : argv) cargs.push_back(const_cast<char*>(a.c_str()));
    cargs.push_back(nullptr);
    execvp(cargs[0], cargs.data());
    _exit(127);
  }
  close(fds[1]);
  Captured c;
  char buf[4096];
  ssize_t n;
  while ((n = read(fds[0], buf, sizeof buf)) > 0 || (n < 0 && errno == EINTR))
    if (n > 0) c.out.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
  c.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return c;
}

std::string joined(const std::vector<int>& v) {
  std::string s;
  for (int x : v) s += (s.empty() ? "" : ",") + std::to_string(x);
  return s;
}

std::string nowIso() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

std::string jobsPath(const std::string& dir) { return (fs::path(dir) / "slurm" / "jobs.yaml").string(); }

// The campaign's array tasks squeue still lists (pending, running, completing), by chunk.
struct QueuedTasks {
  bool known = false;  // squeue answered
  std::string error;   // why not
  std::map<int, std::string> state_of_chunk;
};

QueuedTasks queuedTasks(const cp::SlurmJobs& jobs) {
  QueuedTasks q;
  const Captured c = runCaptured({"squeue", "-h", "-r", "-o", cp::kSqueueFormat});
  if (c.rc != 0) {
    q.error = c.rc == 127 ? "squeue not found (is Slurm installed?)" : "squeue failed: " + c.out;
    return q;
  }
  std::set<std::string> ours;
  for (const auto& s : jobs.submissions) ours.insert(s.job_id);
  for (const auto& t : cp::parseSqueue(c.out)) {
    if (!ours.count(t.array_job_id) || !cp::isActiveState(t.state)) continue;
    for (int k : t.tasks) q.state_of_chunk[k] = t.state;
  }
  q.known = true;
  return q;
}

std::string sbatchHint(const Captured& c) {
  if (c.rc == 127) return "sbatch not found (is Slurm installed? scripts/slurm_local.sh starts a local one)";
  return "sbatch failed (exit " + std::to_string(c.rc) + "): " + c.out;
}

}  // namespace

int campaignSubmitCommand(const std::vector<std::string>& args) {
  const auto app_ptr =
      makeApp("campaign submit",
              "Submits a campaign to Slurm as a job array: array task K runs chunk K of M of the samples with\n"
              "'ironflight campaign run FILE --out DIR --chunk K --chunks M' (samples already done are skipped).\n"
              "Writes DIR/slurm/job.sh and records the array in DIR/slurm/jobs.yaml. Slurm's commands find\n"
              "the cluster as usual (SLURM_CONF); the environment is passed on to the tasks.");
  CLI::App& app = *app_ptr;
  std::string file, out, partition, time_limit;
  int chunks = 0;
  bool resubmit = false;
  std::vector<std::string> sbatch_args;
  app.add_option("FILE", file, "campaign file")->required()->check(CLI::ExistingFile);
  app.add_option("--out", out, "campaign directory (default campaigns/<name>)");
  app.add_option("--chunks", chunks, "array tasks M (default: one per sample, at most 64)")->check(CLI::PositiveNumber);
  app.add_option("--partition", partition, "Slurm partition (default: the cluster's default)");
  app.add_option("--time", time_limit, "time limit of each task, sbatch --time syntax (e.g. 01:00:00)");
  app.add_option("--sbatch-arg", sbatch_args, "one more argument for sbatch (repeatable), e.g. --sbatch-arg=--qos=low")
      ->allow_extra_args(false);
  app.add_flag("--resubmit", resubmit,
               "submit again only the chunks that have samples without a result and no task queued or running");
  if (!parse(app, args)) return 0;

  const cp::CampaignFile campaign = cp::loadCampaignFile(file);
  if (out.empty()) out = (fs::path("campaigns") / campaign.name).string();
  fs::create_directories(out);
  const std::string dir = fs::absolute(out).lexically_normal().string();
  const std::vector<cp::Sample> samples = cp::prepareCampaignDir(campaign, dir);
  const int n = static_cast<int>(samples.size());
  if (n == 0) throw std::runtime_error(file + ": the campaign has no samples");
  fs::create_directories(fs::path(dir) / "slurm" / "logs");

  cp::SlurmJobs jobs;
  std::vector<int> tasks;
  const bool have_jobs = fs::exists(jobsPath(dir));
  if (resubmit) {
    if (!have_jobs) throw UsageError("--resubmit: " + jobsPath(dir) + " is not there (submit the campaign first)");
    jobs = cp::readSlurmJobs(jobsPath(dir));
    if (chunks != 0 && chunks != jobs.chunks)
      throw UsageError("--chunks " + std::to_string(chunks) + " differs from the " + std::to_string(jobs.chunks) +
                       " chunks the campaign was submitted with");
    const QueuedTasks q = queuedTasks(jobs);
    if (!q.known) throw std::runtime_error("cannot tell which tasks are still queued: " + q.error);
    std::vector<int> active;
    for (const auto& [k, state] : q.state_of_chunk) active.push_back(k);
    tasks = cp::incompleteChunks(cp::scanCampaign(dir), jobs.chunks, active);
    if (tasks.empty()) {
      std::cout << "campaign " << campaign.name << ": nothing to resubmit (every chunk is done"
                << (active.empty() ? "" : " or still queued: " + joined(active)) << ")\n";
      return 0;
    }
  } else {
    if (have_jobs)
      throw UsageError(dir + " was submitted already (" + jobsPath(dir) +
                       "); use --resubmit for the chunks that did not finish");
    jobs.campaign_file = fs::absolute(file).lexically_normal().string();
    jobs.chunks = chunks != 0 ? chunks : std::min(n, 64);
    if (jobs.chunks > n)
      throw UsageError("--chunks " + std::to_string(jobs.chunks) + " exceeds the campaign's " + std::to_string(n) +
                       " samples");
    for (int k = 0; k < jobs.chunks; ++k) tasks.push_back(k);
  }

  cp::SlurmJobSpec spec;
  spec.ironflight = fs::read_symlink("/proc/self/exe").string();
  spec.campaign_file = jobs.campaign_file;
  spec.out_dir = dir;
  spec.work_dir = fs::current_path().string();
  spec.job_name = "ironflight-" + campaign.name;
  spec.chunks = jobs.chunks;
  spec.partition = partition;
  spec.time_limit = time_limit;
  jobs.script = (fs::path(dir) / "slurm" / "job.sh").string();
  {
    std::ofstream f(jobs.script, std::ios::trunc);
    f << cp::sbatchScript(spec);
    if (!f.flush()) throw std::runtime_error(jobs.script + ": cannot be written");
  }
  chmod(jobs.script.c_str(), 0755);

  std::vector<std::string> argv = {"sbatch", "--parsable", "--array=" + cp::arraySpec(tasks)};
  argv.insert(argv.end(), sbatch_args.begin(), sbatch_args.end());
  argv.push_back(jobs.script);
  const Captured c = runCaptured(argv);
  if (c.rc != 0) throw std::runtime_error(sbatchHint(c));
  const std::string job_id = cp::parseSbatchJobId(c.out);
  jobs.submissions.push_back({job_id, tasks, nowIso()});
  cp::writeSlurmJobs(jobsPath(dir), jobs);

  int queued_samples = 0;
  for (int k : tasks) {
    const auto [first, last] = cp::chunkRange(n, k, jobs.chunks);
    queued_samples += last - first;
  }
  std::cout << "campaign " << campaign.name << ": submitted job " << job_id << ", array " << cp::arraySpec(tasks)
            << " (" << tasks.size() << " of " << jobs.chunks << " chunks, " << queued_samples << " of " << n
            << " samples; done ones are skipped)\n"
            << "  progress: ironflight campaign status " << dir << "\n"
            << "  logs:     " << (fs::path(dir) / "slurm" / "logs").string() << "\n";
  return 0;
}

int campaignStatusCommand(const std::vector<std::string>& args) {
  const auto app_ptr =
      makeApp("campaign status",
              "A campaign's progress: samples done out of all, by verdict; its Slurm array tasks still pending or\n"
              "running (squeue); the chunks that still have samples without a result.");
  CLI::App& app = *app_ptr;
  std::string dir;
  app.add_option("DIR", dir, "campaign directory")->required()->check(CLI::ExistingDirectory);
  if (!parse(app, args)) return 0;

  const auto samples = cp::scanCampaign(dir);
  const int n = static_cast<int>(samples.size());
  int done = 0;
  for (const auto& s : samples) done += s.done ? 1 : 0;
  std::cout << "campaign " << cp::campaignName(dir) << ": " << done << "/" << n << " samples done";
  const auto counts = cp::verdictCounts(samples);
  if (!counts.empty()) {
    std::cout << " (";
    bool first = true;
    for (const auto& [verdict, count] : counts) {
      std::cout << (first ? "" : ", ") << verdict << " " << count;
      first = false;
    }
    std::cout << ")";
  }
  std::cout << "\n";
  if (!fs::exists(jobsPath(dir))) {
    std::cout << "slurm: not submitted (no " << jobsPath(dir) << ")\n";
    return 0;
  }
  const cp::SlurmJobs jobs = cp::readSlurmJobs(jobsPath(dir));
  std::vector<std::string> ids;
  for (const auto& s : jobs.submissions) ids.push_back(s.job_id);
  const QueuedTasks q = queuedTasks(jobs);
  std::vector<int> active;
  if (!q.known) {
    std::cout << "slurm: " << q.error << "\n";
  } else {
    std::vector<int> pending, running;
    for (const auto& [k, state] : q.state_of_chunk) {
      (state == "PENDING" ? pending : running).push_back(k);
      active.push_back(k);
    }
    std::cout << "slurm: jobs";
    for (const auto& id : ids) std::cout << " " << id;
    std::cout << "; array tasks pending " << pending.size() << (pending.empty() ? "" : " [" + joined(pending) + "]")
              << ", running " << running.size() << (running.empty() ? "" : " [" + joined(running) + "]") << "\n";
  }
  const auto incomplete = cp::incompleteChunks(samples, jobs.chunks);
  std::cout << "chunks incomplete: " << incomplete.size() << " of " << jobs.chunks
            << (incomplete.empty() ? "" : " [" + joined(incomplete) + "]") << "\n";
  if (q.known) {
    const auto stalled = cp::incompleteChunks(samples, jobs.chunks, active);
    if (!stalled.empty())
      std::cout << "  " << stalled.size() << " with no task queued or running [" << joined(stalled)
                << "]: ironflight campaign submit " << jobs.campaign_file << " --out " << dir << " --resubmit\n";
  }
  return 0;
}

int campaignCollectCommand(const std::vector<std::string>& args) {
  const auto app_ptr =
      makeApp("campaign collect",
              "Gathers every sample's result.yaml of a campaign directory into one table (YAML, or CSV when the\n"
              "output ends in .csv), checks that each sample has exactly one result, and names the samples that\n"
              "are missing or were started more than once (attempts.log). Exit code 1 when results are missing.");
  CLI::App& app = *app_ptr;
  std::string dir, output;
  app.add_option("DIR", dir, "campaign directory")->required()->check(CLI::ExistingDirectory);
  app.add_option("--output", output, "the table (default DIR/results.yaml; .csv for CSV)");
  if (!parse(app, args)) return 0;

  const auto samples = cp::scanCampaign(dir);
  const std::string name = cp::campaignName(dir);
  // A result directory that samples.yaml does not know would be a result collected for no sample.
  std::set<std::string> known, strays;
  for (const auto& s : samples) known.insert(s.name);
  if (fs::is_directory(fs::path(dir) / "samples"))
    for (const auto& e : fs::directory_iterator(fs::path(dir) / "samples"))
      if (e.is_directory() && !known.count(e.path().filename().string()) && fs::exists(e.path() / "result.yaml"))
        strays.insert(e.path().filename().string());

  if (output.empty()) output = (fs::path(dir) / "results.yaml").string();
  const bool csv = fs::path(output).extension() == ".csv";
  {
    const std::string tmp = output + ".tmp";
    std::ofstream f(tmp, std::ios::trunc);
    f << (csv ? cp::resultsTableCsv(samples) : cp::resultsTableYaml(name, samples));
    if (!f.flush()) throw std::runtime_error(output + ": cannot be written");
    f.close();
    fs::rename(tmp, output);
  }

  std::vector<std::string> missing, repeated;
  int collected = 0;
  for (const auto& s : samples) {
    if (!s.done) missing.push_back(s.name);
    collected += s.done ? 1 : 0;
    if (s.attempts > 1) repeated.push_back(s.name + " (" + std::to_string(s.attempts) + " starts)");
  }
  std::cout << "campaign " << name << ": " << collected << "/" << samples.size() << " results collected into " << output
            << "\n";
  const auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  };
  if (!repeated.empty())
    std::cout << "started more than once (interrupted, then rerun; one result each): " << list(repeated) << "\n";
  if (!strays.empty())
    std::cout << "results of samples not in samples.yaml: " << list({strays.begin(), strays.end()}) << "\n";
  if (!missing.empty()) std::cout << "missing " << missing.size() << ": " << list(missing) << "\n";
  return missing.empty() && strays.empty() ? 0 : 1;
}

}  // namespace ironflight::cli
