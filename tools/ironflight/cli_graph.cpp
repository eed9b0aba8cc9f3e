// ironflight node list / topic list|echo|hz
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
#include "ironflight/framework/generic.hpp"
#include "ironflight/framework/idl_reflection.hpp"
#include "ironflight/framework/node.hpp"

namespace ironflight::cli {

using namespace framework;

namespace {
std::atomic<bool> g_interrupted{false};
void onSignal(int) { g_interrupted = true; }

std::string cliNodeName() { return "_ironflight_cli_" + std::to_string(::getpid()); }

ContextOptions cliOptions() {
  ContextOptions o = ContextOptions::fromEnvironment();
  o.participant_name = "ironflight_cli";
  return o;
}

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
}  // namespace

int nodeCommand(const std::vector<std::string>& argv) {
  const char* help =
      "usage: ironflight node list [--all] [--wait SECONDS]\n"
      "  Lists the nodes announced on ros_discovery_info (as 'ros2 node list').\n"
      "  --all      include hidden nodes (names starting with '_')\n"
      "  --wait S   longest time to wait for discovery (default 3)\n";
  Args a(argv, {"--wait"}, {"--all", "-a", "--help", "-h"});
  if (a.flag("--help") || a.flag("-h")) {
    std::cout << help;
    return 0;
  }
  if (a.positional().size() != 1 || a.positional()[0] != "list") throw UsageError("expected 'node list'");
  Context ctx(cliOptions());
  waitForGraph(ctx, std::chrono::milliseconds(static_cast<int>(a.number("--wait", 3.0) * 1000)));
  for (const auto& n : ctx.nodes()) {
    if (!a.flag("--all") && !a.flag("-a") && isHidden(n.fullyQualified())) continue;
    std::cout << n.fullyQualified() << "\n";
  }
  return 0;
}

int topicCommand(const std::vector<std::string>& argv) {
  const char* help =
      "usage: ironflight topic list [-t] [--wait S]\n"
      "       ironflight topic echo TOPIC [--type pkg/msg/Name] [--once] [--count N] [--timeout S] [--best-effort]\n"
      "       ironflight topic hz TOPIC [--type pkg/msg/Name] [--window N] [--duration S]\n"
      "  list   topics known from DDS discovery (-t: with their types)\n"
      "  echo   prints each message as YAML, separated by '---'\n"
      "  hz     prints the average rate, min/max period and std dev every second\n";
  Args a(argv, {"--wait", "--type", "--count", "--timeout", "--window", "--duration"},
         {"-t", "--show-types", "--once", "--help", "-h", "--best-effort"});
  if (a.flag("--help") || a.flag("-h")) {
    std::cout << help;
    return 0;
  }
  if (a.positional().empty()) throw UsageError("expected list, echo or hz");
  const std::string verb = a.positional()[0];
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  Context ctx(cliOptions());

  if (verb == "list") {
    waitForGraph(ctx, std::chrono::milliseconds(static_cast<int>(a.number("--wait", 3.0) * 1000)));
    for (const auto& t : ctx.topics()) {
      if (t.is_service) continue;
      std::cout << t.name;
      if (a.flag("-t") || a.flag("--show-types")) std::cout << " [" << t.type << "]";
      std::cout << "\n";
    }
    return 0;
  }
  if (verb != "echo" && verb != "hz") throw UsageError("unknown verb '" + verb + "'");
  if (a.positional().size() != 2) throw UsageError("expected a topic name");
  const std::string topic = expandTopicName(a.positional()[1], "ironflight_cli", "/");
  // Read every numeric option before waiting on the graph: bad input fails at once.
  const double timeout = a.number("--timeout", 10.0);
  const long count_option = static_cast<long>(a.number("--count", 0));
  const std::size_t window = static_cast<std::size_t>(a.number("--window", 10000));
  const double duration = a.number("--duration", 0.0);
  const std::string type =
      a.value("--type", "").empty() ? waitForTopicType(ctx, topic, timeout) : ddsTypeName(a.value("--type", ""));
  Node node(ctx, cliNodeName(), framework::toolNodeOptions());
  QosProfile qos = QosProfile::defaults();
  if (a.flag("--best-effort")) qos.bestEffort();

  std::mutex m;
  if (verb == "echo") {
    IdlRegistry reg(IdlRegistry::defaultRoot());
    reg.structForType(type);  // fails early, clearly, for a type we cannot decode
    const long wanted = a.flag("--once") ? 1 : count_option;
    std::atomic<long> printed{0};
    auto sub = createGenericSubscription(node, topic, type, qos, [&](const SerializedMessage& msg) {
      std::lock_guard<std::mutex> lock(m);
      if (wanted > 0 && printed >= wanted) return;
      try {
        std::cout << toYaml(reg.decode(type, msg.data)) << "---" << std::endl;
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
  auto sub = createGenericSubscription(node, topic, type, qos, [&](const SerializedMessage&) {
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
