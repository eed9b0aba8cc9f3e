// SROS2 policy XML (version 0.2.0) and its translation into DDS permissions.
// Follows sros2 (Humble): policy/schemas/policy.xsd for the input, and
// policy/templates/dds/permissions.xsl for the output (name resolution, the
// rt/rq/rr prefixes and action topics, the ros_discovery_info rule added for
// rmw_fastrtps, sorted topics without duplicates).
#include "ironflight/security/policy.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "ironflight/config/markup.hpp"

namespace ironflight::security {

namespace {

using config::escapeMarkup;
using tinyxml2::XMLElement;

std::string trim(const char* text) {
  std::string s = text ? text : "";
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

// One kind of permission element: <topics publish subscribe>, <services reply
// request>, <actions call execute>.
struct Kind {
  const char* list;  // "topics"
  const char* item;  // "topic"
  const char* first;
  std::vector<std::string> Rules::*first_names;
  const char* second;
  std::vector<std::string> Rules::*second_names;
};

const Kind kKinds[] = {
    {"topics", "topic", "publish", &Rules::publish, "subscribe", &Rules::subscribe},
    {"services", "service", "reply", &Rules::reply, "request", &Rules::request},
    {"actions", "action", "call", &Rules::call, "execute", &Rules::execute},
};

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const tinyxml2::XMLNode* at, const std::string& why) const {
    throw SecurityError(source_ + ":" + std::to_string(at ? at->GetLineNum() : 1) + ": " + why);
  }

  const char* required(const XMLElement* e, const char* attr) const {
    const char* v = e->Attribute(attr);
    if (!v) fail(e, "<" + std::string(e->Name()) + "> needs attribute '" + attr + "'");
    return v;
  }

  void onlyAttributes(const XMLElement* e, std::set<std::string> allowed) const {
    allowed.insert("xml:base");
    for (auto* a = e->FirstAttribute(); a; a = a->Next()) {
      const std::string name = a->Name();
      if (!allowed.count(name) && name.rfind("xmlns", 0) != 0)
        fail(e, "<" + std::string(e->Name()) + "> has unknown attribute '" + name + "'");
    }
  }

  Policy read(const tinyxml2::XMLDocument& doc) const {
    const XMLElement* root = doc.RootElement();
    if (!root || std::string(root->Name()) != "policy") fail(root, "the root element must be <policy>");
    onlyAttributes(root, {"version"});
    const std::string version = required(root, "version");
    if (version != kPolicyVersion)
      fail(root, "policy version '" + version + "' is not supported (only " + kPolicyVersion + ")");
    Policy policy;
    bool seen = false;
    for (auto* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
      if (std::string(e->Name()) != "enclaves") fail(e, "unknown element <" + std::string(e->Name()) + "> in <policy>");
      seen = true;
      for (auto* en = e->FirstChildElement(); en; en = en->NextSiblingElement()) {
        if (std::string(en->Name()) != "enclave")
          fail(en, "unknown element <" + std::string(en->Name()) + "> in <enclaves>");
        readEnclave(en, policy);
      }
    }
    if (!seen) fail(root, "<policy> has no <enclaves>");
    return policy;
  }

 private:
  void readEnclave(const XMLElement* en, Policy& policy) const {
    onlyAttributes(en, {"path"});
    const std::string path = required(en, "path");
    if (policy.find(path)) fail(en, "enclave '" + path + "' appears twice");
    Enclave& enclave = policy.enclave(path);
    for (auto* ps = en->FirstChildElement(); ps; ps = ps->NextSiblingElement()) {
      if (std::string(ps->Name()) != "profiles")
        fail(ps, "unknown element <" + std::string(ps->Name()) + "> in <enclave>");
      onlyAttributes(ps, {"type"});
      for (auto* p = ps->FirstChildElement(); p; p = p->NextSiblingElement()) {
        const std::string name = p->Name();
        if (name == "metadata") continue;  // xs:anyType in policy.xsd; the xsl ignores it
        if (name != "profile") fail(p, "unknown element <" + name + "> in <profiles>");
        readProfile(p, enclave);
      }
    }
  }

  void readProfile(const XMLElement* p, Enclave& enclave) const {
    onlyAttributes(p, {"ns", "node"});
    const std::string ns = required(p, "ns");
    const std::string node = required(p, "node");
    Profile& profile = enclave.profile(ns, node);
    for (auto* list = p->FirstChildElement(); list; list = list->NextSiblingElement()) {
      const std::string name = list->Name();
      const Kind* kind = nullptr;
      for (const Kind& k : kKinds)
        if (name == k.list) kind = &k;
      if (!kind) fail(list, "unknown element <" + name + "> in <profile> (expected topics, services or actions)");
      onlyAttributes(list, {kind->first, kind->second});
      std::vector<std::vector<std::string>*> targets;
      for (const auto& [attr, member] :
           {std::pair{kind->first, kind->first_names}, std::pair{kind->second, kind->second_names}}) {
        const char* q = list->Attribute(attr);
        if (!q) continue;
        const std::string qualifier = q;
        if (qualifier == "ALLOW") {
          targets.push_back(&(profile.allow.*member));
        } else if (qualifier == "DENY") {
          targets.push_back(&(profile.deny.*member));
        } else {
          fail(list, std::string(attr) + "=\"" + qualifier + "\": the qualifier must be ALLOW or DENY");
        }
      }
      if (targets.empty()) fail(list, "<" + name + "> needs attribute '" + kind->first + "' or '" + kind->second + "'");
      bool any = false;
      for (auto* item = list->FirstChildElement(); item; item = item->NextSiblingElement()) {
        if (std::string(item->Name()) != kind->item)
          fail(item, "unknown element <" + std::string(item->Name()) + "> in <" + name + ">");
        const std::string value = trim(item->GetText());
        if (value.empty()) fail(item, "empty <" + std::string(kind->item) + ">");
        for (auto* t : targets) t->push_back(value);
        any = true;
      }
      if (!any) fail(list, "<" + name + "> names no " + kind->item);
    }
  }

  std::string source_;
};

std::string delimitNamespace(const std::string& ns) { return !ns.empty() && ns.back() == '/' ? ns : ns + "/"; }

// The DDS topics one rule grants, split into published and subscribed (the
// xsl's publish/subscribe/request/reply/call/execute modes).
void ddsTopics(const Profile& profile, const Rules& rules, std::set<std::string>& pub, std::set<std::string>& sub) {
  auto q = [&](const std::string& n) { return qualifiedName(profile, n); };
  for (const auto& t : rules.publish) pub.insert("rt" + q(t));
  for (const auto& t : rules.subscribe) sub.insert("rt" + q(t));
  for (const auto& s : rules.request) {
    pub.insert("rq" + q(s) + "Request");
    sub.insert("rr" + q(s) + "Reply");
  }
  for (const auto& s : rules.reply) {
    pub.insert("rr" + q(s) + "Reply");
    sub.insert("rq" + q(s) + "Request");
  }
  static const char* kGoalServices[] = {"cancel_goal", "get_result", "send_goal"};
  for (const auto& a : rules.call) {
    for (const char* g : kGoalServices) {
      pub.insert("rq" + q(a) + "/_action/" + g + "Request");
      sub.insert("rr" + q(a) + "/_action/" + g + "Reply");
    }
    sub.insert("rt" + q(a) + "/_action/feedback");
    sub.insert("rt" + q(a) + "/_action/status");
  }
  for (const auto& a : rules.execute) {
    for (const char* g : kGoalServices) {
      pub.insert("rr" + q(a) + "/_action/" + g + "Reply");
      sub.insert("rq" + q(a) + "/_action/" + g + "Request");
    }
    pub.insert("rt" + q(a) + "/_action/feedback");
    pub.insert("rt" + q(a) + "/_action/status");
  }
}

void writeRule(std::ostringstream& out, const char* tag, const std::set<std::string>& pub,
               const std::set<std::string>& sub) {
  out << "      <" << tag << ">\n"
      << "        <domains>\n"
      << "          <id_range>\n"
      << "            <min>0</min>\n"
      << "            <max>232</max>\n"
      << "          </id_range>\n"
      << "        </domains>\n";
  for (const auto& [what, topics] : {std::pair{"publish", &pub}, std::pair{"subscribe", &sub}}) {
    if (topics->empty()) continue;
    out << "        <" << what << ">\n          <topics>\n";
    for (const auto& t : *topics) out << "            <topic>" << escapeMarkup(t) << "</topic>\n";
    out << "          </topics>\n        </" << what << ">\n";
  }
  out << "      </" << tag << ">\n";
}

}  // namespace

bool Rules::empty() const {
  return publish.empty() && subscribe.empty() && reply.empty() && request.empty() && call.empty() && execute.empty();
}

bool Rules::operator==(const Rules& o) const {
  return publish == o.publish && subscribe == o.subscribe && reply == o.reply && request == o.request &&
         call == o.call && execute == o.execute;
}

bool Profile::operator==(const Profile& o) const {
  return ns == o.ns && node == o.node && allow == o.allow && deny == o.deny;
}

bool Enclave::operator==(const Enclave& o) const { return path == o.path && profiles == o.profiles; }

bool Policy::operator==(const Policy& o) const { return enclaves == o.enclaves; }

Profile& Enclave::profile(const std::string& ns, const std::string& node) {
  for (auto& p : profiles)
    if (p.ns == ns && p.node == node) return p;
  Profile p;
  p.ns = ns;
  p.node = node;
  profiles.push_back(p);
  return profiles.back();
}

Enclave& Policy::enclave(const std::string& path) {
  for (auto& e : enclaves)
    if (e.path == path) return e;
  enclaves.push_back(Enclave{path, {}});
  return enclaves.back();
}

const Enclave* Policy::find(const std::string& path) const {
  for (const auto& e : enclaves)
    if (e.path == path) return &e;
  return nullptr;
}

Policy defaultPolicy(const std::string& enclave_path) {
  Policy policy;
  Profile& p = policy.enclave(enclave_path).profile("/", "default");
  p.allow.publish = p.allow.subscribe = {"/*"};
  p.allow.reply = p.allow.request = {"/*"};
  p.allow.call = p.allow.execute = {"/*"};
  return policy;
}

Policy parsePolicy(const std::string& xml, const std::string& source) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS)
    throw SecurityError(source + ":" + std::to_string(doc.ErrorLineNum()) + ": malformed XML (" +
                        tinyxml2::XMLDocument::ErrorIDToName(doc.ErrorID()) + ")");
  return Reader(source).read(doc);
}

Policy readPolicy(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw SecurityError(file.string() + (std::filesystem::exists(file) ? ": cannot be read" : ": missing"));
  std::ostringstream s;
  s << in.rdbuf();
  return parsePolicy(s.str(), file.string());
}

std::string policyXml(const Policy& policy) {
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<policy version=\"" << kPolicyVersion << "\">\n"
      << "  <enclaves>\n";
  for (const auto& enclave : policy.enclaves) {
    out << "    <enclave path=\"" << escapeMarkup(enclave.path) << "\">\n"
        << "      <profiles>\n";
    for (const auto& p : enclave.profiles) {
      out << "        <profile ns=\"" << escapeMarkup(p.ns) << "\" node=\"" << escapeMarkup(p.node) << "\">\n";
      for (const auto& [qualifier, rules] : {std::pair{"ALLOW", &p.allow}, std::pair{"DENY", &p.deny}}) {
        for (const Kind& k : kKinds) {
          for (const auto& [attr, member] : {std::pair{k.first, k.first_names}, std::pair{k.second, k.second_names}}) {
            const auto& names = (*rules).*member;
            if (names.empty()) continue;
            out << "          <" << k.list << " " << attr << "=\"" << qualifier << "\">\n";
            for (const auto& n : names)
              out << "            <" << k.item << ">" << escapeMarkup(n) << "</" << k.item << ">\n";
            out << "          </" << k.list << ">\n";
          }
        }
      }
      out << "        </profile>\n";
    }
    out << "      </profiles>\n"
        << "    </enclave>\n";
  }
  out << "  </enclaves>\n"
      << "</policy>\n";
  return out.str();
}

void writePolicy(const Policy& policy, const std::filesystem::path& file) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw SecurityError(file.string() + ": cannot be written");
  out << policyXml(policy);
  if (!out.flush()) throw SecurityError(file.string() + ": cannot be written");
}

std::string qualifiedName(const Profile& profile, const std::string& name) {
  if (!name.empty() && name[0] == '/') return name;
  if (!name.empty() && name[0] == '~') return delimitNamespace(profile.ns) + profile.node + name.substr(1);
  return delimitNamespace(profile.ns) + name;
}

std::string permissionsXml(const Enclave& enclave, const std::string& subject_name, const GrantValidity& validity) {
  std::set<std::string> allow_pub, allow_sub, deny_pub, deny_sub;
  for (const auto& p : enclave.profiles) {
    ddsTopics(p, p.allow, allow_pub, allow_sub);
    ddsTopics(p, p.deny, deny_pub, deny_sub);
  }
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
         "omg_shared_ca_permissions.xsd\">\n"
      << "  <permissions>\n"
      << "    <grant name=\"" << escapeMarkup(enclave.path) << "\">\n"
      << "      <subject_name>" << escapeMarkup(subject_name) << "</subject_name>\n"
      << "      <validity>\n"
      << "        <not_before>" << validity.not_before << "</not_before>\n"
      << "        <not_after>" << validity.not_after << "</not_after>\n"
      << "      </validity>\n";
  if (!deny_pub.empty() || !deny_sub.empty()) writeRule(out, "deny_rule", deny_pub, deny_sub);
  if (!allow_pub.empty() || !allow_sub.empty()) writeRule(out, "allow_rule", allow_pub, allow_sub);
  // permissions.xsl's allow_ros_discovery_topic, which sros2 sets for rmw_fastrtps_cpp.
  writeRule(out, "allow_rule", {"ros_discovery_info"}, {"ros_discovery_info"});
  out << "      <default>DENY</default>\n"
      << "    </grant>\n"
      << "  </permissions>\n"
      << "</dds>\n";
  return out.str();
}

}  // namespace ironflight::security
