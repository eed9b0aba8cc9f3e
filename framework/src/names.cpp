#include "ironflight/framework/names.hpp"

#include <cctype>

namespace ironflight::framework {

namespace {
bool isTokenStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool isTokenChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

void validateTokens(const std::string& what, const std::string& name, std::size_t from) {
  std::size_t i = from;
  while (i < name.size()) {
    const std::size_t end = name.find('/', i);
    const std::string tok = name.substr(i, end == std::string::npos ? std::string::npos : end - i);
    if (tok.empty()) throw NameError(what + " '" + name + "' must not contain '//'");
    if (!isTokenStart(tok[0]))
      throw NameError(what + " '" + name + "': token '" + tok + "' must not start with a digit");
    for (char c : tok) {
      if (!isTokenChar(c))
        throw NameError(what + " '" + name + "' contains '" + std::string(1, c) +
                        "': only alphanumerics, '_' and '/' are allowed");
    }
    if (end == std::string::npos) break;
    i = end + 1;
    if (i == name.size()) throw NameError(what + " '" + name + "' must not end with '/'");
  }
}
}  // namespace

void validateNodeName(const std::string& name) {
  if (name.empty()) throw NameError("node name must not be empty");
  if (name.size() > 255) throw NameError("node name '" + name + "' is longer than 255 characters");
  if (!isTokenStart(name[0])) throw NameError("node name '" + name + "' must start with a letter or '_'");
  for (char c : name) {
    if (!isTokenChar(c))
      throw NameError("node name '" + name + "' contains '" + std::string(1, c) +
                      "': only alphanumerics and '_' are allowed");
  }
}

void validateNamespace(const std::string& ns) {
  if (ns.empty() || ns[0] != '/') throw NameError("namespace '" + ns + "' must be absolute (start with '/')");
  if (ns == "/") return;
  if (ns.back() == '/') throw NameError("namespace '" + ns + "' must not end with '/'");
  validateTokens("namespace", ns, 1);
}

void validateFullyQualifiedName(const std::string& name) {
  if (name.empty() || name[0] != '/') throw NameError("topic name '" + name + "' must be absolute");
  if (name == "/") throw NameError("topic name '/' is not a valid topic");
  if (name.back() == '/') throw NameError("topic name '" + name + "' must not end with '/'");
  validateTokens("topic name", name, 1);
}

std::string fullyQualifiedNodeName(const std::string& ns, const std::string& node) {
  return ns == "/" ? "/" + node : ns + "/" + node;
}

std::string expandTopicName(const std::string& name, const std::string& node_name, const std::string& node_namespace) {
  if (name.empty()) throw NameError("topic name must not be empty");
  validateNodeName(node_name);
  validateNamespace(node_namespace);
  std::string s = name;
  // Substitutions first, as rcl does.
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '{') {
      const std::size_t close = s.find('}', i);
      if (close == std::string::npos) throw NameError("topic name '" + name + "' has an unmatched '{'");
      const std::string key = s.substr(i + 1, close - i - 1);
      if (key == "node") out += node_name;
      else if (key == "ns" || key == "namespace") out += node_namespace == "/" ? "" : node_namespace.substr(1);
      else throw NameError("topic name '" + name + "' has unknown substitution '{" + key + "}'");
      i = close;
    } else if (s[i] == '}') {
      throw NameError("topic name '" + name + "' has an unmatched '}'");
    } else {
      out += s[i];
    }
  }
  s = out;
  const std::string fq_node = fullyQualifiedNodeName(node_namespace, node_name);
  std::string expanded;
  if (s[0] == '~') {
    if (s.size() > 1 && s[1] != '/') throw NameError("topic name '" + name + "': '~' must be followed by '/'");
    expanded = fq_node + s.substr(1);
  } else if (s[0] == '/') {
    expanded = s;
  } else {
    expanded = (node_namespace == "/" ? "" : node_namespace) + "/" + s;
  }
  if (expanded.find('~') != std::string::npos)
    throw NameError("topic name '" + name + "': '~' is only allowed at the start");
  validateFullyQualifiedName(expanded);
  return expanded;
}

RemapRule parseRemapRule(const std::string& rule) {
  const std::size_t sep = rule.find(":=");
  if (sep == std::string::npos || sep == 0 || sep + 2 >= rule.size())
    throw NameError("remapping rule '" + rule + "' must look like 'from:=to' or 'node:from:=to'");
  RemapRule r;
  std::string lhs = rule.substr(0, sep);
  r.to = rule.substr(sep + 2);
  const std::size_t colon = lhs.find(':');
  if (colon != std::string::npos) {
    r.node = lhs.substr(0, colon);
    lhs = lhs.substr(colon + 1);
    validateNodeName(r.node);
  }
  r.from = lhs;
  if (r.from.empty()) throw NameError("remapping rule '" + rule + "' has an empty 'from'");
  if (r.from == "__node") validateNodeName(r.to);
  if (r.from == "__ns") validateNamespace(r.to);
  return r;
}

std::string Remapper::nodeName(const std::string& original) const {
  for (const auto& r : rules_) {
    if (r.from == "__node" && (r.node.empty() || r.node == original)) return r.to;
  }
  return original;
}

std::string Remapper::nodeNamespace(const std::string& node_name, const std::string& original) const {
  for (const auto& r : rules_) {
    if (r.from == "__ns" && (r.node.empty() || r.node == node_name)) return r.to;
  }
  return original;
}

std::string Remapper::remapTopic(const std::string& expanded, const std::string& node_name,
                                 const std::string& node_namespace) const {
  for (const auto& r : rules_) {
    if (r.from == "__node" || r.from == "__ns") continue;
    if (!r.node.empty() && r.node != node_name) continue;
    if (expandTopicName(r.from, node_name, node_namespace) == expanded)
      return expandTopicName(r.to, node_name, node_namespace);
  }
  return expanded;
}

std::string ddsTopicName(const std::string& fq) { return "rt" + fq; }
std::string ddsRequestTopicName(const std::string& fq) { return "rq" + fq + "Request"; }
std::string ddsReplyTopicName(const std::string& fq) { return "rr" + fq + "Reply"; }

bool rosTopicFromDds(const std::string& dds, std::string* ros, bool* is_service) {
  auto ends = [&](const std::string& suffix) {
    return dds.size() > suffix.size() && dds.compare(dds.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (dds.rfind("rt/", 0) == 0) {
    *ros = dds.substr(2);
    *is_service = false;
    return true;
  }
  if (dds.rfind("rq/", 0) == 0 && ends("Request")) {
    *ros = dds.substr(2, dds.size() - 2 - 7);
    *is_service = true;
    return true;
  }
  if (dds.rfind("rr/", 0) == 0 && ends("Reply")) {
    *ros = dds.substr(2, dds.size() - 2 - 5);
    *is_service = true;
    return true;
  }
  return false;
}

}  // namespace ironflight::framework
