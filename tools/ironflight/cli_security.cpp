// ironflight security create_keystore|create_enclave|list_enclaves — SROS2
// keystores without ROS 2 installed, as `ros2 security` makes them
// (libs/security; docs/security.md).
#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "ironflight/security/keystore.hpp"
#include "launch_policy.hpp"

namespace ironflight::cli {

namespace {

const char* kHelp =
    "usage: ironflight security create_keystore DIR\n"
    "       ironflight security create_enclave DIR NAME [--policy FILE]\n"
    "       ironflight security list_enclaves DIR\n"
    "       ironflight security generate_policy LAUNCH_CONFIG [--output FILE] [--keystore DIR]\n"
    "  create_keystore  makes an SROS2 keystore in DIR (created if absent): one CA (EC prime256v1,\n"
    "                   10 years) as identity and permissions CA, and the signed default governance\n"
    "                   (encrypted discovery, liveliness and data; access control on every topic)\n"
    "  create_enclave   makes enclave NAME (an absolute ROS path: '/', '/flight_controller',\n"
    "                   '/ops/operator') under DIR/enclaves: key, certificate CN=NAME and signed\n"
    "                   permissions; they allow everything unless --policy FILE (SROS2 policy XML,\n"
    "                   version 0.2.0) holds an <enclave path=\"NAME\"> whose profiles they follow.\n"
    "                   An existing enclave gets a new key and certificate.\n"
    "  list_enclaves    prints the enclaves of DIR, one per line, sorted\n"
    "  generate_policy  the least-privilege policy of a launch config (SROS2 policy XML, to stdout or\n"
    "                   --output FILE): one enclave per process, each component allowed the topics\n"
    "                   and services it creates (configured in a hidden scratch graph), the launcher's\n"
    "                   nodes, an /operator (lifecycle services, /safety/command) and an /observer\n"
    "                   (subscribe only). --keystore DIR also makes every enclave of the policy in DIR\n"
    "                   (and the keystore, if DIR holds none).\n"
    "Same layout and files as 'ros2 security create_keystore / create_enclave / list_enclaves'.\n";

}  // namespace

int securityCommand(const std::vector<std::string>& argv) {
  Args a(argv, {"--policy", "--output", "--keystore"}, {"--help", "-h"});
  if (a.flag("--help") || a.flag("-h")) {
    std::cout << kHelp;
    return 0;
  }
  const auto& p = a.positional();
  if (p.empty()) throw UsageError("expected create_keystore, create_enclave, list_enclaves or generate_policy");
  const std::string& verb = p[0];
  const std::string policy_file = a.value("--policy", "");
  if (!policy_file.empty() && verb != "create_enclave") throw UsageError("--policy applies to create_enclave only");
  if (verb == "create_keystore") {
    if (p.size() != 2) throw UsageError("expected 'create_keystore DIR'");
    security::createKeystore(p[1]);
    std::cout << "[security] created keystore " << p[1] << std::endl;
    return 0;
  }
  if (verb == "create_enclave") {
    if (p.size() != 3) throw UsageError("expected 'create_enclave DIR NAME [--policy FILE]'");
    std::optional<security::Policy> policy;
    if (!policy_file.empty()) {
      policy = security::readPolicy(policy_file);
      if (!policy->find(p[2])) {
        std::string have;
        for (const auto& e : policy->enclaves) have += (have.empty() ? "" : ", ") + e.path;
        throw security::SecurityError(policy_file + ": no <enclave path=\"" + p[2] +
                                      "\"> (it has: " + (have.empty() ? "none" : have) + ")");
      }
    }
    security::createEnclave(p[1], p[2], policy);
    std::cout << "[security] created enclave " << p[2] << " in " << security::enclaveDir(p[1], p[2]).string()
              << (policy ? " (permissions from " + policy_file + ")" : " (permissions allow everything)") << std::endl;
    return 0;
  }
  if (verb == "generate_policy") {
    if (p.size() != 2) throw UsageError("expected 'generate_policy LAUNCH_CONFIG [--output FILE] [--keystore DIR]'");
    const security::Policy policy = launchPolicy(framework::loadLaunchConfig(p[1]));
    const std::string output = a.value("--output", "");
    if (output.empty()) std::cout << security::policyXml(policy);
    else {
      if (std::filesystem::path(output).has_parent_path())
        std::filesystem::create_directories(std::filesystem::path(output).parent_path());
      security::writePolicy(policy, output);
    }
    const std::string keystore = a.value("--keystore", "");
    if (!keystore.empty()) {
      if (!security::isKeystore(keystore)) security::createKeystore(keystore);
      for (const auto& e : policy.enclaves) {
        security::createEnclave(keystore, e.path, policy);
        std::cerr << "[security] created enclave " << e.path << " in " << keystore << std::endl;
      }
    }
    return 0;
  }
  if (verb == "list_enclaves") {
    if (p.size() != 2) throw UsageError("expected 'list_enclaves DIR'");
    for (const auto& name : security::listEnclaves(p[1])) std::cout << name << "\n";
    return 0;
  }
  throw UsageError("unknown verb '" + verb +
                   "' (expected create_keystore, create_enclave, list_enclaves or generate_policy)");
}

}  // namespace ironflight::cli
