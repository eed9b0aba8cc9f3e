// ironflight lifecycle nodes|get|set|list — same verbs and output as `ros2 lifecycle`.
#include <lifecycle_msgs/srv/ChangeStatePubSubTypes.h>
#include <lifecycle_msgs/srv/GetAvailableTransitionsPubSubTypes.h>
#include <lifecycle_msgs/srv/GetStatePubSubTypes.h>

#include <iostream>

#include "cli.hpp"
#include "ironflight/framework/node.hpp"

namespace ironflight::cli {

using namespace framework;
namespace lm = lifecycle_msgs;

namespace {
using ChangeStateClient = Client<lm::srv::ChangeState_RequestPubSubType, lm::srv::ChangeState_ResponsePubSubType>;
using GetStateClient = Client<lm::srv::GetState_RequestPubSubType, lm::srv::GetState_ResponsePubSubType>;
using TransitionsClient =
    Client<lm::srv::GetAvailableTransitions_RequestPubSubType, lm::srv::GetAvailableTransitions_ResponsePubSubType>;

std::vector<std::string> lifecycleNodes(Context& ctx) {
  std::vector<std::string> out;
  const auto topics = ctx.topics();
  for (const auto& n : ctx.nodes()) {
    const std::string fq = n.fullyQualified();
    for (const auto& t : topics) {
      if (t.is_service && t.name == fq + "/get_state" && t.subscribers > 0) {
        out.push_back(fq);
        break;
      }
    }
  }
  return out;
}

template <class ClientT>
std::shared_ptr<ClientT> connect(Node& node, const std::string& service, double timeout_s) {
  auto c = std::make_shared<ClientT>(node, service);
  node.adopt(c);
  c->start(c);
  if (!c->waitForService(std::chrono::milliseconds(static_cast<int>(timeout_s * 1000))))
    throw std::runtime_error("service '" + service + "' is not available (is the node running and a lifecycle node?)");
  return c;
}

std::string fqNode(const std::string& name) { return name.empty() || name[0] != '/' ? "/" + name : name; }
}  // namespace

int lifecycleCommand(const std::vector<std::string>& argv) {
  auto app = makeApp("lifecycle",
                     "Inspects and drives managed (lifecycle) nodes, as 'ros2 lifecycle'; works with any ROS 2\n"
                     "managed node: the lifecycle_msgs services under the node's name.");
  app->require_subcommand(1);
  double wait = 3.0, timeout = 5.0;
  std::string node_arg, wanted;
  bool all = false;
  auto* nodes = app->add_subcommand("nodes", "list the managed nodes");
  nodes->add_option("--wait", wait, "longest time to wait for discovery [s]");
  auto* get = app->add_subcommand("get", "a node's current state");
  auto* set = app->add_subcommand("set", "trigger a transition");
  auto* list = app->add_subcommand("list", "the transitions available from the current state");
  for (CLI::App* sub : {get, set, list}) {
    sub->add_option("NODE", node_arg, "node name (e.g. /demo/talker)")->required();
    sub->add_option("--timeout", timeout, "how long to wait for the node's services [s]");
  }
  set->add_option("TRANSITION", wanted, "transition label (e.g. configure) or id")->required();
  list->add_flag("-a,--all", all, "the full transition graph");
  if (!parse(*app, argv)) return 0;
  Context ctx(cliContextOptions());

  if (nodes->parsed()) {
    waitForGraph(ctx, std::chrono::milliseconds(static_cast<int>(wait * 1000)));
    for (const auto& n : lifecycleNodes(ctx)) std::cout << n << "\n";
    return 0;
  }
  const std::string node_name = fqNode(node_arg);
  validateFullyQualifiedName(node_name);
  Node node(ctx, cliNodeName(), framework::toolNodeOptions());

  if (get->parsed()) {
    auto c = connect<GetStateClient>(node, node_name + "/get_state", timeout);
    auto r = c->call(lm::srv::GetState_Request{}, std::chrono::seconds(5));
    if (!r) throw std::runtime_error("no reply from " + node_name + "/get_state");
    std::cout << r->current_state().label() << " [" << static_cast<int>(r->current_state().id()) << "]\n";
    return 0;
  }
  if (list->parsed()) {
    const std::string service = node_name + (all ? "/get_transition_graph" : "/get_available_transitions");
    auto c = connect<TransitionsClient>(node, service, timeout);
    auto r = c->call(lm::srv::GetAvailableTransitions_Request{}, std::chrono::seconds(5));
    if (!r) throw std::runtime_error("no reply from " + service);
    for (const auto& t : r->available_transitions()) {
      std::cout << "- " << t.transition().label() << " [" << static_cast<int>(t.transition().id()) << "]\n"
                << "\tStart: " << t.start_state().label() << "\n\tGoal: " << t.goal_state().label() << "\n";
    }
    return 0;
  }
  {  // set
    auto avail = connect<TransitionsClient>(node, node_name + "/get_available_transitions", timeout);
    auto change = connect<ChangeStateClient>(node, node_name + "/change_state", timeout);
    auto r = avail->call(lm::srv::GetAvailableTransitions_Request{}, std::chrono::seconds(5));
    if (!r) throw std::runtime_error("no reply from " + node_name + "/get_available_transitions");
    // As ros2cli: match the label or the id among the available transitions.
    const lm::msg::TransitionDescription* match = nullptr;
    for (const auto& t : r->available_transitions()) {
      if (t.transition().label() == wanted || std::to_string(t.transition().id()) == wanted) {
        match = &t;
        break;
      }
    }
    if (!match) {
      std::cerr << "Unknown transition requested, available ones are:\n";
      for (const auto& t : r->available_transitions())
        std::cerr << "- " << t.transition().label() << " [" << static_cast<int>(t.transition().id()) << "]\n";
      return 1;
    }
    lm::srv::ChangeState_Request req;
    req.transition().id(match->transition().id());
    auto resp = change->call(req, std::chrono::seconds(30));
    if (!resp) throw std::runtime_error("no reply from " + node_name + "/change_state");
    if (resp->success()) {
      std::cout << "Transitioning successful\n";
      return 0;
    }
    std::cout << "Transitioning failed\n";
    return 1;
  }
}

}  // namespace ironflight::cli
