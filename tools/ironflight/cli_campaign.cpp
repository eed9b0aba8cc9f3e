// ironflight campaign run FILE: a Monte Carlo campaign on one machine
// (docs/campaigns.md). Each sample is a child `ironflight launch` of the
// sample's own launch config (lockstep, so deterministic) on a DDS domain of
// its own, loopback only, N at a time; results in the campaign directory
// (libs/campaign, the contract with submit/status/collect and report).
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>
#include <tuple>

#include "cli.hpp"
#include "ironflight/campaign/campaign_dir.hpp"
#include "ironflight/campaign/campaign_file.hpp"
#include "ironflight/campaign/domain_lock.hpp"
#include "ironflight/campaign/figures.hpp"
#include "ironflight/campaign/sample_setup.hpp"

namespace ironflight::cli {
namespace fs = std::filesystem;
using namespace ironflight::campaign;
using Clock = std::chrono::steady_clock;

namespace {

const char* kCampaignUsage = R"(usage: ironflight campaign <verb> [options]

verbs:
  run FILE [--out DIR] [-j N] [--chunk K --chunks M] [--replay NAME]
                 run a campaign's samples on this machine (resumable)
  submit | status | collect
                 the campaign as a Slurm job array (docs/campaigns.md, "Running on Slurm")
  report DIR     the campaign's HTML report (docs/campaigns.md, "Reading the report")

Run 'ironflight campaign <verb> --help' for a verb's options.
)";

std::atomic<int> g_signals{0};
void onSignal(int) { g_signals.fetch_add(1); }

std::string selfPath() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("ironflight") : p.string();
}

std::string shellQuote(const std::string& s) {
  if (s.find_first_of(" \t'\"$\\") == std::string::npos) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string formatDuration(double s) {
  if (!std::isfinite(s) || s < 0) return "--";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t % 3600) / 60);
  else std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  return buf;
}

// One child `ironflight launch`: its own process group, its domain in the environment, output to a log file.
pid_t startLaunch(const std::vector<std::string>& argv, int domain, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::setpgid(0, 0);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    const int fd = ::open(log.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) ::dup2(null, 0);
    ::setenv("ROS_DOMAIN_ID", std::to_string(domain).c_str(), 1);
    ::setenv("ROS_LOCALHOST_ONLY", "1", 1);  // loopback only, whatever the config says
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    std::fprintf(stderr, "exec %s: %s\n", args[0], std::strerror(errno));
    ::_exit(127);
  }
  ::setpgid(pid, pid);
  return pid;
}

// How a child ended, in words ("" for exit code 0).
std::string exitDescription(int status) {
  if (WIFEXITED(status))
    return WEXITSTATUS(status) == 0 ? "" : "launch exited with code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return "launch killed by signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  return "launch ended abnormally";
}

// The arguments of a sample's launch: summary (and recording) into its folder.
std::vector<std::string> launchArgs(const std::string& launch_yaml, const std::string& summary,
                                    const std::string& bag) {
  std::vector<std::string> a = {selfPath(), "launch", launch_yaml, "--summary", summary};
  if (!bag.empty()) a.insert(a.end(), {"--record", bag});
  return a;
}

struct RunOptions {
  std::string file, out, replay, domains = "100-219";
  int jobs = 1, chunk = 0, chunks = 1;
};

// One sample in flight.
struct Slot {
  std::unique_ptr<DomainLock> domain;
  pid_t pid = -1;
  Sample sample;
  bool recording_rerun = false;  // the second run that records a failed sample
  Judgement first;               // the first run's judgement (a recording rerun keeps it)
  double first_wall_s = 0.0;
  Clock::time_point started;
  bool interrupted = false, timed_out = false;
  Clock::time_point signalled;
};

// --domains FIRST-LAST.
std::pair<int, int> parseDomains(const std::string& text) {
  const auto dash = text.find('-');
  try {
    if (dash == std::string::npos) throw std::invalid_argument(text);
    return {std::stoi(text.substr(0, dash)), std::stoi(text.substr(dash + 1))};
  } catch (const std::exception&) {
    throw UsageError("--domains takes FIRST-LAST (e.g. 100-219), not '" + text + "'");
  }
}

class Runner {
 public:
  Runner(const CampaignFile& c, RunOptions o, std::string dir) : c_(c), o_(std::move(o)), dir_(std::move(dir)) {
    std::tie(first_domain_, last_domain_) = parseDomains(o_.domains);
    tty_ = ::isatty(2);
  }

  int run(const std::vector<Sample>& all) {
    const auto [first, last] = chunkRange(static_cast<int>(all.size()), o_.chunk, o_.chunks);
    std::vector<Sample> pending = pendingSamples(dir_, all, first, last);
    total_ = last - first;
    done_before_ = total_ - static_cast<int>(pending.size());
    std::cerr << "[campaign] " << c_.name << ": " << all.size() << " samples";
    if (o_.chunks > 1)
      std::cerr << ", chunk " << o_.chunk << " of " << o_.chunks << " [" << first << ", " << last << ")";
    std::cerr << ", " << done_before_ << " done, " << pending.size() << " to run, -j " << o_.jobs << " -> " << dir_
              << std::endl;
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    slots_.resize(static_cast<std::size_t>(o_.jobs));
    for (auto& s : slots_) s.domain = std::make_unique<DomainLock>(first_domain_, last_domain_);
    start_ = Clock::now();
    std::size_t next = 0;
    auto last_draw = Clock::now() - std::chrono::seconds(10);
    while (true) {
      const bool stopping = g_signals.load() > 0;
      if (!stopping)
        for (auto& s : slots_)
          if (s.pid < 0 && next < pending.size()) startSample(s, pending[next++]);
      if (stopping) interruptAll();
      reap();
      checkTimeouts();
      const bool busy = std::any_of(slots_.begin(), slots_.end(), [](const Slot& s) { return s.pid > 0; });
      if (!busy && (stopping || next >= pending.size())) break;
      if (tty_ && Clock::now() - last_draw > std::chrono::seconds(1)) {
        drawProgress();
        last_draw = Clock::now();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (tty_) std::cerr << "\n";
    const double wall = std::chrono::duration<double>(Clock::now() - start_).count();
    const double rate = wall > 0 ? 60.0 * done_now_ / wall : 0.0;
    std::cerr << "[campaign] " << c_.name << ": " << done_now_ << " samples run (" << pass_ << " PASS, " << fail_
              << " FAIL, " << error_ << " ERROR), " << (done_before_ + done_now_) << " of " << total_ << " done, wall "
              << std::fixed;
    std::cerr.precision(1);
    std::cerr << wall << " s, " << std::setprecision(2) << rate << " samples per minute (-j " << o_.jobs << ")"
              << std::endl;
    std::cerr.unsetf(std::ios::floatfield);
    if (g_signals.load() > 0) {
      std::cerr << "[campaign] interrupted: run the same command again to continue" << std::endl;
      return 130;
    }
    return fail_ + error_ > 0 ? 1 : 0;
  }

 private:
  std::string sdir(const Sample& s) const { return sampleDir(dir_, s.name); }

  void startSample(Slot& slot, const Sample& s) {
    const std::string d = sdir(s);
    // Leftovers of an interrupted attempt (no result.yaml): the sample runs again from scratch.
    for (const char* f : {"summary.yaml", "bag", "bag.summary.yaml", "launch.log", "record.log"})
      fs::remove_all(d + "/" + f);
    appendAttempt(dir_, s.name);
    auto domain = std::move(slot.domain);
    slot = Slot();
    slot.domain = std::move(domain);
    slot.sample = s;
    slot.started = Clock::now();
    try {
      const std::string launch = writeSampleRun(c_, s, d);
      slot.pid = startLaunch(launchArgs(launch, d + "/summary.yaml", ""), slot.domain->id(), d + "/launch.log");
    } catch (const std::exception& e) {
      finish(slot, Judgement{"ERROR", std::string("sample set-up: ") + e.what(), {}, {}}, 0.0, "");
    }
  }

  // The recorded rerun of a failed sample (lockstep: the same flight), its bag kept for replay.
  void startRecording(Slot& slot) {
    const std::string d = sdir(slot.sample);
    slot.recording_rerun = true;
    slot.started = Clock::now();
    slot.pid = startLaunch(launchArgs(d + "/launch.yaml", d + "/bag.summary.yaml", d + "/bag"), slot.domain->id(),
                           d + "/record.log");
  }

  void reap() {
    for (auto& slot : slots_) {
      if (slot.pid <= 0) continue;
      int status = 0;
      const pid_t r = ::waitpid(slot.pid, &status, WNOHANG);
      if (r != slot.pid) continue;
      slot.pid = -1;
      const double wall = std::chrono::duration<double>(Clock::now() - slot.started).count();
      if (slot.interrupted && !slot.timed_out) continue;  // stopped by the user: no result, the sample runs again
      const std::string d = sdir(slot.sample);
      if (slot.recording_rerun) {
        Judgement j = slot.first;
        const Judgement again = judgeSummary(d + "/bag.summary.yaml", c_, slot.sample);
        if (again.verdict != j.verdict || again.figures != j.figures)
          j.reason += " (the recorded rerun differed: " + again.verdict + ")";
        finish(slot, j, slot.first_wall_s, d + "/bag");
        continue;
      }
      Judgement j = judgeSummary(d + "/summary.yaml", c_, slot.sample);
      const std::string exit = exitDescription(status);
      if (slot.timed_out) {
        j.verdict = "ERROR";
        j.reason = "timed out after " + std::to_string(static_cast<int>(c_.timeout_s)) + " s of wall time";
      } else if (!exit.empty() && j.verdict == "PASS") {
        j.verdict = "FAIL";
        j.reason = exit;
      } else if (!exit.empty() && j.verdict == "ERROR") {
        j.reason += " (" + exit + ")";
      }
      if (j.verdict != "PASS" && !slot.timed_out) {
        slot.first = j;
        slot.first_wall_s = wall;
        startRecording(slot);
        continue;
      }
      finish(slot, j, wall, "");
    }
  }

  void finish(Slot& slot, const Judgement& j, double wall, const std::string& bag) {
    SampleResult r;
    r.index = slot.sample.index;
    r.name = slot.sample.name;
    r.verdict = j.verdict;
    r.reason = j.reason;
    r.parameters = slot.sample.parameters;
    r.figures = j.figures;
    r.fired_rules = j.fired_rules;
    r.wall_time_s = wall;
    r.replay = "ironflight campaign run " + shellQuote(fs::absolute(c_.file).lexically_normal().string()) + " --out " +
               shellQuote(fs::absolute(dir_).lexically_normal().string()) + " --replay " + slot.sample.name;
    r.recording = !bag.empty() && fs::exists(bag) ? bag : "";
    const std::string summary = sdir(slot.sample) + "/summary.yaml";
    r.summary = fs::exists(summary) ? summary : "";
    writeResult(dir_, r);
    ++done_now_;
    (r.verdict == "PASS" ? pass_ : r.verdict == "FAIL" ? fail_ : error_)++;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    const double rate = elapsed > 0 ? 60.0 * done_now_ / elapsed : 0.0;
    const int remaining = total_ - done_before_ - done_now_;
    std::ostringstream line;
    line << "[campaign] " << (done_before_ + done_now_) << "/" << total_ << " " << r.name << " " << r.verdict;
    line.setf(std::ios::fixed);
    line.precision(1);
    line << " " << wall << " s";
    if (!r.reason.empty()) line << " (" << r.reason << ")";
    line.precision(2);
    line << "  " << rate << " samples/min, ETA " << formatDuration(rate > 0 ? 60.0 * remaining / rate : std::nan(""));
    if (tty_) std::cerr << "\r\033[K";
    std::cerr << line.str() << std::endl;
  }

  void drawProgress() {
    const int done = done_before_ + done_now_;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    const double rate = elapsed > 0 ? 60.0 * done_now_ / elapsed : 0.0;
    const int remaining = total_ - done;
    constexpr int kWidth = 30;
    const int filled = total_ > 0 ? kWidth * done / total_ : kWidth;
    std::string running;
    for (const auto& s : slots_)
      if (s.pid > 0) running += " " + s.sample.name + (s.recording_rerun ? "(rec)" : "");
    char buf[128];
    std::snprintf(buf, sizeof buf, "%d/%d  %.2f samples/min  ETA %s", done, total_, rate,
                  formatDuration(rate > 0 ? 60.0 * remaining / rate : std::nan("")).c_str());
    std::cerr << "\r\033[K[" << std::string(static_cast<std::size_t>(filled), '=')
              << std::string(static_cast<std::size_t>(kWidth - filled), ' ') << "] " << buf << "  running:" << running
              << std::flush;
  }

  // First signal: SIGINT to every child (the launcher shuts the jets and the graph down); a second one, or 60 s: SIGKILL.
  void interruptAll() {
    for (auto& s : slots_) {
      if (s.pid <= 0) continue;
      if (!s.interrupted) {
        s.interrupted = true;
        s.signalled = Clock::now();
        ::kill(-s.pid, SIGINT);
      } else if (g_signals.load() > 1 || Clock::now() - s.signalled > std::chrono::seconds(60)) {
        ::kill(-s.pid, SIGKILL);
      }
    }
  }

  void checkTimeouts() {
    for (auto& s : slots_) {
      if (s.pid <= 0) continue;
      const double wall = std::chrono::duration<double>(Clock::now() - s.started).count();
      if (!s.interrupted && wall > c_.timeout_s) {
        s.interrupted = s.timed_out = true;
        s.signalled = Clock::now();
        ::kill(-s.pid, SIGINT);
      } else if (s.timed_out && Clock::now() - s.signalled > std::chrono::seconds(30)) {
        ::kill(-s.pid, SIGKILL);
      }
    }
  }

  const CampaignFile& c_;
  RunOptions o_;
  std::string dir_;
  int first_domain_ = 100, last_domain_ = 219;
  bool tty_ = false;
  std::vector<Slot> slots_;
  Clock::time_point start_;
  int total_ = 0, done_before_ = 0, done_now_ = 0, pass_ = 0, fail_ = 0, error_ = 0;
};

// --replay NAME: runs one sample again into DIR/samples/NAME/replay and compares its figures with result.yaml's.
int replaySample(const CampaignFile& c, const RunOptions& o, const std::string& dir, const std::vector<Sample>& all) {
  const auto it = std::find_if(all.begin(), all.end(), [&](const Sample& s) { return s.name == o.replay; });
  if (it == all.end()) throw UsageError("no sample '" + o.replay + "' in " + dir + "/samples.yaml");
  const std::string d = sampleDir(dir, it->name) + "/replay";
  fs::remove_all(d);
  const std::string launch = writeSampleRun(c, *it, d);
  const auto [first, last] = parseDomains(o.domains);
  DomainLock domain(first, last);
  std::cerr << "[campaign] replaying " << it->name << " (domain " << domain.id() << ", log " << d << "/launch.log)"
            << std::endl;
  const auto started = Clock::now();
  const pid_t pid = startLaunch(launchArgs(launch, d + "/summary.yaml", ""), domain.id(), d + "/launch.log");
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
  const double wall = std::chrono::duration<double>(Clock::now() - started).count();
  const Judgement j = judgeSummary(d + "/summary.yaml", c, *it);
  std::cout << it->name << ": " << j.verdict << (j.reason.empty() ? "" : " (" + j.reason + ")") << ", wall " << wall
            << " s\n";
  const std::string stored = resultPath(dir, it->name);
  if (!fs::exists(stored)) {
    std::cout.precision(17);
    for (const auto& [k, v] : j.figures) std::cout << "  " << k << ": " << v << "\n";
    std::cout << "no stored result to compare with (" << stored << ")\n";
    return j.verdict == "PASS" ? 0 : 1;
  }
  const SampleResult r = readResult(stored);
  int differ = 0, compared = 0;
  std::cout.precision(17);
  for (const auto& [k, v] : r.figures) {
    if (isWallClockFigure(k)) continue;
    ++compared;
    const auto f = j.figures.find(k);
    const bool same = f != j.figures.end() && f->second == v;  // bit for bit (both read from 17 digits)
    if (!same) ++differ;
    std::cout << "  " << k << ": " << v << (same ? "  identical" : "  DIFFERS: replay ")
              << (same                   ? ""
                  : f == j.figures.end() ? std::string("missing")
                                         : std::to_string(f->second))
              << "\n";
  }
  const bool verdict_same = r.verdict == j.verdict;
  std::cout << (differ == 0 && verdict_same ? "replay identical: " : "replay DIFFERS: ") << compared
            << " figures compared, " << differ << " differ; verdict " << r.verdict << " -> " << j.verdict << "\n";
  return differ == 0 && verdict_same ? 0 : 1;
}

int campaignRunCommand(const std::vector<std::string>& args) {
  const auto app_ptr = makeApp("campaign run",
                               "Runs a campaign's samples on this machine, N at a time, each a child 'ironflight "
                               "launch' on a DDS domain of its own (loopback only). Resumable: samples with a "
                               "result.yaml are skipped; Ctrl-C stops the children cleanly and the same command "
                               "continues (docs/campaigns.md).");
  CLI::App& app = *app_ptr;
  RunOptions o;
  app.add_option("file", o.file, "campaign file (YAML)")->required();
  app.add_option("--out", o.out, "campaign directory (default campaigns/<name>)");
  app.add_option("-j,--jobs", o.jobs, "samples at a time")->check(CLI::Range(1, 64));
  app.add_option("--chunk", o.chunk,
                 "run only chunk K (0-based) of --chunks M: indices [floor(K n/M), floor((K+1) n/M))");
  app.add_option("--chunks", o.chunks, "number of chunks")->check(CLI::Range(1, 1000000));
  app.add_option("--replay", o.replay, "rerun sample NAME (into DIR/samples/NAME/replay) and compare its figures");
  app.add_option("--domains", o.domains,
                 "DDS domains for the children, FIRST-LAST (default 100-219, reserved with the tests' lock files)");
  if (!parse(app, args)) return 0;
  if (o.chunk < 0 || o.chunk >= o.chunks)
    throw UsageError("--chunk " + std::to_string(o.chunk) + " is not within 0.." + std::to_string(o.chunks - 1));
  try {
    const CampaignFile c = loadCampaignFile(o.file);
    const std::string dir = o.out.empty() ? "campaigns/" + c.name : o.out;
    const std::vector<Sample> samples = prepareCampaignDir(c, dir);
    if (!o.replay.empty()) return replaySample(c, o, dir, samples);
    Runner runner(c, o, dir);
    return runner.run(samples);
  } catch (const CampaignError& e) {
    std::cerr << "ironflight campaign run: " << e.what() << std::endl;
    return 1;
  }
}

}  // namespace

int campaignCommand(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::cout << kCampaignUsage;
    return args.empty() ? 2 : 0;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "run") return campaignRunCommand(rest);
  if (args[0] == "submit") return campaignSubmitCommand(rest);
  if (args[0] == "status") return campaignStatusCommand(rest);
  if (args[0] == "collect") return campaignCollectCommand(rest);
  if (args[0] == "report") return campaignReportCommand(rest);
  std::cerr << "ironflight campaign: unknown verb '" << args[0] << "'\n" << kCampaignUsage;
  return 2;
}

}  // namespace ironflight::cli
