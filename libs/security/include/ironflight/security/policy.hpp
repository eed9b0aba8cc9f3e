// SROS2 access-control policies (policy XML version 0.2.0, the format
// `ros2 security generate_policy` writes) and their translation into a DDS
// permissions document, following sros2's policy/templates/dds/permissions.xsl.
//
//   <policy version="0.2.0">
//     <enclaves>
//       <enclave path="/flight_controller">
//         <profiles>
//           <profile ns="/" node="flight_controller">
//             <topics publish="ALLOW"><topic>/jets/setpoint</topic></topics>
//             <services reply="ALLOW"><service>~/get_state</service></services>
//
// Names follow the xsl: absolute (`/a`) as written, private (`~/a`) under
// <ns>/<node>, otherwise relative to the profile's namespace.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "ironflight/security/security_error.hpp"

namespace ironflight::security {

// The version attribute this library reads and writes.
inline constexpr const char* kPolicyVersion = "0.2.0";

// One qualifier's (ALLOW or DENY) names, by what the node does with them.
struct Rules {
  std::vector<std::string> publish;    // topics written
  std::vector<std::string> subscribe;  // topics read
  std::vector<std::string> reply;      // services served
  std::vector<std::string> request;    // services called
  std::vector<std::string> call;       // actions called
  std::vector<std::string> execute;    // actions served

  // True when no list holds a name.
  bool empty() const;
  // Same names in the same order, list by list.
  bool operator==(const Rules& o) const;
};

// One node's permissions: <profile ns node>.
struct Profile {
  std::string ns = "/";
  std::string node;
  Rules allow;
  Rules deny;

  // Same ns, node and rules.
  bool operator==(const Profile& o) const;
};

// One enclave (one DDS participant, one certificate): <enclave path>.
struct Enclave {
  std::string path;
  std::vector<Profile> profiles;

  // The profile of node `node` in namespace `ns`, added (empty) if absent.
  Profile& profile(const std::string& ns, const std::string& node);
  // Same path and profiles, in order.
  bool operator==(const Enclave& o) const;
};

struct Policy {
  std::vector<Enclave> enclaves;

  // The enclave at `path`, added (with no profile) if absent.
  Enclave& enclave(const std::string& path);
  // The enclave at `path`, or nullptr.
  const Enclave* find(const std::string& path) const;
  // Same enclaves, in order (what a write/read round trip keeps).
  bool operator==(const Policy& o) const;
};

// sros2's default policy (policy/defaults/policy.xml) for one enclave: node
// "default" in "/" may publish and subscribe every topic, serve and call every
// service and action ("/*"). What an enclave made without a policy gets.
Policy defaultPolicy(const std::string& enclave_path);

// Parses policy XML; `source` names it in errors ("<source>:<line>: reason").
// Throws SecurityError on malformed XML, a wrong version, an unknown element or
// attribute, a qualifier other than ALLOW/DENY, or a missing ns/node/path.
Policy parsePolicy(const std::string& xml, const std::string& source);

// Reads a policy file (parsePolicy with the file's path as source); a missing
// or unreadable file throws SecurityError naming it.
Policy readPolicy(const std::filesystem::path& file);

// The policy as XML, in generate_policy's layout: one <topics>/<services>/
// <actions> element per (access, qualifier) pair that has names.
std::string policyXml(const Policy& policy);

// Writes policyXml(policy) to `file`; throws SecurityError if it cannot.
void writePolicy(const Policy& policy, const std::filesystem::path& file);

// The fully qualified ROS name of `name` as seen by `profile` (the xsl's
// rule): "/a" stays, "~/a" → "<ns>/<node>/a", "a" → "<ns>/a".
std::string qualifiedName(const Profile& profile, const std::string& name);

// Validity and domains of a permissions grant.
struct GrantValidity {
  std::string not_before;  // "YYYY-MM-DDTHH:MM:SS" (UTC), as sros2 writes a certificate's dates
  std::string not_after;
};

// The DDS permissions document (permissions.xml) for `enclave`: one grant whose
// subject_name is `subject_name` (the certificate's subject as Fast DDS prints
// it, "CN=/x"); a deny_rule and an allow_rule with the profiles' DDS topic
// names (rt/<topic>, rq/<svc>Request, rr/<svc>Reply, the action topics),
// sorted and without duplicates, then the allow_rule for ros_discovery_info
// that sros2 adds for rmw_fastrtps; default DENY; domains 0-232.
std::string permissionsXml(const Enclave& enclave, const std::string& subject_name, const GrantValidity& validity);

}  // namespace ironflight::security
