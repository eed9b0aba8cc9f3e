// ironflight service list|call — the verbs, arguments and output of `ros2 service` (Humble), for any service type
// the IDL reflection knows: requests are built from YAML and replies decoded by idl_reflection, over a GenericClient.
#include <atomic>
#include <csignal>
#include <iostream>
#include <map>
#include <set>
#include <thread>

#include "cli.hpp"
#include "cli_message.hpp"
#include "ironflight/framework/generic.hpp"
#include "ironflight/framework/idl_reflection.hpp"

namespace ironflight::cli {

using namespace framework;

namespace {
std::atomic<bool> g_interrupted{false};
void onSignal(int) { g_interrupted = true; }

// As ros2cli's topic_or_service_is_hidden: a token of the name starts with '_'.
bool isHidden(const std::string& name) { return name.find("/_") != std::string::npos; }

int serviceList(bool show_types, bool count_only, bool include_hidden, double wait) {
  Context ctx(cliContextOptions());
  waitForGraph(ctx, std::chrono::milliseconds(static_cast<long>(wait * 1000)));
  std::map<std::string, std::set<std::string>> services;
  for (const auto& t : ctx.topics())
    if (t.is_service && (include_hidden || !isHidden(t.name)))
      services[t.name].insert(t.type);  // topics() names services by their base type
  if (count_only) {
    std::cout << services.size() << "\n";
    return 0;
  }
  for (const auto& [name, types] : services) {
    std::cout << name;
    if (show_types) {
      std::string joined;
      for (const auto& type : types) joined += (joined.empty() ? "" : ", ") + type;
      std::cout << " [" << joined << "]";
    }
    std::cout << "\n";
  }
  return 0;
}

struct CallOptions {
  std::string service, type, values = "{}";
  double rate = 0.0, timeout = 0.0;
};

int serviceCall(const CallOptions& o) {
  const auto slash = o.type.find('/');
  if (slash == std::string::npos || o.type.find("/srv/") == std::string::npos)
    throw std::runtime_error("The passed service type is invalid");
  IdlRegistry reg(IdlRegistry::defaultRoot());
  const std::string request_type = ddsTypeName(o.type + "_Request"), response_type = ddsTypeName(o.type + "_Response");
  reg.structForType(request_type);  // an unknown type fails before anything is created
  reg.structForType(response_type);
  SerializedMessage request;
  try {
    request.data = reg.encode(request_type, messageValues(o.values));
  } catch (const IdlError& e) {
    throw std::runtime_error(std::string("Failed to populate field: ") + e.what());
  }
  const std::string request_repr = pythonRepr(reg, request_type, reg.decode(request_type, request.data));

  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  Context ctx(cliContextOptions());
  Node node(ctx, cliNodeName(), framework::toolNodeOptions());
  const std::string service = expandTopicName(o.service, "ironflight_cli", "/");
  auto client = createGenericClient(node, service, request_type, response_type);
  if (!client->serviceIsReady()) {
    std::cout << "waiting for service to become available..." << std::endl;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.timeout);
    while (!client->serviceIsReady()) {
      if (g_interrupted) return 130;
      if (o.timeout > 0 && std::chrono::steady_clock::now() > deadline)
        throw std::runtime_error("service '" + service + "' is not available (is the node running?)");
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  const auto period = std::chrono::duration<double>(o.rate > 0 ? 1.0 / o.rate : 0.0);
  while (!g_interrupted) {
    std::cout << "requester: making request: " << request_repr << "\n" << std::endl;
    const auto last_call = std::chrono::steady_clock::now();
    std::optional<SerializedMessage> reply;
    while (!reply && !g_interrupted) reply = client->call(request, std::chrono::milliseconds(200));
    if (!reply) break;
    std::cout << "response:\n"
              << pythonRepr(reg, response_type, reg.decode(response_type, reply->data)) << "\n"
              << std::endl;
    if (o.rate <= 0) break;
    while (!g_interrupted && std::chrono::steady_clock::now() - last_call < period)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return g_interrupted ? 130 : 0;
}
}  // namespace

int serviceCommand(const std::vector<std::string>& argv) {
  auto app = makeApp("service", "Services of the ROS graph, as 'ros2 service'.");
  app->require_subcommand(1);
  bool show_types = false, count_only = false, include_hidden = false;
  double wait = 3.0;
  auto* list = app->add_subcommand("list", "the services known from DDS discovery (servers and clients)");
  list->add_flag("-t,--show-types", show_types, "with their types");
  list->add_flag("-c,--count-services", count_only, "only print the number of services");
  list->add_flag("--include-hidden-services", include_hidden, "also services with a token starting with '_'");
  list->add_option("--wait", wait, "longest time to wait for discovery [s]");

  CallOptions call_options;
  auto* call = app->add_subcommand("call", "call a service (as 'ros2 service call')");
  call->add_option("service_name", call_options.service, "service to call (e.g. /demo/talker/get_state)")->required();
  call->add_option("service_type", call_options.type, "service type (e.g. lifecycle_msgs/srv/GetState)")->required();
  call->add_option("values", call_options.values,
                   "values of the request's fields in YAML (e.g. \"{transition: {id: 1}}\"); absent fields keep "
                   "their defaults");
  call->add_option("-r,--rate", call_options.rate, "repeat the call at this rate [Hz] (default: call once)")
      ->check(positive())
      ->default_str("");
  call->add_option("--timeout", call_options.timeout,
                   "give up when no server appears within S seconds (default: wait, as ros2 service call)")
      ->check(nonNegative())
      ->default_str("");
  if (!parse(*app, argv)) return 0;
  if (list->parsed()) return serviceList(show_types, count_only, include_hidden, wait);
  return serviceCall(call_options);
}

}  // namespace ironflight::cli
