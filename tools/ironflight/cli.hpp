// Shared pieces of the `ironflight` command-line tool.
#pragma once

#include <chrono>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "ironflight/framework/context.hpp"
#include "ironflight/framework/node.hpp"

namespace ironflight::cli {

// A usage error: printed with the command's help, exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Minimal argument parser: positional arguments and --flag / --key value.
class Args {
 public:
  Args(std::vector<std::string> argv, const std::vector<std::string>& value_flags,
       const std::vector<std::string>& bool_flags);
  const std::vector<std::string>& positional() const { return positional_; }
  bool flag(const std::string& name) const { return flags_.count(name) > 0; }
  std::string value(const std::string& name, const std::string& fallback) const;
  double number(const std::string& name, double fallback) const;

 private:
  std::vector<std::string> positional_;
  std::map<std::string, std::string> values_;
  std::map<std::string, bool> flags_;
};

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
// ironflight campaign report DIR [-o OUT]: a campaign directory's HTML report (cli_campaign_report.cpp).
int campaignReportCommand(const std::vector<std::string>& args);

}  // namespace ironflight::cli
