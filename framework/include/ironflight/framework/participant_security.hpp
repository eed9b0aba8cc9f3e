// DDS-Security for a participant, set up as rmw_fastrtps does it: the same
// environment (rcl/src/rcl/security.c), the same enclave files
// (rmw_dds_common/src/security.cpp) and the same Fast DDS properties
// (rmw_fastrtps_shared_cpp/src/participant.cpp), so an ironflight participant
// and a stock ROS 2 tool pointed at enclaves of one keystore join one secured
// graph. The keystore itself (SROS2 layout) is made by libs/security.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "ironflight/security/keystore.hpp"

namespace ironflight::framework {

// ROS_SECURITY_STRATEGY: Enforce refuses to start without valid security
// files; anything else (rcl's default) starts unsecured with a warning.
enum class SecurityStrategy { Permissive, Enforce };

// "Enforce" or "Permissive"; throws std::invalid_argument naming the value otherwise.
SecurityStrategy parseSecurityStrategy(const std::string& text);

struct SecurityOptions {
  bool enabled = false;                                      // ROS_SECURITY_ENABLE=true
  SecurityStrategy strategy = SecurityStrategy::Permissive;  // ROS_SECURITY_STRATEGY
  std::string keystore;                                      // ROS_SECURITY_KEYSTORE
  std::string enclave_override;                              // ROS_SECURITY_ENCLAVE_OVERRIDE (empty: none)

  // As rcl reads them: enabled only for ROS_SECURITY_ENABLE=true, Enforce only for ROS_SECURITY_STRATEGY=Enforce.
  static SecurityOptions fromEnvironment();
};

// A participant that cannot be secured as asked (Enforce without files, a file that does not verify): the
// keystore library's error, which names the file and the reason.
using security::SecurityError;

// What a participant runs with: secured with those files, or not, and why.
struct ParticipantSecurity {
  bool secured = false;
  std::string enclave;           // the enclave whose files are used (the override if one is set)
  std::filesystem::path dir;     // the enclave's folder
  security::EnclaveFiles files;  // checked by security::validateEnclave
  std::filesystem::path crl;     // crl.pem, empty when absent (optional, as in rmw_dds_common)
  std::string warning;           // Permissive without files: why it runs unsecured (printed once)
};

// Decides how a participant of `enclave` starts under `options`: off; Enforce or Permissive with every
// file present (each file then checked by security::validateEnclave: a file that does not verify is an
// error under both strategies); Enforce with a file missing throws SecurityError naming the keystore,
// the enclave and the missing file; Permissive with one missing runs unsecured with `warning` set.
ParticipantSecurity resolveParticipantSecurity(const SecurityOptions& options, const std::string& enclave);

// The Fast DDS participant properties for those files (builtin PKI-DH, Access-Permissions,
// AES-GCM-GMAC; file:// URIs), name and value.
std::vector<std::pair<std::string, std::string>> securityProperties(const ParticipantSecurity& security);

}  // namespace ironflight::framework
