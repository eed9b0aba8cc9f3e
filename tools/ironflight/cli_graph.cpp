// ironflight node list / topic list|echo|hz|pub|info: the verbs and output of ros2 node / ros2 topic.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <thread>

#include <unistd.h>

#include "cli.hpp"
#include "cli_message.hpp"
#include "ironflight/framework/generic.hpp"
#include "ironflight/framework/idl_reflection.hpp"
#include "ironflight/framework/node.hpp"

namespace ironflight::cli {

using namespace framework;

namespace {
std::atomic<bool> g_interrupted{false};
void onSignal(int) { g_interrupted = true; }

bool isHidden(const std::string& fq) { return fq.find("/_") != std::string::npos; }

// Waits until the topic has a publisher; returns its DDS type name.
std::string waitForTopicType(Context& ctx, const std::string& topic, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!g_interrupted) {
    for (const auto& t : ctx.topics()) {
      if (t.name == topic && !t.is_service && t.publishers > 0) return ddsTypeName(t.type);
    }
    if (std::chrono::steady_clock::now() > deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  throw std::runtime_error("no publisher on '" + topic + "' within " + std::to_string(timeout_s) +
                           " s (give --type pkg/msg/Name to subscribe anyway)");
}
std::chrono::milliseconds seconds(double s) { return std::chrono::milliseconds(static_cast<long>(s * 1000)); }

// ros2cli's --qos-* options of topic pub (Humble's add_qos_arguments): a preset, then each policy over it.
struct QosOptions {
  std::string profile = "system_default", reliability = "system_default", durability = "system_default",
              history = "system_default";
  int depth = -1;

  void add(CLI::App& app) {
    app.add_option("--qos-profile", profile, "QoS preset to start from")
        ->check(CLI::IsMember({"system_default", "sensor_data", "services_default", "parameters", "parameter_events"}));
    app.add_option("--qos-depth", depth, "queue size of the publisher (history keep_last)")
        ->check(nonNegative())
        ->default_str("");
    app.add_option("--qos-history", history, "history policy")
        ->check(CLI::IsMember({"system_default", "keep_last", "keep_all"}));
    app.add_option("--qos-reliability", reliability, "reliability policy")
        ->check(CLI::IsMember({"system_default", "reliable", "best_effort"}));
    app.add_option("--qos-durability", durability, "durability policy")
        ->check(CLI::IsMember({"system_default", "transient_local", "volatile"}));
  }
  QosProfile profileFor() const {
    QosProfile q = profile == "sensor_data"        ? QosProfile::sensorData()
                   : profile == "parameters"       ? QosProfile::parameters()
                   : profile == "parameter_events" ? QosProfile::parameters()
                                                   : QosProfile::defaults();
    if (reliability == "reliable") q.reliable();
    if (reliability == "best_effort") q.bestEffort();
    if (durability == "transient_local") q.transientLocal();
    if (durability == "volatile") q.durabilityVolatile();
    if (history == "keep_all") q.keepAll();
    if (depth >= 0) q.keepLast(static_cast<std::size_t>(depth));
    return q;
  }
};

// A ROS duration as rclpy's str() prints it.
std::string durationText(std::int64_t ns) { return ns < 0 ? "Infinite" : std::to_string(ns) + " nanoseconds"; }

// What rclpy's TopicEndpointInfo prints (Humble: 24-byte GIDs, history not carried by discovery).
void printEndpoint(const TopicEndpoint& e, RosDistro distro) {
  const std::size_t gid_size = distro == RosDistro::Humble ? 24 : 16;
  std::string gid;
  for (std::size_t i = 0; i < gid_size; ++i) {
    char buf[4];
    std::snprintf(buf, sizeof buf, "%02x", i < e.gid.size() ? e.gid[i] : 0);
    gid += (i ? "." : "") + std::string(buf);
  }
  const char* liveliness = e.qos.liveliness == EndpointQos::Liveliness::Automatic       ? "AUTOMATIC"
                           : e.qos.liveliness == EndpointQos::Liveliness::ManualByTopic ? "MANUAL_BY_TOPIC"
                                                                                        : "MANUAL_BY_NODE";
  std::cout << "Node name: " << e.node.name << "\n"
            << "Node namespace: " << e.node.name_space << "\n"
            << "Topic type: " << e.type << "\n"
            << "Endpoint type: " << (e.is_reader ? "SUBSCRIPTION" : "PUBLISHER") << "\n"
            << "GID: " << gid << "\n"
            << "QoS profile:\n"
            << "  Reliability: " << (e.qos.reliable ? "RELIABLE" : "BEST_EFFORT") << "\n"
            << "  History (Depth): UNKNOWN\n"
            << "  Durability: " << (e.qos.transient_local ? "TRANSIENT_LOCAL" : "VOLATILE") << "\n"
            << "  Lifespan: " << durationText(e.qos.lifespan_ns) << "\n"
            << "  Deadline: " << durationText(e.qos.deadline_ns) << "\n"
            << "  Liveliness: " << liveliness << "\n"
            << "  Liveliness lease duration: " << durationText(e.qos.liveliness_lease_ns) << "\n\n";
}
}  // namespace

int nodeCommand(const std::vector<std::string>& argv) {
  auto app = makeApp("node", "The nodes of the ROS graph, as 'ros2 node'.");
  app->require_subcommand(1);
  bool all = false;
  double wait = 3.0;
  auto* list = app->add_subcommand("list", "list the nodes announced on ros_discovery_info (as 'ros2 node list')");
  list->add_flag("-a,--all", all, "include hidden nodes (names starting with '_')");
  list->add_option("--wait", wait, "longest time to wait for discovery [s]");
  if (!parse(*app, argv)) return 0;
  Context ctx(cliContextOptions());
  waitForGraph(ctx, seconds(wait));
  for (const auto& n : ctx.nodes()) {
    if (!all && isHidden(n.fullyQualified())) continue;
    std::cout << n.fullyQualified() << "\n";
  }
  return 0;
}

namespace {

int topicList(bool show_types, double wait) {
  Context ctx(cliContextOptions());
  waitForGraph(ctx, seconds(wait));
  for (const auto& t : ctx.topics()) {
    if (t.is_service) continue;
    std::cout << t.name;
    if (show_types) std::cout << " [" << t.type << "]";
    std::cout << "\n";
  }
  return 0;
}

int topicInfo(const std::string& topic_arg, bool verbose, double wait) {
  Context ctx(cliContextOptions());
  const std::string topic = expandTopicName(topic_arg, "ironflight_cli", "/");
  waitForGraph(ctx, seconds(wait));
  const TopicInfo* info = nullptr;
  const auto topics = ctx.topics();
  for (const auto& t : topics)
    if (t.name == topic && !t.is_service) info = &t;
  if (!info) throw std::runtime_error("Unknown topic '" + topic + "'");
  // As ros2 topic info: a blank line after each item with -v.
  const char* end = verbose ? "\n\n" : "\n";
  const auto endpoints = ctx.topicEndpoints(topic);
  std::cout << "Type: " << info->type << end << "Publisher count: " << info->publishers << end;
  if (verbose)
    for (const auto& e : endpoints)
      if (!e.is_reader) printEndpoint(e, ctx.options().distro);
  std::cout << "Subscription count: " << info->subscribers << end;
  if (verbose)
    for (const auto& e : endpoints)
      if (e.is_reader) printEndpoint(e, ctx.options().distro);
  return 0;
}

struct PubOptions {
  std::string topic, type, values = "{}", node_name;
  double rate = 1.0;
  int print_nth = 1;
  bool once = false;
  int times = 0;
  double wait_matching = -1;
  QosOptions qos;
};

int topicPub(const PubOptions& o) {
  IdlRegistry reg(IdlRegistry::defaultRoot());
  const std::string dds_type = ddsTypeName(o.type);
  reg.structForType(dds_type);  // an unknown type fails before anything is created
  const YAML::Node values = messageValues(o.values);
  SerializedMessage sample;
  try {
    sample.data = reg.encode(dds_type, values);
  } catch (const IdlError& e) {
    throw std::runtime_error(std::string("Failed to populate field: ") + e.what());
  }
  const std::string repr = pythonRepr(reg, dds_type, reg.decode(dds_type, sample.data));
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  Context ctx(cliContextOptions());
  Node node(ctx, o.node_name.empty() ? cliNodeName() : o.node_name, framework::toolNodeOptions());
  GenericPublisher pub(node, expandTopicName(o.topic, "ironflight_cli", "/"), dds_type, o.qos.profileFor());
  const int times = o.once ? 1 : o.times;
  if (o.wait_matching > 0 || times > 0) {
    // A bounded run waits for its readers (--wait-matching, else up to 1 s): a sample sent before discovery
    // matched them would reach no one.
    const auto deadline = std::chrono::steady_clock::now() + seconds(o.wait_matching > 0 ? o.wait_matching : 1.0);
    while (pub.matchedSubscriptions() == 0 && std::chrono::steady_clock::now() < deadline && !g_interrupted)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::cout << "publisher: beginning loop" << std::endl;
  const auto period =
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / o.rate));
  auto next = std::chrono::steady_clock::now();
  for (int count = 1; !g_interrupted && (times == 0 || count <= times); ++count) {
    // As ros2 topic pub: the first message after one period.
    next += period;
    while (!g_interrupted && std::chrono::steady_clock::now() < next)
      std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(next - std::chrono::steady_clock::now(),
                                                                                std::chrono::milliseconds(50)));
    if (g_interrupted) break;
    if (o.print_nth > 0 && count % o.print_nth == 0)
      std::cout << "publishing #" << count << ": " << repr << "\n" << std::endl;
    if (!pub.publish(sample)) throw std::runtime_error("publishing on '" + pub.topicName() + "' failed");
  }
  // Reliable samples still in flight reach their readers before the writer goes.
  const auto linger = std::chrono::steady_clock::now() + std::chrono::milliseconds(300);
  while (std::chrono::steady_clock::now() < linger) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return 0;
}

}  // namespace

int topicCommand(const std::vector<std::string>& argv) {
  auto app = makeApp("topic", "Topics of the ROS graph, as 'ros2 topic'.");
  app->require_subcommand(1);

  bool show_types = false;
  double wait = 3.0;
  auto* list = app->add_subcommand("list", "topics known from DDS discovery");
  list->add_flag("-t,--show-types", show_types, "with their types");
  list->add_option("--wait", wait, "longest time to wait for discovery [s]");

  // echo and hz
  std::string topic, type;
  double timeout = 10.0, duration = 0.0;
  long count = 0;
  std::size_t window = 10000;
  bool once = false, best_effort = false;
  auto* echo = app->add_subcommand("echo", "print each message as YAML, separated by '---'");
  auto* hz = app->add_subcommand("hz", "print the average rate, min/max period and std dev every second");
  for (CLI::App* sub : {echo, hz}) {
    sub->add_option("TOPIC", topic, "topic name (e.g. /demo/chatter)")->required();
    sub->add_option("--type", type, "message type pkg/msg/Name (default: the publisher's)");
    sub->add_option("--timeout", timeout, "how long to wait for a publisher [s]");
    sub->add_flag("--best-effort", best_effort, "subscribe best effort (for best-effort publishers)");
  }
  echo->add_flag("--once", once, "print one message and exit");
  echo->add_option("--count", count, "print N messages and exit (0: until Ctrl-C)")->check(nonNegative());
  hz->add_option("--window", window, "number of messages the statistics use");
  hz->add_option("--duration", duration, "stop after S seconds (0: until Ctrl-C)")->check(nonNegative());

  PubOptions pub_options;
  auto* pub = app->add_subcommand("pub", "publish a message on a topic (as 'ros2 topic pub')");
  pub->add_option("topic_name", pub_options.topic, "topic to publish on (e.g. /chatter)")->required();
  pub->add_option("message_type", pub_options.type, "message type (e.g. std_msgs/msg/String)")->required();
  pub->add_option("values", pub_options.values,
                  "values of the message's fields in YAML (e.g. \"{data: hello}\"); absent fields keep their "
                  "defaults");
  pub->add_option("-r,--rate", pub_options.rate, "publishing rate [Hz]")->check(positive());
  pub->add_option("-p,--print", pub_options.print_nth, "print only every N-th published message (0: none)");
  auto* once_flag = pub->add_flag("-1,--once", pub_options.once, "publish one message and exit");
  pub->add_option("-t,--times", pub_options.times, "publish this many times and exit (0: until Ctrl-C)")
      ->check(nonNegative())
      ->excludes(once_flag);
  pub->add_option("-w,--wait-matching-subscriptions", pub_options.wait_matching,
                  "wait up to S seconds for a subscription before publishing (default: 1 s with -1 or -t)")
      ->default_str("");
  pub->add_option("-n,--node-name", pub_options.node_name, "name of the publishing node (default: a hidden one)");
  pub_options.qos.add(*pub);

  bool verbose = false;
  std::string info_topic;
  auto* info = app->add_subcommand("info", "a topic's type and endpoint counts (as 'ros2 topic info')");
  info->add_option("topic_name", info_topic, "topic name (e.g. /demo/chatter)")->required();
  info->add_flag("-v,--verbose", verbose, "each endpoint's node, type, GID and QoS profile");
  info->add_option("--wait", wait, "longest time to wait for discovery [s]");

  if (!parse(*app, argv)) return 0;
  if (list->parsed()) return topicList(show_types, wait);
  if (info->parsed()) return topicInfo(info_topic, verbose, wait);
  if (pub->parsed()) return topicPub(pub_options);

  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  Context ctx(cliContextOptions());
  topic = expandTopicName(topic, "ironflight_cli", "/");
  const std::string dds_type = type.empty() ? waitForTopicType(ctx, topic, timeout) : ddsTypeName(type);
  Node node(ctx, cliNodeName(), framework::toolNodeOptions());
  QosProfile qos = QosProfile::defaults();
  if (best_effort) qos.bestEffort();

  std::mutex m;
  if (echo->parsed()) {
    IdlRegistry reg(IdlRegistry::defaultRoot());
    reg.structForType(dds_type);  // fails early, clearly, for a type we cannot decode
    const long wanted = once ? 1 : count;
    std::atomic<long> printed{0};
    auto sub = createGenericSubscription(node, topic, dds_type, qos, [&](const SerializedMessage& msg) {
      std::lock_guard<std::mutex> lock(m);
      if (wanted > 0 && printed >= wanted) return;
      try {
        std::cout << toYaml(reg.decode(dds_type, msg.data)) << "---" << std::endl;
      } catch (const std::exception& e) {
        std::cerr << "ironflight topic echo: undecodable sample (" << e.what() << ")\n";
      }
      ++printed;
    });
    Executor exec;
    exec.add(node);
    exec.spinUntil([&] { return g_interrupted || (wanted > 0 && printed >= wanted); }, std::chrono::hours(24 * 365));
    return 0;
  }

  // hz
  std::vector<double> stamps;
  auto sub = createGenericSubscription(node, topic, dds_type, qos, [&](const SerializedMessage&) {
    std::lock_guard<std::mutex> lock(m);
    stamps.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count());
    if (stamps.size() > window + 1) stamps.erase(stamps.begin());
  });
  Executor exec;
  exec.add(node);
  const auto start = std::chrono::steady_clock::now();
  auto next_report = start + std::chrono::seconds(1);
  bool reported = false;
  while (!g_interrupted) {
    exec.spinUntil([&] { return g_interrupted.load(); }, next_report - std::chrono::steady_clock::now());
    next_report += std::chrono::seconds(1);
    std::lock_guard<std::mutex> lock(m);
    if (stamps.size() < 2) {
      std::cout << "no new messages" << std::endl;
    } else {
      double mean = 0, mn = 1e9, mx = 0;
      for (std::size_t i = 1; i < stamps.size(); ++i) {
        const double d = stamps[i] - stamps[i - 1];
        mean += d;
        mn = std::min(mn, d);
        mx = std::max(mx, d);
      }
      const std::size_t n = stamps.size() - 1;
      mean /= static_cast<double>(n);
      double var = 0;
      for (std::size_t i = 1; i < stamps.size(); ++i) var += std::pow(stamps[i] - stamps[i - 1] - mean, 2);
      std::cout << std::fixed << std::setprecision(3) << "average rate: " << 1.0 / mean << "\n"
                << "\tmin: " << mn << "s max: " << mx << "s std dev: " << std::setprecision(5)
                << std::sqrt(var / static_cast<double>(n)) << "s window: " << n + 1 << std::endl;
      reported = true;
    }
    if (duration > 0 && std::chrono::steady_clock::now() - start >= std::chrono::duration<double>(duration)) break;
  }
  return reported ? 0 : 1;
}

}  // namespace ironflight::cli
