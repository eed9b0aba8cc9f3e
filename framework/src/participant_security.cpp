#include "ironflight/framework/participant_security.hpp"

#include <cstdlib>
#include <filesystem>

namespace ironflight::framework {

namespace fs = std::filesystem;

namespace {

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
  const fs::path keystore = fs::absolute(options.keystore).lexically_normal();
  if (!fs::is_directory(keystore)) return unavailable("keystore " + keystore.string() + " is not a directory");
  try {
    security::validateEnclaveName(out.enclave);
  } catch (const SecurityError& e) {
    throw SecurityError(std::string("security: ") + e.what());
  }
  out.dir = security::enclaveDir(keystore, out.enclave);
  if (!fs::is_directory(out.dir))
    return unavailable("no enclave '" + out.enclave + "' in keystore " + keystore.string() + " (no folder " +
                       out.dir.string() + ")");
  // Every file present, else Permissive runs unsecured (as rmw_fastrtps); present files must all verify.
  const security::EnclaveFiles f = security::enclaveFiles(out.dir);
  for (const fs::path& file :
       {f.identity_ca_cert, f.cert, f.key, f.permissions_ca_cert, f.governance, f.permissions, f.permissions_xml})
    if (!fs::exists(file)) return unavailable(file.string() + ": missing (enclave '" + out.enclave + "')");
  out.files = security::validateEnclave(out.dir);
  if (fs::is_regular_file(out.dir / "crl.pem")) out.crl = out.dir / "crl.pem";
  out.secured = true;
  return out;
}

std::vector<std::pair<std::string, std::string>> securityProperties(const ParticipantSecurity& secured) {
  if (!secured.secured) return {};
  const security::EnclaveFiles& f = secured.files;
  auto uri = [](const fs::path& path) { return "file://" + path.string(); };
  std::vector<std::pair<std::string, std::string>> p = {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", uri(f.identity_ca_cert)},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(f.cert)},
      {"dds.sec.auth.builtin.PKI-DH.private_key", uri(f.key)},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(f.permissions_ca_cert)},
      {"dds.sec.access.builtin.Access-Permissions.governance", uri(f.governance)},
      {"dds.sec.access.builtin.Access-Permissions.permissions", uri(f.permissions)},
  };
  if (!secured.crl.empty()) p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_crl", uri(secured.crl));
  return p;
}

}  // namespace ironflight::framework
