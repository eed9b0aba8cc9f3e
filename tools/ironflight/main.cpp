// ironflight: the project's command-line tool, usable where ROS 2 is not
// installed. Verbs and output follow ros2cli's.
#include <iostream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "cli_record.hpp"

namespace {
const char* kUsage = R"(usage: ironflight <command> [options]

commands:
  launch FILE              run a launch config (components, processes, lifecycle sequence)
  campaign run|submit|status|collect|report
                           Monte Carlo campaigns: on this machine (resumable) or on Slurm, and their
                           HTML report (docs/campaigns.md)
  node list                list the nodes of the ROS graph
  topic list|echo|hz|pub|info
                           inspect topics, publish on one (as 'ros2 topic')
  service list|call        list services, call one (as 'ros2 service')
  lifecycle nodes|get|set|list
                           inspect and drive managed (lifecycle) nodes
  record [-o DIR] [--topics T ...] [--exclude REGEX] [--duration S]
                           record topics into a rosbag2 bag (sqlite3, Humble layout)
  bag info DIR             what 'ros2 bag info' prints
  bag reindex DIR          rebuild a killed recording's metadata.yaml ('ros2 bag reindex')
  report BAG_DIR [-o DIR]  flight report (PNG plots + report.html) from a recording
  param list|get|set|dump NODE [NAME [VALUE]]
                           a running node's parameters, as 'ros2 param'
  params [TYPE ...] [--markdown|--names]
                           the parameters each component type declares (docs/parameters.md)
  security create_keystore|create_enclave|list_enclaves|generate_policy
                           SROS2 keystores and policies for DDS-Security (docs/security.md)

Run 'ironflight <command> --help' for a command's options.
Environment: ROS_DOMAIN_ID (domain), ROS_LOCALHOST_ONLY, IRONFLIGHT_ROS_DISTRO (humble|jazzy),
ROS_SECURITY_ENABLE, ROS_SECURITY_STRATEGY, ROS_SECURITY_KEYSTORE, ROS_SECURITY_ENCLAVE_OVERRIDE (as rcl).
)";
}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::cout << kUsage;
    return args.empty() ? 2 : 0;
  }
  const std::string cmd = args[0];
  std::vector<std::string> rest(args.begin() + 1, args.end());
  try {
    if (cmd == "node") return ironflight::cli::nodeCommand(rest);
    if (cmd == "topic") return ironflight::cli::topicCommand(rest);
    if (cmd == "lifecycle") return ironflight::cli::lifecycleCommand(rest);
    if (cmd == "launch") return ironflight::cli::launchCommand(rest);
    if (cmd == "campaign") return ironflight::cli::campaignCommand(rest);
    if (cmd == "record") return ironflight::cli::recordCommand(rest);
    if (cmd == "bag") return ironflight::cli::bagCommand(rest);
    if (cmd == "report") return ironflight::cli::reportCommand(rest);
    if (cmd == "params") return ironflight::cli::paramsCommand(rest);
    if (cmd == "param") return ironflight::cli::paramCommand(rest);
    if (cmd == "security") return ironflight::cli::securityCommand(rest);
    if (cmd == "service") return ironflight::cli::serviceCommand(rest);
    std::cerr << "ironflight: unknown command '" << cmd << "'\n\n" << kUsage;
    return 2;
  } catch (const ironflight::cli::UsageError& e) {
    const std::string command = e.command.empty() ? cmd : e.command;
    std::cerr << "ironflight " << command << ": " << e.what() << " (see 'ironflight " << command << " --help')\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "ironflight " << cmd << ": error: " << e.what() << "\n";
    return 1;
  }
}
