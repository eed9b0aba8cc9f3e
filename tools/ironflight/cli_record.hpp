// ironflight record / bag info / report, and the recording hook of
// `ironflight launch` (run.record in a launch config, or --record [DIR]).
// Thin: the work is in tools/bag (bag.hpp, recorder.hpp) and tools/report.
#pragma once

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <ctime>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "cli.hpp"
#include "ironflight/bag/bag.hpp"
#include "ironflight/bag/recorder.hpp"
#include "ironflight/framework/launch_config.hpp"
#include "ironflight/framework/names.hpp"
#include "ironflight/report/flight_report.hpp"

namespace ironflight::cli {

namespace record_detail {
inline std::atomic<bool> g_stop{false};
inline void onSignal(int) { g_stop = true; }

inline std::string defaultBagName() {
  // As ros2 bag record: rosbag2_YYYY_MM_DD-HH_MM_SS.
  return framework::expandRecordPath("rosbag2_${stamp}", "", std::time(nullptr));
}

inline void printSummary(const bag::BagMetadata& m, const std::string& dir) {
  std::cout << "[record] " << m.message_count << " messages on " << m.topics_with_message_count.size()
            << " topics recorded in " << dir << std::endl;
}
}  // namespace record_detail

inline int recordCommand(const std::vector<std::string>& argv_in) {
  const char* help =
      "usage: ironflight record [-o DIR] [--topics T1 T2 ...] [--exclude REGEX] [--duration S]\n"
      "                         [--use-sim-time] [--include-hidden-topics] [--include-internal]\n"
      "  Records topics of the ROS graph into a rosbag2 bag (sqlite3, as ROS 2 Humble writes it),\n"
      "  as 'ros2 bag record -a' (or with the listed topics). Topics appearing later are recorded too.\n"
      "  -o, --output DIR         bag directory (default rosbag2_YYYY_MM_DD-HH_MM_SS); must not exist\n"
      "  --topics T1 T2 ...       record only these topics (default: every topic)\n"
      "  --exclude REGEX          do not record topics matching REGEX (ECMAScript)\n"
      "  --duration S             stop after S seconds (default: until Ctrl-C)\n"
      "  --use-sim-time           stamp messages with /clock time\n"
      "  --include-hidden-topics  also record topics with a token starting with '_'\n"
      "  --include-internal       also record the framework's lockstep traffic (/lockstep/ack)\n"
      "Then: 'ironflight bag info DIR', 'ironflight report DIR'.\n";
  // --topics takes every following argument up to the next option.
  std::vector<std::string> argv, topics;
  for (std::size_t i = 0; i < argv_in.size(); ++i) {
    if (argv_in[i] == "--topics") {
      while (i + 1 < argv_in.size() && argv_in[i + 1].rfind("-", 0) != 0) topics.push_back(argv_in[++i]);
      if (topics.empty()) throw UsageError("--topics needs at least one topic name");
    } else {
      argv.push_back(argv_in[i]);
    }
  }
  Args a(argv, {"-o", "--output", "--exclude", "--duration"},
         {"--help", "-h", "--use-sim-time", "--include-hidden-topics", "--include-internal", "-a", "--all"});
  if (a.flag("--help") || a.flag("-h")) {
    std::cout << help;
    return 0;
  }
  if (!a.positional().empty()) {
    // As ros2 bag record: positional arguments are topics.
    topics.insert(topics.end(), a.positional().begin(), a.positional().end());
  }
  const double duration = a.number("--duration", 0.0);
  if (duration < 0) throw UsageError("--duration must be >= 0");
  bag::RecorderOptions ro;
  ro.output_dir = a.value("-o", a.value("--output", record_detail::defaultBagName()));
  for (auto& t : topics) ro.topics.push_back(framework::expandTopicName(t, "ironflight_cli", "/"));
  ro.exclude_regex = a.value("--exclude", "");
  ro.use_sim_time = a.flag("--use-sim-time");
  ro.include_hidden_topics = a.flag("--include-hidden-topics");
  ro.include_internal_topics = a.flag("--include-internal");
  ro.node_name = "_ironflight_record_" + std::to_string(::getpid());
  framework::ContextOptions co = framework::ContextOptions::fromEnvironment();
  co.participant_name = "ironflight_record";
  std::signal(SIGINT, record_detail::onSignal);
  std::signal(SIGTERM, record_detail::onSignal);
  bag::Recorder recorder(co, ro);
  recorder.start();
  std::cout << "[record] recording to " << recorder.path() << (duration > 0 ? "" : " (Ctrl-C to stop)") << std::endl;
  const auto start = std::chrono::steady_clock::now();
  std::size_t announced = 0;
  std::set<std::string> printed;
  while (!record_detail::g_stop) {
    if (duration > 0 && std::chrono::steady_clock::now() - start >= std::chrono::duration<double>(duration)) break;
    const auto topics_now = recorder.recordedTopics();
    if (topics_now.size() != announced) {
      for (const auto& t : topics_now) {
        if (printed.insert(t.name).second)
          std::cout << "[record] subscribed to topic '" << t.name << "' [" << t.type << "] ("
                    << (t.reliable ? "reliable" : "best effort") << ", "
                    << (t.transient_local ? "transient local" : "volatile") << ")" << std::endl;
      }
      announced = topics_now.size();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const bag::BagMetadata m = recorder.stop();
  record_detail::printSummary(m, recorder.path());
  return 0;
}

inline int bagCommand(const std::vector<std::string>& argv) {
  const char* help =
      "usage: ironflight bag info DIR\n"
      "       ironflight bag reindex DIR\n"
      "  info     prints a bag's files, size, storage, duration, start and end, message count and\n"
      "           topics (type, count, serialization format), as 'ros2 bag info DIR'. A recording\n"
      "           that was killed before it closed is read from its database (every committed message).\n"
      "  reindex  rebuilds DIR/metadata.yaml from the bag's .db3 files, as 'ros2 bag reindex DIR':\n"
      "           for a recording that died before closing.\n";
  Args a(argv, {}, {"--help", "-h"});
  if (a.flag("--help") || a.flag("-h")) {
    std::cout << help;
    return 0;
  }
  const auto& p = a.positional();
  if (p.empty() || (p[0] != "info" && p[0] != "reindex"))
    throw UsageError("expected 'bag info DIR' or 'bag reindex DIR'");
  if (p.size() != 2) throw UsageError("expected one bag directory");
  if (p[0] == "reindex") {
    const bag::BagMetadata m = bag::reindexBag(p[1]);
    std::cout << "[bag] reindexed " << p[1] << ": " << m.message_count << " messages on "
              << m.topics_with_message_count.size() << " topics in " << m.relative_file_paths.size()
              << " file(s); wrote " << p[1] << "/metadata.yaml" << std::endl;
    return 0;
  }
  const bag::BagReader reader(p[1]);
  if (reader.recovered())
    std::cerr << "[bag] note: this recording was not closed (killed or crashed); figures read from its database. "
                 "'ironflight bag reindex "
              << p[1] << "' rewrites its metadata.yaml\n";
  std::cout << bag::formatBagInfo(reader.metadata());
  return 0;
}

inline int reportCommand(const std::vector<std::string>& argv) {
  const char* help =
      "usage: ironflight report BAG_DIR [-o OUT_DIR] [--airborne-margin M]\n"
      "  Flight report from a recording: CoM position, base orientation, jet thrust with alpha and\n"
      "  safety events vs time (PNG, via gnuplot) and one self-contained OUT_DIR/report.html with a\n"
      "  summary table. Messages are decoded with the run-time IDL reflection (IRONFLIGHT_IDL_DIR).\n"
      "  -o DIR               output directory (default BAG_DIR_report)\n"
      "  --airborne-margin M  CoM height above its initial value that counts as airborne (default 0.05 m)\n";
  Args a(argv, {"-o", "--output", "--airborne-margin"}, {"--help", "-h"});
  if (a.flag("--help") || a.flag("-h")) {
    std::cout << help;
    return 0;
  }
  if (a.positional().size() != 1) throw UsageError("expected one bag directory");
  report::ReportOptions o;
  o.bag_dir = a.positional()[0];
  o.output_dir = a.value("-o", a.value("--output", ""));
  o.airborne_margin_m = a.number("--airborne-margin", 0.05);
  const auto r = report::writeFlightReport(o);
  for (const auto& n : r.notes) std::cout << "[report] note: " << n << "\n";
  const auto& s = r.summary;
  std::cout << "[report] duration " << s.duration_s << " s";
  if (s.has_com) std::cout << ", max CoM z " << s.max_com_z_m << " m, airborne " << s.time_airborne_s << " s";
  if (s.has_attitude_error) std::cout << ", max attitude error " << s.max_attitude_error_rad << " rad";
  std::cout << ", " << s.safety_events << " safety events\n";
  for (const auto& p : r.png_files) std::cout << "[report] wrote " << p << "\n";
  std::cout << "[report] wrote " << r.html_file << std::endl;
  return 0;
}

// ---- the launch hook ----------------------------------------------------------

// `--record [DIR]` on ironflight launch: removes it from argv. DIR is taken
// from --record=DIR, or from the next argument unless that is an option or an
// existing file (the launch config). Returns nullopt without --record, "" for
// --record without DIR.
inline std::optional<std::string> takeRecordFlag(std::vector<std::string>& argv) {
  std::optional<std::string> out;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    if (argv[i].rfind("--record=", 0) == 0) {
      out = argv[i].substr(9);
      argv.erase(argv.begin() + static_cast<long>(i));
      --i;
    } else if (argv[i] == "--record") {
      out = "";
      struct stat st {};
      if (i + 1 < argv.size() && argv[i + 1].rfind("-", 0) != 0 &&
          !(::stat(argv[i + 1].c_str(), &st) == 0 && S_ISREG(st.st_mode))) {
        out = argv[i + 1];
        argv.erase(argv.begin() + static_cast<long>(i) + 1);
      }
      argv.erase(argv.begin() + static_cast<long>(i));
      --i;
    }
  }
  return out;
}

// Starts recording the launch's whole run when run.record.enabled or --record
// asks for it (nullptr otherwise). Same domain and network as the launch.
inline std::unique_ptr<bag::Recorder> startLaunchRecording(const framework::LaunchConfig& c,
                                                           const std::optional<std::string>& flag,
                                                           bool include_internal, framework::ContextOptions options) {
  if (!c.record.enabled && !flag) return nullptr;
  bag::RecorderOptions ro;
  ro.output_dir =
      framework::expandRecordPath(flag && !flag->empty() ? *flag : c.record.path, c.name, std::time(nullptr));
  ro.topics = c.record.topics;
  ro.exclude_regex = c.record.exclude;
  ro.include_internal_topics = include_internal || c.record.include_internal;
  ro.use_sim_time = c.use_sim_time;
  options.participant_name = c.name + "/recorder";
  auto r = std::make_unique<bag::Recorder>(options, ro);
  r->start();
  // Discover the launch's participants and subscribe before any transition.
  r->waitUntilSubscribed(std::chrono::seconds(3), std::chrono::milliseconds(500));
  std::cout << "[launch] recording to " << r->path() << std::endl;
  return r;
}

inline void finishLaunchRecording(std::unique_ptr<bag::Recorder>& r) {
  if (!r) return;
  const bag::BagMetadata m = r->stop();
  std::cout << "[launch] recorded " << m.message_count << " messages on " << m.topics_with_message_count.size()
            << " topics: " << r->path() << " (ironflight bag info " << r->path() << ")" << std::endl;
  r.reset();
}

}  // namespace ironflight::cli
