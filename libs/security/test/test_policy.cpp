// SROS2 policy XML: round trip, file:line errors, and the DDS topic names of
// the permissions made from a policy.
#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <sstream>

#include "ironflight/security/keystore.hpp"
#include "ironflight/security/policy.hpp"

namespace fs = std::filesystem;
using namespace ironflight::security;

namespace {

std::string errorOf(const std::string& xml) {
  try {
    parsePolicy(xml, "p.xml");
  } catch (const SecurityError& e) {
    return e.what();
  }
  return "";
}

Policy samplePolicy() {
  Policy policy;
  Enclave& fc = policy.enclave("/flight_controller");
  Profile& p = fc.profile("/", "flight_controller");
  p.allow.publish = {"/jets/setpoint", "~/status"};
  p.allow.subscribe = {"/imu", "odom"};
  p.allow.reply = {"~/get_state"};
  p.allow.request = {"/supervisor/arm"};
  p.deny.publish = {"/jets/command"};
  Profile& q = policy.enclave("/ops/operator").profile("/ops", "operator");
  q.allow.call = {"takeoff"};
  return policy;
}

}  // namespace

TEST(Policy, RoundTrip) {
  const Policy policy = samplePolicy();
  const std::string xml = policyXml(policy);
  EXPECT_NE(xml.find("<policy version=\"0.2.0\">"), std::string::npos);
  EXPECT_NE(xml.find("<topics publish=\"DENY\">"), std::string::npos) << xml;
  EXPECT_EQ(parsePolicy(xml, "x"), policy);
  const fs::path file = fs::temp_directory_path() / ("ironflight_policy_" + std::to_string(::getpid()) + ".xml");
  writePolicy(policy, file);
  EXPECT_EQ(readPolicy(file), policy);
  fs::remove(file);
}

TEST(Policy, ReadsSros2sOwnLayout) {
  // As sros2's generate_policy writes it (both qualifiers on one element, metadata).
  const Policy p = parsePolicy(R"(<?xml version='1.0' encoding='UTF-8'?>
<policy version="0.2.0" xmlns:xi="http://www.w3.org/2001/XInclude">
  <enclaves>
    <enclave path="/talker_listener">
      <profiles>
        <profile ns="/" node="talker">
          <topics publish="ALLOW" subscribe="ALLOW">
            <topic>chatter</topic>
          </topics>
        </profile>
        <metadata/>
      </profiles>
    </enclave>
  </enclaves>
</policy>
)",
                               "x");
  ASSERT_NE(p.find("/talker_listener"), nullptr);
  const Profile& t = p.find("/talker_listener")->profiles.at(0);
  EXPECT_EQ(t.allow.publish, std::vector<std::string>{"chatter"});
  EXPECT_EQ(t.allow.subscribe, std::vector<std::string>{"chatter"});
}

TEST(Policy, BadInputNamesFileAndLine) {
  EXPECT_EQ(errorOf("<policy version=\"0.2.0\">\n<enclaves>\n</policy>"),
            "p.xml:2: malformed XML (XML_ERROR_MISMATCHED_ELEMENT)");
  EXPECT_EQ(errorOf("<policy version=\"0.1.0\"><enclaves/></policy>"),
            "p.xml:1: policy version '0.1.0' is not supported (only 0.2.0)");
  EXPECT_EQ(errorOf("<policy>\n</policy>"), "p.xml:1: <policy> needs attribute 'version'");
  EXPECT_EQ(errorOf("<policy version=\"0.2.0\">\n<enclaves>\n<enclave path=\"/a\">\n<profiles>\n"
                    "<profile ns=\"/\" node=\"n\">\n<topix publish=\"ALLOW\"/>\n</profile></profiles></enclave>"
                    "</enclaves></policy>"),
            "p.xml:6: unknown element <topix> in <profile> (expected topics, services or actions)");
  EXPECT_EQ(errorOf("<policy version=\"0.2.0\"><enclaves><enclave path=\"/a\"><profiles>\n"
                    "<profile ns=\"/\" node=\"n\"><topics publish=\"YES\"><topic>a</topic></topics>"
                    "</profile></profiles></enclave></enclaves></policy>"),
            "p.xml:2: publish=\"YES\": the qualifier must be ALLOW or DENY");
  EXPECT_EQ(errorOf("<policy version=\"0.2.0\"><enclaves><enclave path=\"/a\"><profiles>\n"
                    "<profile node=\"n\"/></profiles></enclave></enclaves></policy>"),
            "p.xml:2: <profile> needs attribute 'ns'");
  EXPECT_EQ(errorOf("<policy version=\"0.2.0\"><enclaves><enclave path=\"/a\"><profiles>\n"
                    "<profile ns=\"/\" node=\"n\"><services reply=\"ALLOW\">\n<topic>a</topic></services>"
                    "</profile></profiles></enclave></enclaves></policy>"),
            "p.xml:3: unknown element <topic> in <services>");
  try {
    readPolicy("/nonexistent/policy.xml");
    FAIL();
  } catch (const SecurityError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/policy.xml: missing");
  }
}

TEST(Policy, QualifiedNamesFollowTheXsl) {
  Profile p;
  p.ns = "/ops";
  p.node = "operator";
  EXPECT_EQ(qualifiedName(p, "/abs"), "/abs");
  EXPECT_EQ(qualifiedName(p, "rel"), "/ops/rel");
  EXPECT_EQ(qualifiedName(p, "~/priv"), "/ops/operator/priv");
  p.ns = "/";
  EXPECT_EQ(qualifiedName(p, "rel"), "/rel");
}

TEST(Policy, PermissionsHoldTheDdsNames) {
  const Policy policy = samplePolicy();
  const std::string x = permissionsXml(*policy.find("/flight_controller"), "CN=/flight_controller",
                                       {"2024-01-01T00:00:00", "2034-01-01T00:00:00"});
  const auto allow = x.find("<allow_rule>"), deny = x.find("<deny_rule>");
  ASSERT_NE(allow, std::string::npos);
  ASSERT_NE(deny, std::string::npos);
  EXPECT_LT(deny, allow);  // as the xsl: deny_rule first
  const std::string deny_part = x.substr(deny, allow - deny), allow_part = x.substr(allow);
  EXPECT_NE(deny_part.find("<topic>rt/jets/command</topic>"), std::string::npos);
  const auto sub = allow_part.find("<subscribe>");
  const std::string pub_part = allow_part.substr(0, sub), sub_part = allow_part.substr(sub);
  for (const char* t : {"rt/jets/setpoint", "rt/flight_controller/status", "rr/flight_controller/get_stateReply",
                        "rq/supervisor/armRequest"})
    EXPECT_NE(pub_part.find(std::string("<topic>") + t + "</topic>"), std::string::npos) << t;
  for (const char* t : {"rt/imu", "rt/odom", "rq/flight_controller/get_stateRequest", "rr/supervisor/armReply"})
    EXPECT_NE(sub_part.find(std::string("<topic>") + t + "</topic>"), std::string::npos) << t;
  EXPECT_NE(x.find("<topic>ros_discovery_info</topic>"), std::string::npos);
  EXPECT_NE(x.find("<subject_name>CN=/flight_controller</subject_name>"), std::string::npos);
  EXPECT_NE(x.find("<not_before>2024-01-01T00:00:00</not_before>"), std::string::npos);

  const std::string a = permissionsXml(*policy.find("/ops/operator"), "CN=/ops/operator", {"a", "b"});
  for (const char* t : {"rq/ops/takeoff/_action/send_goalRequest", "rr/ops/takeoff/_action/get_resultReply",
                        "rt/ops/takeoff/_action/feedback"})
    EXPECT_NE(a.find(std::string("<topic>") + t + "</topic>"), std::string::npos) << t;
  EXPECT_EQ(a.find("<deny_rule>"), std::string::npos);
}

TEST(Policy, EnclaveFromAPolicyValidates) {
  const fs::path ks = fs::temp_directory_path() / ("ironflight_policy_ks_" + std::to_string(::getpid()));
  fs::remove_all(ks);
  createKeystore(ks);
  const Policy policy = samplePolicy();
  createEnclave(ks, "/flight_controller", policy);
  EXPECT_NO_THROW(validateEnclave(ks, "/flight_controller"));
  std::ifstream in(ks / "enclaves/flight_controller/permissions.xml");
  std::ostringstream s;
  s << in.rdbuf();
  EXPECT_NE(s.str().find("<topic>rt/jets/setpoint</topic>"), std::string::npos);
  try {
    createEnclave(ks, "/absent", policy);
    ADD_FAILURE();
  } catch (const SecurityError& e) {
    EXPECT_STREQ(e.what(), "the policy has no enclave '/absent' (it has: /flight_controller, /ops/operator)");
  }
  fs::remove_all(ks);
}
