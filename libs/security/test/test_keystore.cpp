// Keystores as sros2 makes them, accepted by the real openssl program, and
// each refusal of validateEnclave naming the file and the reason.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "ironflight/security/keystore.hpp"
#include "ironflight/testing/shell.hpp"

namespace fs = std::filesystem;
using namespace ironflight::security;
using namespace std::chrono_literals;

namespace {

// A fresh directory under the system's temporary directory, removed at the end.
struct TempDir {
  fs::path path;
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "ironflight_security_XXXXXX").string();
    path = ::mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// Runs a shell command; returns its exit status and combined output.
std::pair<int, std::string> run(const std::string& cmd) {
  auto r = ironflight::testing::runShell(cmd);
  return {r.rc, r.out};
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const fs::path& f, const std::string& text) {
  fs::remove(f);
  std::ofstream(f, std::ios::binary) << text;
}

unsigned mode(const fs::path& f) { return static_cast<unsigned>(fs::status(f).permissions()) & 0777u; }

// The message of the SecurityError `f` throws ("" if none).
template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const SecurityError& e) {
    return e.what();
  }
  return "";
}

struct Keystore : ::testing::Test {
  static TempDir* tmp;
  static fs::path ks;
  static void SetUpTestSuite() {
    tmp = new TempDir;
    ks = tmp->path / "keys";
    createKeystore(ks);
    createEnclave(ks, "/flight_controller");
    createEnclave(ks, "/ops/operator");
  }
  static void TearDownTestSuite() { delete tmp; }
};
TempDir* Keystore::tmp = nullptr;
fs::path Keystore::ks;

}  // namespace

TEST_F(Keystore, LayoutIsSros2s) {
  for (const char* f :
       {"public/ca.cert.pem", "private/ca.key.pem", "enclaves/governance.xml", "enclaves/governance.p7s"})
    EXPECT_TRUE(fs::is_regular_file(ks / f)) << f;
  for (const char* f : {"identity_ca", "permissions_ca"}) {
    EXPECT_EQ(fs::read_symlink(ks / "public" / (std::string(f) + ".cert.pem")), "ca.cert.pem");
    EXPECT_EQ(fs::read_symlink(ks / "private" / (std::string(f) + ".key.pem")), "ca.key.pem");
  }
  EXPECT_EQ(mode(ks / "private/ca.key.pem"), 0600u);
  const fs::path e = ks / "enclaves/ops/operator";
  for (const char* f : {"cert.pem", "key.pem", "permissions.xml", "permissions.p7s"})
    EXPECT_TRUE(fs::is_regular_file(e / f) && !fs::is_symlink(e / f)) << f;
  EXPECT_EQ(fs::read_symlink(e / "identity_ca.cert.pem"), "../../../public/identity_ca.cert.pem");
  EXPECT_EQ(fs::read_symlink(e / "permissions_ca.cert.pem"), "../../../public/permissions_ca.cert.pem");
  EXPECT_EQ(fs::read_symlink(e / "governance.p7s"), "../../governance.p7s");
  EXPECT_EQ(mode(e / "key.pem"), 0600u);
  EXPECT_TRUE(isKeystore(ks));
  EXPECT_NE(errorOf([] { createKeystore(ks); }).find("already holds a keystore"), std::string::npos);
}

TEST_F(Keystore, GovernanceIsSros2sDefault) {
  const std::string g = slurp(ks / "enclaves/governance.xml");
  for (const char* s :
       {"<allow_unauthenticated_participants>false<", "<enable_join_access_control>true<",
        "<discovery_protection_kind>ENCRYPT<", "<liveliness_protection_kind>ENCRYPT<", "<rtps_protection_kind>SIGN<",
        "<topic_expression>*<", "<enable_read_access_control>true<", "<enable_write_access_control>true<",
        "<metadata_protection_kind>ENCRYPT<", "<data_protection_kind>ENCRYPT<", "<min>0</min>", "<max>232</max>"})
    EXPECT_NE(g.find(s), std::string::npos) << s;
}

TEST_F(Keystore, OpensslAcceptsEveryCertificateAndSignature) {
  const std::string ca = (ks / "public/ca.cert.pem").string();
  for (const fs::path& cert :
       {ks / "public/ca.cert.pem", ks / "enclaves/flight_controller/cert.pem", ks / "enclaves/ops/operator/cert.pem"}) {
    const auto [rc, out] = run("openssl verify -CAfile " + ca + " " + cert.string());
    EXPECT_EQ(rc, 0) << out;
    EXPECT_NE(out.find(": OK"), std::string::npos) << out;
  }
  const std::string perm_ca = (ks / "public/permissions_ca.cert.pem").string();
  for (const fs::path& p7s : {ks / "enclaves/governance.p7s", ks / "enclaves/flight_controller/permissions.p7s",
                              ks / "enclaves/ops/operator/permissions.p7s"}) {
    const auto [rc, out] =
        run("openssl smime -verify -text -in " + p7s.string() + " -CAfile " + perm_ca + " -out /dev/null");
    EXPECT_EQ(rc, 0) << p7s << ": " << out;
    EXPECT_NE(out.find("Verification successful"), std::string::npos) << out;
  }
  const auto [rc, out] =
      run("openssl x509 -noout -subject -issuer -dates -text -in " + (ks / "enclaves/ops/operator/cert.pem").string());
  EXPECT_EQ(rc, 0);
  EXPECT_NE(out.find("subject=CN = /ops/operator"), std::string::npos) << out;
  EXPECT_NE(out.find("issuer=CN = sros2CA"), std::string::npos) << out;
  EXPECT_NE(out.find("ecdsa-with-SHA256"), std::string::npos) << out;
  EXPECT_NE(out.find("prime256v1"), std::string::npos) << out;
}

TEST_F(Keystore, ListsEnclavesSorted) {
  EXPECT_EQ(listEnclaves(ks), (std::vector<std::string>{"/flight_controller", "/ops/operator"}));
}

TEST_F(Keystore, FreshEnclavesValidate) {
  EXPECT_NO_THROW(validateEnclave(ks, "/flight_controller"));
  const EnclaveFiles f = validateEnclave(ks / "enclaves/ops/operator");
  EXPECT_EQ(f.cert, ks / "enclaves/ops/operator/cert.pem");
}

TEST_F(Keystore, DefaultPermissionsGrantTheCertificatesSubjectEverything) {
  const std::string p = slurp(ks / "enclaves/flight_controller/permissions.xml");
  EXPECT_NE(p.find("<subject_name>CN=/flight_controller</subject_name>"), std::string::npos) << p;
  for (const char* t : {"<topic>rt/*</topic>", "<topic>rq/*Request</topic>", "<topic>rr/*Reply</topic>",
                        "<topic>ros_discovery_info</topic>", "<default>DENY</default>"})
    EXPECT_NE(p.find(t), std::string::npos) << t;
}

TEST(EnclaveName, RefusesNonRosPaths) {
  for (const char* good : {"/", "/flight_controller", "/ops/operator", "/_a/b1"})
    EXPECT_NO_THROW(validateEnclaveName(good));
  EXPECT_NE(errorOf([] { validateEnclaveName("flight"); }).find("must start with '/'"), std::string::npos);
  EXPECT_NE(errorOf([] { validateEnclaveName("/a/"); }).find("must not end with '/'"), std::string::npos);
  EXPECT_NE(errorOf([] { validateEnclaveName("/a//b"); }).find("empty token"), std::string::npos);
  EXPECT_NE(errorOf([] { validateEnclaveName("/1a"); }).find("starts with a digit"), std::string::npos);
  EXPECT_NE(errorOf([] { validateEnclaveName("/a-b"); }).find("holds '-'"), std::string::npos);
  EXPECT_NE(errorOf([] { validateEnclaveName(""); }).find("invalid enclave name ''"), std::string::npos);
}

TEST(Refusals, EachNamesTheFileAndTheReason) {
  TempDir tmp;
  const fs::path ks = tmp.path / "k", other = tmp.path / "other";
  createKeystore(ks);
  createKeystore(other);
  EXPECT_NE(errorOf([&] { createEnclave(tmp.path / "none", "/x"); }).find("not a keystore"), std::string::npos);

  // Issued by another keystore's CA.
  EnclaveOptions from_other;
  from_other.identity_ca_keystore = other;
  createEnclave(ks, "/foreign", std::nullopt, from_other);
  // Both CAs are CN=sros2CA: OpenSSL finds the namesake, whose signature fails.
  EXPECT_EQ(errorOf([&] { validateEnclave(ks, "/foreign"); }),
            (ks / "enclaves/foreign/cert.pem").string() + ": not issued by " +
                (ks / "enclaves/foreign/identity_ca.cert.pem").string() + " (certificate signature failure)");

  // Expired.
  EnclaveOptions expired;
  expired.not_before = std::chrono::system_clock::from_time_t(1262304000);  // 2010-01-01
  expired.not_after = std::chrono::system_clock::from_time_t(1577836800);   // 2020-01-01
  createEnclave(ks, "/old", std::nullopt, expired);
  EXPECT_EQ(errorOf([&] { validateEnclave(ks, "/old"); }),
            (ks / "enclaves/old/cert.pem").string() + ": certificate has expired (not after 2020-01-01 00:00:00 UTC)");

  // Not yet valid.
  EnclaveOptions future;
  future.not_before = std::chrono::system_clock::now() + 24h * 400;
  createEnclave(ks, "/future", std::nullopt, future);
  EXPECT_NE(
      errorOf([&] { validateEnclave(ks, "/future"); }).find("cert.pem: certificate is not yet valid (not before "),
      std::string::npos);

  // Permissions signed by another CA.
  EnclaveOptions signed_other;
  signed_other.permissions_ca_keystore = other;
  createEnclave(ks, "/unsigned", std::nullopt, signed_other);
  EXPECT_NE(errorOf([&] { validateEnclave(ks, "/unsigned"); })
                .find((ks / "enclaves/unsigned/permissions.p7s").string() + ": signature does not verify against " +
                      (ks / "enclaves/unsigned/permissions_ca.cert.pem").string()),
            std::string::npos);

  // Tampered permissions.p7s (its signed text) and permissions.xml.
  createEnclave(ks, "/tampered");
  const fs::path e = ks / "enclaves/tampered";
  const std::string p7s = slurp(e / "permissions.p7s");
  std::string bad = p7s;
  bad.replace(bad.find("<default>DENY</default>"), 23, "<default>ALLOW</default>");
  spit(e / "permissions.p7s", bad);
  EXPECT_NE(errorOf([&] { validateEnclave(e); })
                .find((e / "permissions.p7s").string() + ": signature does not verify against " +
                      (e / "permissions_ca.cert.pem").string()),
            std::string::npos);
  spit(e / "permissions.p7s", p7s);
  EXPECT_NO_THROW(validateEnclave(e));
  std::string xml = slurp(e / "permissions.xml");
  xml.replace(xml.find("<default>DENY</default>"), 23, "<default>ALLOW</default>");
  spit(e / "permissions.xml", xml);
  EXPECT_EQ(
      errorOf([&] { validateEnclave(e); }),
      (e / "permissions.xml").string() + ": differs from the document signed in " + (e / "permissions.p7s").string());

  // Missing key; a key of another enclave.
  createEnclave(ks, "/keyless");
  const fs::path k = ks / "enclaves/keyless";
  fs::copy_file(k / "key.pem", tmp.path / "keyless.key.pem");
  fs::remove(k / "key.pem");
  EXPECT_EQ(errorOf([&] { validateEnclave(k); }), (k / "key.pem").string() + ": missing");
  fs::copy_file(ks / "enclaves/old/key.pem", k / "key.pem");
  EXPECT_EQ(errorOf([&] { validateEnclave(k); }),
            (k / "key.pem").string() + ": does not match the public key of " + (k / "cert.pem").string());

  // A certificate whose subject the (validly signed) permissions do not
  // grant: /donor's permissions next to /mismatch's certificate.
  createEnclave(ks, "/mismatch");
  createEnclave(ks, "/donor");
  const fs::path m = ks / "enclaves/mismatch";
  for (const char* f : {"permissions.p7s", "permissions.xml"})
    fs::copy_file(ks / "enclaves/donor" / f, m / f, fs::copy_options::overwrite_existing);
  EXPECT_EQ(errorOf([&] { validateEnclave(m); }),
            (m / "permissions.p7s").string() +
                ": no grant for the certificate's subject 'CN=/mismatch' (grants: 'CN=/donor')");

  // An enclave that does not exist: its first file is missing.
  EXPECT_EQ(errorOf([&] { validateEnclave(ks, "/nonexistent"); }),
            (ks / "enclaves/nonexistent/identity_ca.cert.pem").string() + ": missing");
}
