// SROS2-compatible DDS-Security keystores, made and checked with OpenSSL
// (libcrypto), no DDS dependency. The layout is what sros2's (Humble)
// `ros2 security create_keystore` / `create_enclave` make:
//
//   <keystore>/public/ca.cert.pem            self-signed CA (CN=sros2CA, EC prime256v1, SHA-256, 10 years)
//   <keystore>/public/{identity_ca,permissions_ca}.cert.pem  -> ca.cert.pem (symlinks)
//   <keystore>/private/ca.key.pem            (0600), {identity_ca,permissions_ca}.key.pem -> ca.key.pem
//   <keystore>/enclaves/governance.{xml,p7s} sros2's default governance, S/MIME-signed by the permissions CA
//   <keystore>/enclaves/<name>/              cert.pem, key.pem (0600), permissions.{xml,p7s}, and symlinks
//                                            identity_ca.cert.pem, permissions_ca.cert.pem, governance.p7s
//
// The enclave "/" lives in enclaves/ itself, as sros2 puts it.
#pragma once

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "ironflight/security/policy.hpp"
#include "ironflight/security/security_error.hpp"

namespace ironflight::security {

// Makes a keystore in `dir` (created if absent): one CA for identities and
// permissions, the governance document and its signature. Throws
// SecurityError if `dir` already holds a keystore or a file cannot be written.
void createKeystore(const std::filesystem::path& dir);

// True when `dir` holds a keystore's CA certificates, keys and governance.p7s
// (sros2's is_valid_keystore).
bool isKeystore(const std::filesystem::path& dir);

// Throws SecurityError unless `name` is a valid enclave name: a ROS-style
// absolute path ("/", "/flight_controller", "/ops/operator"), tokens of
// [A-Za-z0-9_] not starting with a digit, no empty token, no trailing '/'.
void validateEnclaveName(const std::string& name);

// What tests change to make a broken enclave. Defaults: valid from now for
// 10 years, issued and signed by the keystore's own CAs.
struct EnclaveOptions {
  std::optional<std::chrono::system_clock::time_point> not_before;
  std::optional<std::chrono::system_clock::time_point> not_after;
  // Another keystore whose identity CA issues cert.pem (empty: this keystore's).
  std::filesystem::path identity_ca_keystore;
  // Another keystore whose permissions CA signs permissions.p7s (empty: this keystore's).
  std::filesystem::path permissions_ca_keystore;
};

// The directory of enclave `name` in `keystore` (enclaves/ for "/").
std::filesystem::path enclaveDir(const std::filesystem::path& keystore, const std::string& name);

// Makes (or remakes) enclave `name` in `keystore`: a key and a certificate
// with subject CN=<name> issued by the identity CA, the CA and governance
// symlinks, and permissions.xml/.p7s. Without `policy` the permissions allow
// everything (sros2's default policy); with one they are the policy's enclave
// `name` (SecurityError if the policy has no such enclave). Throws
// SecurityError for an invalid name, a directory that is no keystore, or a
// file that cannot be written. The key and certificate are always made anew.
void createEnclave(const std::filesystem::path& keystore, const std::string& name,
                   const std::optional<Policy>& policy = std::nullopt, const EnclaveOptions& options = {});

// The enclave names of `keystore` (directories under enclaves/ holding a
// cert.pem; "/" for enclaves/ itself), sorted. Throws SecurityError if
// `keystore` is no keystore.
std::vector<std::string> listEnclaves(const std::filesystem::path& keystore);

// The files a participant of one enclave is configured with (Fast DDS's
// dds.sec.auth.builtin.PKI-DH.* and dds.sec.access.builtin.Access-Permissions.*).
struct EnclaveFiles {
  std::filesystem::path identity_ca_cert;     // identity_ca.cert.pem
  std::filesystem::path cert;                 // cert.pem
  std::filesystem::path key;                  // key.pem
  std::filesystem::path permissions_ca_cert;  // permissions_ca.cert.pem
  std::filesystem::path governance;           // governance.p7s
  std::filesystem::path permissions;          // permissions.p7s
  std::filesystem::path permissions_xml;      // permissions.xml (what permissions.p7s signs)
};

// The file paths of the enclave in directory `enclave_dir` (not checked).
EnclaveFiles enclaveFiles(const std::filesystem::path& enclave_dir);

// Checks, before a participant is created, that the enclave in `enclave_dir`
// would authenticate: every file exists and is readable, key.pem matches
// cert.pem, cert.pem is issued by identity_ca.cert.pem and valid at `now`,
// governance.p7s and permissions.p7s verify against permissions_ca.cert.pem,
// permissions.xml is the document permissions.p7s signs, and that document
// grants the certificate's subject. Returns the files; throws SecurityError
// "<file>: <reason>" for the first check that fails.
EnclaveFiles validateEnclave(const std::filesystem::path& enclave_dir,
                             std::chrono::system_clock::time_point now = std::chrono::system_clock::now());

// validateEnclave of enclave `name` in `keystore` (the name is validated too).
EnclaveFiles validateEnclave(const std::filesystem::path& keystore, const std::string& name,
                             std::chrono::system_clock::time_point now = std::chrono::system_clock::now());

}  // namespace ironflight::security
