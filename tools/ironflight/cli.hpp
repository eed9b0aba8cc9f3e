// Shared pieces of the `ironflight` command-line tool.
#pragma once

#include <CLI/CLI.hpp>

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "ironflight/framework/context.hpp"
#include "ironflight/framework/node.hpp"

namespace ironflight::cli {

// A usage error: exit code 2, printed by main() as
// "ironflight <command>: <error> (see 'ironflight <command> --help')".
struct UsageError : std::runtime_error {
  explicit UsageError(const std::string& what, std::string command_path = "")
      : std::runtime_error(what), command(std::move(command_path)) {}
  std::string command;  // e.g. "topic pub"; empty: the verb main() dispatched
};

// A verb's parser (CLI11), named "ironflight <verb>": -h/--help, the project's help layout (usage lines first, one per
// subcommand), options that shells can complete. Subcommands added to it inherit both.
std::unique_ptr<CLI::App> makeApp(const std::string& verb, const std::string& description);

// Parses a verb's arguments into `app`. Returns false once the help asked for is printed (the verb then returns 0);
// every parse error (unknown option, missing or malformed argument) throws UsageError naming the (sub)command.
bool parse(CLI::App& app, const std::vector<std::string>& args);

// Number checks for options, with errors in plain words (CLI11's own print the whole range of a double).
CLI::Validator nonNegative();
CLI::Validator positive();

// The (sub)command path of a parsed app for messages: "topic pub" for `ironflight topic pub ...`.
std::string commandPath(const CLI::App& app);

// The CLI's context options: the environment's (ROS_DOMAIN_ID, ...), participant "ironflight_cli".
framework::ContextOptions cliContextOptions();
// The name of the CLI's own node: hidden (_ironflight_cli_<pid>), so 'node list' does not show it.
std::string cliNodeName();

// Waits for discovery to settle (the graph stops changing), at most `limit`.
void waitForGraph(framework::Context& ctx, std::chrono::milliseconds limit);

int nodeCommand(const std::vector<std::string>& args);
int topicCommand(const std::vector<std::string>& args);
int lifecycleCommand(const std::vector<std::string>& args);
int launchCommand(const std::vector<std::string>& args);
int paramsCommand(const std::vector<std::string>& args);
// ironflight param list|get|set|dump NODE ... over the rcl_interfaces services, output as ros2 param (cli_param.cpp).
int paramCommand(const std::vector<std::string>& args);
// ironflight security create_keystore|create_enclave|list_enclaves (cli_security.cpp).
int securityCommand(const std::vector<std::string>& args);
// ironflight service list|call, as 'ros2 service' (cli_service.cpp).
int serviceCommand(const std::vector<std::string>& args);
// ironflight campaign run|submit|status|collect|report (cli_campaign.cpp; docs/campaigns.md).
int campaignCommand(const std::vector<std::string>& args);
// ironflight campaign submit|status|collect FILE|DIR ...: the campaign as a Slurm job array (cli_campaign_slurm.cpp).
int campaignSubmitCommand(const std::vector<std::string>& args);
int campaignStatusCommand(const std::vector<std::string>& args);
int campaignCollectCommand(const std::vector<std::string>& args);
// ironflight campaign report DIR: the campaign's HTML report (cli_campaign_report.cpp).
int campaignReportCommand(const std::vector<std::string>& args);

}  // namespace ironflight::cli
