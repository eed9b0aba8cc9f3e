// ROS 2 naming rules (rcl/rmw validation, rcl expansion and remapping),
// without any middleware. Invalid names throw NameError with a message
// that says which rule was broken.
//
//   node name   [A-Za-z_][A-Za-z0-9_]*, at most 255 characters
//   namespace   "/" or "/tok/tok", tokens [A-Za-z_][A-Za-z0-9_]*
//   topic       absolute "/a/b", relative "a/b", private "~" or "~/a";
//               substitutions {node}, {ns}, {namespace}
//   remapping   "from:=to" or "node:from:=to"; "__node:=name", "__ns:=/ns"
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace ironflight::framework {

struct NameError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// Throw NameError unless the name follows the rules above (the message says which one it breaks).
void validateNodeName(const std::string& name);
void validateNamespace(const std::string& ns);
// Validates a fully qualified (expanded) topic or service name.
void validateFullyQualifiedName(const std::string& name);

// Expands a topic or service name for a node, as rcl_expand_topic_name does,
// then validates the result.
std::string expandTopicName(const std::string& name, const std::string& node_name, const std::string& node_namespace);

// "/ns" + "node" -> "/ns/node"; "/" + "node" -> "/node".
std::string fullyQualifiedNodeName(const std::string& node_namespace, const std::string& node_name);

struct RemapRule {
  std::string node;  // empty: applies to every node
  std::string from;  // as written; "__node" / "__ns" for the special rules
  std::string to;
};

// Parses "[node:]from:=to"; throws NameError on malformed rules.
RemapRule parseRemapRule(const std::string& rule);

class Remapper {
 public:
  // Rules apply in the order given (add() appends); for each name the first matching rule wins, as in rcl.
  Remapper() = default;
  explicit Remapper(std::vector<RemapRule> rules) : rules_(std::move(rules)) {}
  void add(const RemapRule& rule) { rules_.push_back(rule); }

  // Node name and namespace after __node / __ns rules.
  std::string nodeName(const std::string& original) const;
  std::string nodeNamespace(const std::string& node_name, const std::string& original) const;
  // Expanded name after the first matching topic rule (rules expanded for the node).
  std::string remapTopic(const std::string& expanded_name, const std::string& node_name,
                         const std::string& node_namespace) const;

 private:
  std::vector<RemapRule> rules_;
};

// DDS topic names as rmw_fastrtps mangles them.
std::string ddsTopicName(const std::string& fq_topic);           // rt/...
std::string ddsRequestTopicName(const std::string& fq_service);  // rq/...Request
std::string ddsReplyTopicName(const std::string& fq_service);    // rr/...Reply
// Inverse of the above: returns false when the DDS name is not a ROS topic.
bool rosTopicFromDds(const std::string& dds_name, std::string* ros_name, bool* is_service);

}  // namespace ironflight::framework
