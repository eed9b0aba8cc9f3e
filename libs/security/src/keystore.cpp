// SROS2-compatible keystores with OpenSSL's libcrypto. What sros2 (Humble)
// does, followed here: keystore/_keystore.py (layout, one CA "sros2CA"
// symlinked as identity and permissions CA, governance from
// policy/defaults/dds/governance.xml), keystore/_enclave.py (enclave layout,
// relative symlinks, CN=<enclave name>), _utilities.py (EC prime256v1 keys,
// SHA-256, 10-year validity, BasicConstraints CA:TRUE pathlen:1 critical on the
// CA, PKCS#8 keys; S/MIME signing with PKCS7_DETACHED | PKCS7_TEXT), and
// keystore/_permission.py (the grant's validity is the certificate's).
// Fast DDS's builtin Access-Permissions reads the .p7s files with
// SMIME_read_PKCS7 and PKCS7_verify(..., PKCS7_TEXT) (Permissions.cpp,
// load_signed_file), which is what verifySigned below does too.
#include "ironflight/security/keystore.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <openssl/bio.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <tinyxml2.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <memory>
#include <sstream>

namespace ironflight::security {

namespace fs = std::filesystem;
using Clock = std::chrono::system_clock;

namespace {

template <class T, void (*F)(T*)>
struct Deleter {
  void operator()(T* p) const { F(p); }
};
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using PkeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using BignumPtr = std::unique_ptr<BIGNUM, Deleter<BIGNUM, BN_free>>;
void bioFree(BIO* b) { BIO_free(b); }
using BioPtr = std::unique_ptr<BIO, Deleter<BIO, bioFree>>;

constexpr const char* kCaCommonName = "sros2CA";  // sros2's _DEFAULT_COMMON_NAME
constexpr int kValidityDays = 3650;               // sros2's build_key_and_cert

// sros2's policy/defaults/dds/governance.xml, with domains 0-232 (every
// domain ROS allows) instead of $ROS_DOMAIN_ID.
constexpr const char* kGovernanceXml = R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range>
          <min>0</min>
          <max>232</max>
        </id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";

[[noreturn]] void fail(const fs::path& file, const std::string& why) {
  throw SecurityError(file.string() + ": " + why);
}

// The last OpenSSL error, for messages ("" if none).
std::string opensslError() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (!e) return "";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return std::string(" (") + buf + ")";
}

std::string readFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file, fs::exists(file) ? "cannot be read" : "missing");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Writes `data` to `file` with permissions `mode` (replacing a file or symlink).
void writeFile(const fs::path& file, const std::string& data, mode_t mode) {
  std::error_code ec;
  fs::remove(file, ec);
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode);
  if (fd < 0) fail(file, std::string("cannot be written: ") + std::strerror(errno));
  bool ok = ::fchmod(fd, mode) == 0;
  std::size_t done = 0;
  while (ok && done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) done += static_cast<std::size_t>(n);
  }
  const int err = errno;
  ok = (::close(fd) == 0) && ok;
  if (!ok) fail(file, std::string("cannot be written: ") + std::strerror(err));
}

// A relative symlink `link` -> `target` (sros2's create_symlink).
void symlink(const fs::path& target, const fs::path& link) {
  const fs::path rel =
      fs::absolute(target).lexically_normal().lexically_relative(fs::absolute(link).parent_path().lexically_normal());
  std::error_code ec;
  fs::remove(link, ec);
  fs::create_symlink(rel, link, ec);
  if (ec) fail(link, "cannot create symlink to " + rel.string() + ": " + ec.message());
}

void makeDirs(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) fail(dir, "cannot create directory: " + ec.message());
}

std::string bioText(BIO* bio) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio, &data);
  return std::string(data, n > 0 ? static_cast<std::size_t>(n) : 0);
}

BioPtr memBio(const std::string& data) { return BioPtr(BIO_new_mem_buf(data.data(), static_cast<int>(data.size()))); }

std::string certPem(X509* cert) {
  BioPtr bio(BIO_new(BIO_s_mem()));
  PEM_write_bio_X509(bio.get(), cert);
  return bioText(bio.get());
}

std::string keyPem(EVP_PKEY* key) {
  BioPtr bio(BIO_new(BIO_s_mem()));
  // PKCS#8, unencrypted ("BEGIN PRIVATE KEY"), as sros2's write_key.
  PEM_write_bio_PrivateKey(bio.get(), key, nullptr, nullptr, 0, nullptr, nullptr);
  return bioText(bio.get());
}

X509Ptr loadCert(const fs::path& file) {
  const std::string pem = readFile(file);
  X509Ptr cert(PEM_read_bio_X509(memBio(pem).get(), nullptr, nullptr, nullptr));
  if (!cert) fail(file, "not a PEM certificate" + opensslError());
  return cert;
}

PkeyPtr loadKey(const fs::path& file) {
  const std::string pem = readFile(file);
  PkeyPtr key(PEM_read_bio_PrivateKey(memBio(pem).get(), nullptr, nullptr, nullptr));
  if (!key) fail(file, "not a PEM private key" + opensslError());
  return key;
}

std::time_t toTimeT(Clock::time_point t) { return Clock::to_time_t(t); }

// "2020-01-01 00:00:00 UTC" (`sep` ' ') or "2020-01-01T00:00:00" (`sep` 'T', no zone).
std::string formatTime(const ASN1_TIME* t, char sep) {
  std::tm tm{};
  if (!ASN1_TIME_to_tm(t, &tm)) return "?";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02d%c%02d:%02d:%02d%s", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday, sep,
                tm.tm_hour, tm.tm_min, tm.tm_sec, sep == 'T' ? "" : " UTC");
  return buf;
}

// The subject as Fast DDS compares it with a grant's subject_name: RFC 2253,
// without escaping multibyte characters (PKIDH.cpp's cert_sn_rfc2253_).
std::string subjectRfc2253(X509* cert) {
  BioPtr bio(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(bio.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB);
  return bioText(bio.get());
}

PkeyPtr generateKey() {
  // DDS-Security 9.3.1's prime256v1 (sros2: ec.SECP256R1).
  PkeyPtr key(EVP_PKEY_Q_keygen(nullptr, nullptr, "EC", "P-256"));
  if (!key) throw SecurityError("cannot generate an EC P-256 key" + opensslError());
  return key;
}

void addExtension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (!ext || !X509_add_ext(cert, ext, -1)) throw SecurityError("cannot add certificate extension" + opensslError());
  X509_EXTENSION_free(ext);
}

// A certificate for `key` with subject CN=`common_name`, signed by
// `issuer_key` (issuer: `issuer`, or itself when null).
X509Ptr makeCert(const std::string& common_name, EVP_PKEY* key, X509* issuer, EVP_PKEY* issuer_key, bool ca,
                 Clock::time_point not_before, Clock::time_point not_after) {
  X509Ptr cert(X509_new());
  X509_set_version(cert.get(), 2);  // v3
  // A random positive 159-bit serial number (x509.random_serial_number()).
  BignumPtr serial(BN_new());
  BN_rand(serial.get(), 159, BN_RAND_TOP_ANY, BN_RAND_BOTTOM_ANY);
  BN_to_ASN1_INTEGER(serial.get(), X509_get_serialNumber(cert.get()));
  ASN1_TIME_set(X509_getm_notBefore(cert.get()), toTimeT(not_before));
  ASN1_TIME_set(X509_getm_notAfter(cert.get()), toTimeT(not_after));
  X509_NAME* name = X509_get_subject_name(cert.get());
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8, reinterpret_cast<const unsigned char*>(common_name.c_str()), -1,
                             -1, 0);
  X509_set_issuer_name(cert.get(), issuer ? X509_get_subject_name(issuer) : name);
  X509_set_pubkey(cert.get(), key);
  addExtension(cert.get(), issuer ? issuer : cert.get(), NID_basic_constraints,
               ca ? "critical,CA:TRUE,pathlen:1" : "CA:FALSE");
  if (!X509_sign(cert.get(), issuer_key, EVP_sha256())) throw SecurityError("cannot sign certificate" + opensslError());
  return cert;
}

// `content` S/MIME-signed by `cert`/`key`: detached, text/plain (sros2's
// _sign_bytes: PKCS7Options.Text | DetachedSignature, SHA-256).
std::string smimeSign(X509* cert, EVP_PKEY* key, const std::string& content) {
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM | PKCS7_PARTIAL;
  Pkcs7Ptr p7(PKCS7_sign(nullptr, nullptr, nullptr, nullptr, flags));
  if (!p7 || !PKCS7_sign_add_signer(p7.get(), cert, key, EVP_sha256(), flags))
    throw SecurityError("cannot S/MIME-sign" + opensslError());
  BioPtr out(BIO_new(BIO_s_mem()));
  BioPtr in = memBio(content);
  if (!SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags))
    throw SecurityError("cannot S/MIME-sign" + opensslError());
  return bioText(out.get());
}

struct Ca {
  X509Ptr cert;
  PkeyPtr key;
};

// The keystore's identity or permissions CA (`which`: "identity_ca" or "permissions_ca").
Ca loadCa(const fs::path& keystore, const std::string& which) {
  Ca ca{loadCert(keystore / "public" / (which + ".cert.pem")), loadKey(keystore / "private" / (which + ".key.pem"))};
  return ca;
}

void signFile(const Ca& ca, const fs::path& document, const fs::path& signed_file) {
  writeFile(signed_file, smimeSign(ca.cert.get(), ca.key.get(), readFile(document)), 0644);
}

// The keystore file that is missing, or "" (sros2's is_valid_keystore).
std::string missingKeystoreFile(const fs::path& dir) {
  for (const char* f : {"public/permissions_ca.cert.pem", "public/identity_ca.cert.pem",
                        "private/permissions_ca.key.pem", "private/identity_ca.key.pem", "enclaves/governance.p7s"}) {
    std::error_code ec;
    if (!fs::is_regular_file(dir / f, ec)) return f;
  }
  return "";
}

void requireKeystore(const fs::path& dir) {
  const std::string missing = missingKeystoreFile(dir);
  if (!missing.empty())
    fail(dir, "not a keystore (no " + missing + "; make one with 'ironflight security create_keystore')");
}

// The document `p7s_file` signs, verified against the CA in `ca_file` at
// `now` as Fast DDS verifies it; throws SecurityError naming `p7s_file`.
std::string verifySigned(const fs::path& p7s_file, const fs::path& ca_file, Clock::time_point now) {
  const std::string text = readFile(p7s_file);
  BIO* content_raw = nullptr;
  Pkcs7Ptr p7(SMIME_read_PKCS7(memBio(text).get(), &content_raw));
  BioPtr content(content_raw);
  if (!p7) fail(p7s_file, "not an S/MIME signed document" + opensslError());
  X509Ptr ca = loadCert(ca_file);
  StorePtr store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca.get());
  X509_VERIFY_PARAM_set_time(X509_STORE_get0_param(store.get()), toTimeT(now));
  BioPtr out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1)
    fail(p7s_file, "signature does not verify against " + ca_file.string() + opensslError());
  return bioText(out.get());
}

std::string withoutCr(std::string s) {
  s.erase(std::remove(s.begin(), s.end(), '\r'), s.end());
  return s;
}

// Seconds since the epoch of "YYYY-MM-DDTHH:MM:SS" (UTC; a zone suffix is ignored), or -1.
long long parseIsoUtc(const std::string& s) {
  std::tm tm{};
  std::istringstream in(s);
  in >> std::get_time(&tm, "%Y-%m-%dT%H:%M:%S");
  if (in.fail()) return -1;
  return static_cast<long long>(timegm(&tm));
}

std::string text(const tinyxml2::XMLElement* e) {
  const char* t = e ? e->GetText() : nullptr;
  std::string s = t ? t : "";
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

// Checks that the permissions document grants `subject` at `now`.
void checkGrant(const fs::path& p7s_file, const std::string& document, const std::string& subject,
                Clock::time_point now) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(document.c_str(), document.size()) != tinyxml2::XML_SUCCESS)
    fail(p7s_file, "the signed permissions are not XML (line " + std::to_string(doc.ErrorLineNum()) + ")");
  const auto* perms = doc.RootElement() ? doc.RootElement()->FirstChildElement("permissions") : nullptr;
  if (!perms) fail(p7s_file, "the signed document has no <permissions>");
  std::vector<std::string> subjects;
  for (auto* g = perms->FirstChildElement("grant"); g; g = g->NextSiblingElement("grant")) {
    const std::string s = text(g->FirstChildElement("subject_name"));
    subjects.push_back("'" + s + "'");
    if (s != subject) continue;
    const auto* validity = g->FirstChildElement("validity");
    const std::string nb = text(validity ? validity->FirstChildElement("not_before") : nullptr);
    const std::string na = text(validity ? validity->FirstChildElement("not_after") : nullptr);
    const long long t = static_cast<long long>(toTimeT(now));
    const long long b = parseIsoUtc(nb), a = parseIsoUtc(na);
    if (b < 0 || a < 0) fail(p7s_file, "grant for '" + subject + "' has no valid <validity>");
    if (t < b) fail(p7s_file, "grant for '" + subject + "' is not yet valid (not before " + nb + " UTC)");
    if (t > a) fail(p7s_file, "grant for '" + subject + "' has expired (not after " + na + " UTC)");
    return;
  }
  std::string list;
  for (const auto& s : subjects) list += (list.empty() ? "" : ", ") + s;
  fail(p7s_file,
       "no grant for the certificate's subject '" + subject + "' (grants: " + (list.empty() ? "none" : list) + ")");
}

// Checks `cert` (from `cert_file`) is issued by the CA in `ca_file` and valid at `now`.
void checkIssued(X509* cert, const fs::path& cert_file, const fs::path& ca_file, Clock::time_point now) {
  X509Ptr ca = loadCert(ca_file);
  StorePtr store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca.get());
  StoreCtxPtr ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr);
  X509_STORE_CTX_set_time(ctx.get(), 0, toTimeT(now));
  if (X509_verify_cert(ctx.get()) == 1) return;
  const int err = X509_STORE_CTX_get_error(ctx.get());
  const int depth = X509_STORE_CTX_get_error_depth(ctx.get());
  X509* bad = X509_STORE_CTX_get_current_cert(ctx.get());
  const fs::path& file = depth == 0 ? cert_file : ca_file;
  ERR_clear_error();
  if (bad && err == X509_V_ERR_CERT_HAS_EXPIRED)
    fail(file, "certificate has expired (not after " + formatTime(X509_get0_notAfter(bad), ' ') + ")");
  if (bad && err == X509_V_ERR_CERT_NOT_YET_VALID)
    fail(file, "certificate is not yet valid (not before " + formatTime(X509_get0_notBefore(bad), ' ') + ")");
  fail(cert_file, "not issued by " + ca_file.string() + " (" + X509_verify_cert_error_string(err) + ")");
}

}  // namespace

bool isKeystore(const fs::path& dir) { return missingKeystoreFile(dir).empty(); }

void createKeystore(const fs::path& dir) {
  if (isKeystore(dir)) fail(dir, "already holds a keystore");
  makeDirs(dir / "public");
  makeDirs(dir / "private");
  makeDirs(dir / "enclaves");
  ::chmod((dir / "private").c_str(), 0700);
  const auto now = Clock::now();
  PkeyPtr key = generateKey();
  X509Ptr cert =
      makeCert(kCaCommonName, key.get(), nullptr, key.get(), true, now, now + std::chrono::hours(24 * kValidityDays));
  writeFile(dir / "private/ca.key.pem", keyPem(key.get()), 0600);
  writeFile(dir / "public/ca.cert.pem", certPem(cert.get()), 0644);
  for (const char* which : {"identity_ca", "permissions_ca"}) {
    symlink(dir / "public/ca.cert.pem", dir / "public" / (std::string(which) + ".cert.pem"));
    symlink(dir / "private/ca.key.pem", dir / "private" / (std::string(which) + ".key.pem"));
  }
  writeFile(dir / "enclaves/governance.xml", kGovernanceXml, 0644);
  signFile(loadCa(dir, "permissions_ca"), dir / "enclaves/governance.xml", dir / "enclaves/governance.p7s");
}

void validateEnclaveName(const std::string& name) {
  auto bad = [&](const std::string& why) {
    throw SecurityError("invalid enclave name '" + name + "': " + why +
                        " (an absolute ROS path such as '/', '/flight_controller' or '/ops/operator')");
  };
  if (name.empty()) bad("it is empty");
  if (name[0] != '/') bad("it must start with '/'");
  if (name == "/") return;
  if (name.back() == '/') bad("it must not end with '/'");
  if (name.size() > 255) bad("it is longer than 255 characters");
  std::size_t start = 1;
  while (start <= name.size()) {
    const std::size_t end = std::min(name.find('/', start), name.size());
    const std::string token = name.substr(start, end - start);
    if (token.empty()) bad("it holds an empty token ('//')");
    if (std::isdigit(static_cast<unsigned char>(token[0]))) bad("token '" + token + "' starts with a digit");
    for (char c : token)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_')
        bad("token '" + token + "' holds '" + std::string(1, c) + "' (only letters, digits and '_')");
    start = end + 1;
  }
}

fs::path enclaveDir(const fs::path& keystore, const std::string& name) {
  validateEnclaveName(name);
  return name == "/" ? keystore / "enclaves" : keystore / "enclaves" / name.substr(1);
}

void createEnclave(const fs::path& keystore, const std::string& name, const std::optional<Policy>& policy,
                   const EnclaveOptions& options) {
  const fs::path dir = enclaveDir(keystore, name);
  requireKeystore(keystore);
  const Enclave* enclave = nullptr;
  Policy fallback;
  if (policy) {
    enclave = policy->find(name);
    if (!enclave) {
      std::string have;
      for (const auto& e : policy->enclaves) have += (have.empty() ? "" : ", ") + e.path;
      throw SecurityError("the policy has no enclave '" + name + "' (it has: " + (have.empty() ? "none" : have) + ")");
    }
  } else {
    fallback = defaultPolicy(name);
    enclave = &fallback.enclaves.front();
  }
  const fs::path id_keystore = options.identity_ca_keystore.empty() ? keystore : options.identity_ca_keystore;
  const fs::path perm_keystore = options.permissions_ca_keystore.empty() ? keystore : options.permissions_ca_keystore;
  if (id_keystore != keystore) requireKeystore(id_keystore);
  if (perm_keystore != keystore) requireKeystore(perm_keystore);
  const Ca identity_ca = loadCa(id_keystore, "identity_ca");
  const Ca permissions_ca = loadCa(perm_keystore, "permissions_ca");

  makeDirs(dir);
  for (const char* f : {"identity_ca.cert.pem", "permissions_ca.cert.pem"}) symlink(keystore / "public" / f, dir / f);
  if (name != "/") symlink(keystore / "enclaves/governance.p7s", dir / "governance.p7s");

  const auto now = Clock::now();
  const auto not_before = options.not_before.value_or(now);
  const auto not_after = options.not_after.value_or(now + std::chrono::hours(24 * kValidityDays));
  PkeyPtr key = generateKey();
  X509Ptr cert = makeCert(name, key.get(), identity_ca.cert.get(), identity_ca.key.get(), false, not_before, not_after);
  writeFile(dir / "key.pem", keyPem(key.get()), 0600);
  writeFile(dir / "cert.pem", certPem(cert.get()), 0644);

  const GrantValidity validity{formatTime(X509_get0_notBefore(cert.get()), 'T'),
                               formatTime(X509_get0_notAfter(cert.get()), 'T')};
  Enclave grant = *enclave;
  grant.path = name;
  writeFile(dir / "permissions.xml", permissionsXml(grant, subjectRfc2253(cert.get()), validity), 0644);
  signFile(permissions_ca, dir / "permissions.xml", dir / "permissions.p7s");
}

std::vector<std::string> listEnclaves(const fs::path& keystore) {
  requireKeystore(keystore);
  const fs::path root = keystore / "enclaves";
  std::vector<std::string> names;
  std::error_code ec;
  if (fs::is_regular_file(root / "cert.pem", ec)) names.push_back("/");
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (it->is_directory(ec) && !it->is_symlink(ec) && fs::is_regular_file(it->path() / "cert.pem", ec))
      names.push_back("/" + it->path().lexically_relative(root).generic_string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

EnclaveFiles enclaveFiles(const fs::path& d) {
  return EnclaveFiles{d / "identity_ca.cert.pem",    d / "cert.pem",       d / "key.pem",
                      d / "permissions_ca.cert.pem", d / "governance.p7s", d / "permissions.p7s",
                      d / "permissions.xml"};
}

EnclaveFiles validateEnclave(const fs::path& enclave_dir, Clock::time_point now) {
  const EnclaveFiles f = enclaveFiles(enclave_dir);
  for (const fs::path* p : {&f.identity_ca_cert, &f.cert, &f.key, &f.permissions_ca_cert, &f.governance, &f.permissions,
                            &f.permissions_xml}) {
    std::error_code ec;
    if (!fs::exists(*p, ec)) fail(*p, fs::is_symlink(*p, ec) ? "missing (dangling symlink)" : "missing");
    if (!fs::is_regular_file(*p, ec)) fail(*p, "not a regular file");
    if (::access(p->c_str(), R_OK) != 0) fail(*p, std::string("cannot be read: ") + std::strerror(errno));
  }
  X509Ptr cert = loadCert(f.cert);
  PkeyPtr key = loadKey(f.key);
  if (EVP_PKEY_eq(X509_get0_pubkey(cert.get()), key.get()) != 1)
    fail(f.key, "does not match the public key of " + f.cert.string());
  checkIssued(cert.get(), f.cert, f.identity_ca_cert, now);
  verifySigned(f.governance, f.permissions_ca_cert, now);
  const std::string permissions = verifySigned(f.permissions, f.permissions_ca_cert, now);
  if (withoutCr(permissions) != withoutCr(readFile(f.permissions_xml)))
    fail(f.permissions_xml, "differs from the document signed in " + f.permissions.string());
  checkGrant(f.permissions, permissions, subjectRfc2253(cert.get()), now);
  return f;
}

EnclaveFiles validateEnclave(const fs::path& keystore, const std::string& name, Clock::time_point now) {
  return validateEnclave(enclaveDir(keystore, name), now);
}

}  // namespace ironflight::security
