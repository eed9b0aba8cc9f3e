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

inline int recordCommand(const std::vector<std::string>& argv) {
  auto app = makeApp("record",
                     "Records topics of the ROS graph into a rosbag2 bag (sqlite3, as ROS 2 Humble writes it),\n"
                     "as 'ros2 bag record -a' (or with the listed topics). Topics appearing later are recorded too.");
  app->footer("Then: 'ironflight bag info DIR', 'ironflight report DIR'.");
  std::vector<std::string> topics, listed;
  double duration = 0.0;
  bool all = false;
  bag::RecorderOptions ro;
  ro.output_dir = record_detail::defaultBagName();
  app->add_option("TOPICS", topics, "topics to record, as ros2 bag record takes them (default: every topic)");
  app->add_option("-o,--output", ro.output_dir, "bag directory (default rosbag2_YYYY_MM_DD-HH_MM_SS); must not exist")
      ->default_str("");
  app->add_option("--topics", listed, "record only these topics (default: every topic)");
  app->add_flag("-a,--all", all, "record every topic (the default)");
  app->add_option("--exclude", ro.exclude_regex, "do not record topics matching REGEX (ECMAScript)")
      ->type_name("REGEX");
  app->add_option("--duration", duration, "stop after S seconds (0: until Ctrl-C)")->check(nonNegative());
  app->add_flag("--use-sim-time", ro.use_sim_time, "stamp messages with /clock time");
  app->add_flag("--include-hidden-topics", ro.include_hidden_topics,
                "also record topics with a token starting with '_'");
  app->add_flag("--include-internal", ro.include_internal_topics,
                "also record the framework's lockstep traffic (/lockstep/ack)");
  if (!parse(*app, argv)) return 0;
  topics.insert(topics.end(), listed.begin(), listed.end());
  for (auto& t : topics) ro.topics.push_back(framework::expandTopicName(t, "ironflight_cli", "/"));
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
  auto app = makeApp("bag", "Reads and repairs rosbag2 bags, as 'ros2 bag'.");
  app->require_subcommand(1);
  std::string dir;
  auto* info = app->add_subcommand(
      "info",
      "print a bag's files, size, storage, duration, start and end, message count and topics (type, count, "
      "serialization format), as 'ros2 bag info DIR'. A recording that was killed before it closed is read from its "
      "database (every committed message).");
  auto* reindex = app->add_subcommand(
      "reindex",
      "rebuild DIR/metadata.yaml from the bag's .db3 files, as 'ros2 bag reindex DIR': for a recording that died "
      "before closing");
  for (CLI::App* sub : {info, reindex}) sub->add_option("DIR", dir, "bag directory")->required();
  if (!parse(*app, argv)) return 0;
  if (reindex->parsed()) {
    const bag::BagMetadata m = bag::reindexBag(dir);
    std::cout << "[bag] reindexed " << dir << ": " << m.message_count << " messages on "
              << m.topics_with_message_count.size() << " topics in " << m.relative_file_paths.size()
              << " file(s); wrote " << dir << "/metadata.yaml" << std::endl;
    return 0;
  }
  const bag::BagReader reader(dir);
  if (reader.recovered())
    std::cerr << "[bag] note: this recording was not closed (killed or crashed); figures read from its database. "
                 "'ironflight bag reindex "
              << dir << "' rewrites its metadata.yaml\n";
  std::cout << bag::formatBagInfo(reader.metadata());
  return 0;
}

inline int reportCommand(const std::vector<std::string>& argv) {
  auto app = makeApp("report",
                     "Flight report from a recording: CoM position, base orientation, jet thrust with alpha and\n"
                     "safety events vs time (PNG, via gnuplot) and one self-contained OUT_DIR/report.html with a\n"
                     "summary table. Messages are decoded with the run-time IDL reflection (IRONFLIGHT_IDL_DIR).");
  report::ReportOptions o;
  o.airborne_margin_m = 0.05;
  app->add_option("BAG_DIR", o.bag_dir, "the recording")->required();
  app->add_option("-o,--output", o.output_dir, "output directory (default BAG_DIR_report)")->type_name("DIR");
  app->add_option("--airborne-margin", o.airborne_margin_m,
                  "CoM height above its initial value that counts as airborne [m]");
  if (!parse(*app, argv)) return 0;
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
