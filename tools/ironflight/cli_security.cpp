// ironflight security create_keystore|create_enclave|list_enclaves — SROS2
// keystores without ROS 2 installed, as `ros2 security` makes them
// (libs/security; docs/security.md).
#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "ironflight/security/keystore.hpp"
#include "launch_policy.hpp"

namespace ironflight::cli {

int securityCommand(const std::vector<std::string>& argv) {
  auto app = makeApp("security", "SROS2 keystores and policies for DDS-Security (docs/security.md).");
  app->footer("Same layout and files as 'ros2 security create_keystore / create_enclave / list_enclaves'.");
  app->require_subcommand(1);
  std::string dir, name, policy_file, config, output, keystore;
  auto* create_keystore = app->add_subcommand(
      "create_keystore",
      "make an SROS2 keystore in DIR (created if absent): one CA (EC prime256v1, 10 years) as identity and "
      "permissions CA, and the signed default governance (encrypted discovery, liveliness and data; access control "
      "on every topic)");
  auto* create_enclave = app->add_subcommand(
      "create_enclave",
      "make enclave NAME (an absolute ROS path: '/', '/flight_controller', '/ops/operator') under DIR/enclaves: key, "
      "certificate CN=NAME and signed permissions; they allow everything unless --policy FILE (SROS2 policy XML, "
      "version 0.2.0) holds an <enclave path=\"NAME\"> whose profiles they follow. An existing enclave gets a new key "
      "and certificate.");
  auto* list_enclaves = app->add_subcommand("list_enclaves", "print the enclaves of DIR, one per line, sorted");
  auto* generate_policy = app->add_subcommand(
      "generate_policy",
      "the least-privilege policy of a launch config (SROS2 policy XML, to stdout or --output FILE): one enclave per "
      "process, each component allowed the topics and services it creates (configured in a hidden scratch graph), "
      "the launcher's nodes, an /operator (lifecycle services, /safety/command) and an /observer (subscribe only)");
  for (CLI::App* sub : {create_keystore, create_enclave, list_enclaves})
    sub->add_option("DIR", dir, "keystore directory")->required();
  create_enclave->add_option("NAME", name, "enclave name, e.g. /flight_controller")->required();
  create_enclave->add_option("--policy", policy_file, "SROS2 policy XML the permissions follow");
  generate_policy->add_option("LAUNCH_CONFIG", config, "launch config file")->required();
  generate_policy->add_option("--output", output, "write the policy there instead of stdout");
  generate_policy->add_option("--keystore", keystore,
                              "also make every enclave of the policy in DIR (and the keystore, if DIR holds none)");
  if (!parse(*app, argv)) return 0;

  if (create_keystore->parsed()) {
    security::createKeystore(dir);
    std::cout << "[security] created keystore " << dir << std::endl;
    return 0;
  }
  if (create_enclave->parsed()) {
    std::optional<security::Policy> policy;
    if (!policy_file.empty()) {
      policy = security::readPolicy(policy_file);
      if (!policy->find(name)) {
        std::string have;
        for (const auto& e : policy->enclaves) have += (have.empty() ? "" : ", ") + e.path;
        throw security::SecurityError(policy_file + ": no <enclave path=\"" + name +
                                      "\"> (it has: " + (have.empty() ? "none" : have) + ")");
      }
    }
    security::createEnclave(dir, name, policy);
    std::cout << "[security] created enclave " << name << " in " << security::enclaveDir(dir, name).string()
              << (policy ? " (permissions from " + policy_file + ")" : " (permissions allow everything)") << std::endl;
    return 0;
  }
  if (generate_policy->parsed()) {
    const security::Policy policy = launchPolicy(framework::loadLaunchConfig(config));
    if (output.empty()) std::cout << security::policyXml(policy);
    else {
      if (std::filesystem::path(output).has_parent_path())
        std::filesystem::create_directories(std::filesystem::path(output).parent_path());
      security::writePolicy(policy, output);
    }
    if (!keystore.empty()) {
      if (!security::isKeystore(keystore)) security::createKeystore(keystore);
      for (const auto& e : policy.enclaves) {
        security::createEnclave(keystore, e.path, policy);
        std::cerr << "[security] created enclave " << e.path << " in " << keystore << std::endl;
      }
    }
    return 0;
  }
  for (const auto& enclave : security::listEnclaves(dir)) std::cout << enclave << "\n";  // list_enclaves
  return 0;
}

}  // namespace ironflight::cli
