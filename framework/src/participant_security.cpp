#include "ironflight/framework/participant_security.hpp"

#include <cstdlib>
#include <filesystem>

namespace ironflight::framework {

namespace fs = std::filesystem;

namespace {

// TEMP until libs/security lands: replaced by security::validateEnclave.
void validateEnclaveFiles(const EnclaveFiles&) {}

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

}  // namespace

SecurityStrategy parseSecurityStrategy(const std::string& text) {
  if (text == "Enforce") return SecurityStrategy::Enforce;
  if (text == "Permissive") return SecurityStrategy::Permissive;
  throw std::invalid_argument("security strategy '" + text + "' is not Enforce or Permissive");
}

const char* toString(SecurityStrategy strategy) {
  return strategy == SecurityStrategy::Enforce ? "Enforce" : "Permissive";
}

SecurityOptions SecurityOptions::fromEnvironment() {
  SecurityOptions o;
  o.enabled = env("ROS_SECURITY_ENABLE") == "true";
  o.strategy = env("ROS_SECURITY_STRATEGY") == "Enforce" ? SecurityStrategy::Enforce : SecurityStrategy::Permissive;
  o.keystore = env("ROS_SECURITY_KEYSTORE");
  o.enclave_override = env("ROS_SECURITY_ENCLAVE_OVERRIDE");
  return o;
}

ParticipantSecurity resolveParticipantSecurity(const SecurityOptions& options, const std::string& enclave) {
  ParticipantSecurity out;
  out.enclave = options.enclave_override.empty() ? enclave : options.enclave_override;
  if (!options.enabled) return out;
  const bool enforce = options.strategy == SecurityStrategy::Enforce;
  // Permissive: run unsecured, saying why (rcl and rmw_fastrtps warn the same way).
  auto unavailable = [&](const std::string& why) {
    if (enforce) throw SecurityError("security (Enforce): " + why);
    out.warning = "security (Permissive): " + why + "; running without security";
    return out;
  };
  if (options.keystore.empty()) return unavailable("ROS_SECURITY_KEYSTORE is not set (no keystore)");
  if (out.enclave.empty() || out.enclave[0] != '/')
    throw SecurityError("security: enclave '" + out.enclave + "' is not an absolute name (/ or /a/b)");
  const fs::path keystore = fs::absolute(options.keystore).lexically_normal();
  if (!fs::is_directory(keystore)) return unavailable("keystore " + keystore.string() + " is not a directory");
  const fs::path dir = (keystore / "enclaves" / out.enclave.substr(1)).lexically_normal();
  if (!fs::is_directory(dir))
    return unavailable("no enclave '" + out.enclave + "' in keystore " + keystore.string() + " (no folder " +
                       dir.string() + ")");
  EnclaveFiles& f = out.files;
  f.dir = dir.string();
  const std::pair<std::string*, const char*> required[] = {{&f.identity_ca, "identity_ca.cert.pem"},
                                                           {&f.cert, "cert.pem"},
                                                           {&f.key, "key.pem"},
                                                           {&f.permissions_ca, "permissions_ca.cert.pem"},
                                                           {&f.governance, "governance.p7s"},
                                                           {&f.permissions, "permissions.p7s"}};
  for (const auto& [field, name] : required) {
    *field = (dir / name).string();
    if (!fs::is_regular_file(*field)) return unavailable(*field + ": missing (enclave '" + out.enclave + "')");
  }
  if (fs::is_regular_file(dir / "crl.pem")) f.crl = (dir / "crl.pem").string();
  validateEnclaveFiles(f);
  out.secured = true;
  return out;
}

std::vector<std::pair<std::string, std::string>> securityProperties(const EnclaveFiles& f) {
  auto uri = [](const std::string& path) { return "file://" + path; };
  std::vector<std::pair<std::string, std::string>> p = {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", uri(f.identity_ca)},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(f.cert)},
      {"dds.sec.auth.builtin.PKI-DH.private_key", uri(f.key)},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(f.permissions_ca)},
      {"dds.sec.access.builtin.Access-Permissions.governance", uri(f.governance)},
      {"dds.sec.access.builtin.Access-Permissions.permissions", uri(f.permissions)},
  };
  if (!f.crl.empty()) p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_crl", uri(f.crl));
  return p;
}

}  // namespace ironflight::framework
