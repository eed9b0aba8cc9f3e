// ironflight param list|get|set|dump — same verbs and output as `ros2 param`
// (Humble), over the rcl_interfaces services every ROS 2 node serves.
#include <rcl_interfaces/msg/ParameterType.h>
#include <rcl_interfaces/srv/GetParametersPubSubTypes.h>
#include <rcl_interfaces/srv/ListParametersPubSubTypes.h>
#include <rcl_interfaces/srv/SetParametersPubSubTypes.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>

#include "cli.hpp"
#include "ironflight/framework/node.hpp"

namespace ironflight::cli {

using namespace framework;
namespace ri = rcl_interfaces;
namespace pt = rcl_interfaces::msg::ParameterType_Constants;

namespace {
using ListClient = Client<ri::srv::ListParameters_RequestPubSubType, ri::srv::ListParameters_ResponsePubSubType>;
using GetClient = Client<ri::srv::GetParameters_RequestPubSubType, ri::srv::GetParameters_ResponsePubSubType>;
using SetClient = Client<ri::srv::SetParameters_RequestPubSubType, ri::srv::SetParameters_ResponsePubSubType>;

template <class ClientT>
std::shared_ptr<ClientT> connect(Node& node, const std::string& service, double timeout_s) {
  auto c = std::make_shared<ClientT>(node, service, QosProfile::parameters());
  node.adopt(c);
  c->start(c);
  if (!c->waitForService(std::chrono::milliseconds(static_cast<int>(timeout_s * 1000))))
    throw std::runtime_error("service '" + service + "' is not available (is the node running?)");
  return c;
}

std::string fqNode(const std::string& name) { return name.empty() || name[0] != '/' ? "/" + name : name; }

// A double as Python's str() prints it: the shortest text that reads back, with ".0" on whole numbers.
std::string pythonFloat(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  std::string s(buf, r.ptr);
  // Python switches to exponent notation from 1e16 and below 1e-4; to_chars' shortest form may differ there.
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string pythonBool(bool b) { return b ? "True" : "False"; }

std::string pythonString(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += (c == '\'' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return out + "'";
}

template <class T, class F>
std::string pythonList(const std::vector<T>& v, F format) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + format(v[i]);
  return out + "]";
}

// What `ros2 param get` prints for one value.
std::string getLine(const ri::msg::ParameterValue& v) {
  switch (v.type()) {
    case pt::PARAMETER_BOOL: return "Boolean value is: " + pythonBool(v.bool_value());
    case pt::PARAMETER_INTEGER: return "Integer value is: " + std::to_string(v.integer_value());
    case pt::PARAMETER_DOUBLE: return "Double value is: " + pythonFloat(v.double_value());
    case pt::PARAMETER_STRING: return "String value is: " + v.string_value();
    case pt::PARAMETER_BYTE_ARRAY:
      return "Byte values are: " + pythonList(v.byte_array_value(), [](std::uint8_t b) {
               char buf[8];
               std::snprintf(buf, sizeof(buf), "b'\\x%02x'", b);
               return std::string(buf);
             });
    case pt::PARAMETER_BOOL_ARRAY: return "Boolean values are: " + pythonList(v.bool_array_value(), pythonBool);
    case pt::PARAMETER_INTEGER_ARRAY:
      return "Integer values are: array('q', " +
             pythonList(v.integer_array_value(), [](std::int64_t i) { return std::to_string(i); }) + ")";
    case pt::PARAMETER_DOUBLE_ARRAY:
      return "Double values are: array('d', " + pythonList(v.double_array_value(), pythonFloat) + ")";
    case pt::PARAMETER_STRING_ARRAY: return "String values are: " + pythonList(v.string_array_value(), pythonString);
    default: return "Parameter not set.";
  }
}

// A scalar as PyYAML's safe_load types it: bool, int, float, else string.
const std::regex kBool("^(true|True|TRUE|false|False|FALSE|yes|Yes|YES|no|No|NO|on|On|ON|off|Off|OFF)$");
const std::regex kInt("^[-+]?[0-9]+$");
const std::regex kFloat(
    R"(^[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?$|^[-+]?\.(inf|Inf|INF)$|^\.(nan|NaN|NAN)$)");

bool yamlTrue(const std::string& s) {
  return std::regex_match(s, std::regex("^(true|True|TRUE|yes|Yes|YES|on|On|ON)$"));
}
double yamlFloat(const std::string& s) {
  if (s.find("inf") != std::string::npos || s.find("Inf") != std::string::npos || s.find("INF") != std::string::npos)
    return s[0] == '-' ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  if (s.find("nan") != std::string::npos || s.find("NaN") != std::string::npos || s.find("NAN") != std::string::npos)
    return std::numeric_limits<double>::quiet_NaN();
  return std::stod(s);
}

// `ros2 param set`'s value: the text read as YAML (a quoted scalar stays a string; a list is typed by its elements).
ri::msg::ParameterValue valueFromText(const std::string& text) {
  ri::msg::ParameterValue v;
  YAML::Node n;
  try {
    n = YAML::Load(text);
  } catch (const YAML::Exception&) {
    n = YAML::Node(text);
  }
  auto plain = [](const YAML::Node& s) { return s.Tag() != "!"; };  // "!" marks a quoted scalar
  if (n.IsSequence()) {
    std::vector<std::string> items;
    bool all_bool = true, all_int = true, all_number = true;
    for (const auto& e : n) {
      if (!e.IsScalar()) throw UsageError("a list value holds scalars only: " + text);
      const std::string s = e.Scalar();
      items.push_back(s);
      const bool p = plain(e);
      all_bool = all_bool && p && std::regex_match(s, kBool);
      all_int = all_int && p && std::regex_match(s, kInt);
      all_number = all_number && p && (std::regex_match(s, kInt) || std::regex_match(s, kFloat));
    }
    if (!items.empty() && all_bool) {
      v.type(pt::PARAMETER_BOOL_ARRAY);
      for (const auto& s : items) v.bool_array_value().push_back(yamlTrue(s));
    } else if (!items.empty() && all_int) {
      v.type(pt::PARAMETER_INTEGER_ARRAY);
      for (const auto& s : items) v.integer_array_value().push_back(std::stoll(s));
    } else if (!items.empty() && all_number) {
      v.type(pt::PARAMETER_DOUBLE_ARRAY);
      for (const auto& s : items) v.double_array_value().push_back(yamlFloat(s));
    } else {
      v.type(pt::PARAMETER_STRING_ARRAY);
      v.string_array_value(items);
    }
    return v;
  }
  const std::string s = n.IsScalar() ? n.Scalar() : text;
  const bool p = !n.IsScalar() || plain(n);
  if (p && std::regex_match(s, kBool)) {
    v.type(pt::PARAMETER_BOOL);
    v.bool_value(yamlTrue(s));
  } else if (p && std::regex_match(s, kInt)) {
    v.type(pt::PARAMETER_INTEGER);
    v.integer_value(std::stoll(s));
  } else if (p && std::regex_match(s, kFloat)) {
    v.type(pt::PARAMETER_DOUBLE);
    v.double_value(yamlFloat(s));
  } else {
    v.type(pt::PARAMETER_STRING);
    v.string_value(s);
  }
  return v;
}

// A string as PyYAML's dump writes it: plain unless it would read back as something else.
std::string yamlString(const std::string& s) {
  static const std::regex special(R"(^[-?:,\[\]{}#&*!|>'"%@`\s]|: |\s#|\s$|^(null|Null|NULL|~)$)");
  const bool quote = s.empty() || std::regex_match(s, kBool) || std::regex_match(s, kInt) ||
                     std::regex_match(s, kFloat) || std::regex_search(s, special) || s.find('\n') != std::string::npos;
  if (!quote) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string yamlScalar(const ri::msg::ParameterValue& v) {
  switch (v.type()) {
    case pt::PARAMETER_BOOL: return v.bool_value() ? "true" : "false";
    case pt::PARAMETER_INTEGER: return std::to_string(v.integer_value());
    case pt::PARAMETER_DOUBLE: {
      const double d = v.double_value();
      if (std::isnan(d)) return ".nan";
      if (std::isinf(d)) return d > 0 ? ".inf" : "-.inf";
      return pythonFloat(d);
    }
    case pt::PARAMETER_STRING: return yamlString(v.string_value());
    default: return "null";
  }
}

// The elements of an array value as YAML scalars; false for a scalar value.
bool yamlItems(const ri::msg::ParameterValue& v, std::vector<std::string>* out) {
  ri::msg::ParameterValue one;
  switch (v.type()) {
    case pt::PARAMETER_BYTE_ARRAY:
      for (auto b : v.byte_array_value()) out->push_back(std::to_string(b));
      return true;
    case pt::PARAMETER_BOOL_ARRAY:
      for (bool b : v.bool_array_value()) out->push_back(b ? "true" : "false");
      return true;
    case pt::PARAMETER_INTEGER_ARRAY:
      for (auto i : v.integer_array_value()) out->push_back(std::to_string(i));
      return true;
    case pt::PARAMETER_DOUBLE_ARRAY:
      one.type(pt::PARAMETER_DOUBLE);
      for (double d : v.double_array_value()) {
        one.double_value(d);
        out->push_back(yamlScalar(one));
      }
      return true;
    case pt::PARAMETER_STRING_ARRAY:
      for (const auto& s : v.string_array_value()) out->push_back(yamlString(s));
      return true;
    default: return false;
  }
}

// `ros2 param dump`'s tree: dotted names nested, keys sorted, lists in block style at the key's indentation.
struct DumpTree {
  std::map<std::string, DumpTree> children;
  const ri::msg::ParameterValue* value = nullptr;

  void insert(const std::string& name, const ri::msg::ParameterValue* v) {
    const auto dot = name.find('.');
    if (dot == std::string::npos) {
      children[name].value = v;
    } else {
      children[name.substr(0, dot)].insert(name.substr(dot + 1), v);
    }
  }
  void print(std::ostream& out, int indent) const {
    const std::string pad(static_cast<std::size_t>(indent), ' ');
    for (const auto& [key, child] : children) {
      std::vector<std::string> items;
      if (child.value && yamlItems(*child.value, &items)) {
        if (items.empty()) {
          out << pad << key << ": []\n";
        } else {
          out << pad << key << ":\n";
          for (const auto& i : items) out << pad << "- " << i << "\n";
        }
      } else if (child.value) {
        out << pad << key << ": " << yamlScalar(*child.value) << "\n";
      } else {
        out << pad << key << ":\n";
        child.print(out, indent + 2);
      }
    }
  }
};

std::vector<std::string> listNames(Node& node, const std::string& target, double timeout) {
  auto list = connect<ListClient>(node, target + "/list_parameters", timeout);
  ri::srv::ListParameters_Request req;
  req.depth(ri::srv::ListParameters_Request_Constants::DEPTH_RECURSIVE);
  auto r = list->call(req, std::chrono::seconds(5));
  if (!r) throw std::runtime_error("no reply from " + target + "/list_parameters");
  auto names = r->result().names();
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<ri::msg::ParameterValue> getValues(Node& node, const std::string& target,
                                               const std::vector<std::string>& names, double timeout) {
  auto get = connect<GetClient>(node, target + "/get_parameters", timeout);
  ri::srv::GetParameters_Request req;
  req.names(names);
  auto r = get->call(req, std::chrono::seconds(5));
  if (!r) throw std::runtime_error("no reply from " + target + "/get_parameters");
  return r->values();
}
}  // namespace

int paramCommand(const std::vector<std::string>& argv) {
  auto app = makeApp("param",
                     "A running node's parameters, as 'ros2 param'; works with any ROS 2 node: the rcl_interfaces\n"
                     "services under the node's name.");
  app->require_subcommand(1);
  std::string node_arg, name, value;
  double timeout = 5.0;
  auto* list = app->add_subcommand("list", "the node's parameter names");
  auto* get = app->add_subcommand("get", "one parameter's value");
  auto* set =
      app->add_subcommand("set", "set one parameter (VALUE read as YAML: 20 integer, 20.0 double, true, [1.0, 2.0])");
  auto* dump = app->add_subcommand(
      "dump", "every parameter as YAML (what a launch config's parameters or ros2 param load read)");
  for (CLI::App* sub : {list, get, set, dump}) {
    sub->add_option("NODE", node_arg, "node name (e.g. /demo/talker)")->required();
    sub->add_option("--timeout", timeout, "how long to wait for the node's services [s]");
  }
  for (CLI::App* sub : {get, set}) sub->add_option("NAME", name, "parameter name")->required();
  set->add_option("VALUE", value, "the new value, as YAML")->required();
  if (!parse(*app, argv)) return 0;
  const std::string target = fqNode(node_arg);
  validateFullyQualifiedName(target);
  Context ctx(cliContextOptions());
  Node node(ctx, cliNodeName(), framework::toolNodeOptions());

  if (list->parsed()) {
    std::cout << target << ":\n";
    for (const auto& n : listNames(node, target, timeout)) std::cout << "  " << n << "\n";
    return 0;
  }
  if (get->parsed()) {
    const auto values = getValues(node, target, {name}, timeout);
    if (values.empty()) {
      std::cout << "Parameter not set.\n";
      return 1;
    }
    std::cout << getLine(values[0]) << "\n";
    return 0;
  }
  if (set->parsed()) {
    auto set = connect<SetClient>(node, target + "/set_parameters", timeout);
    ri::msg::Parameter p;
    p.name(name);
    p.value(valueFromText(value));
    ri::srv::SetParameters_Request req;
    req.parameters({p});
    auto r = set->call(req, std::chrono::seconds(5));
    if (!r || r->results().size() != 1) throw std::runtime_error("no reply from " + target + "/set_parameters");
    const auto& result = r->results()[0];
    if (result.successful()) {
      std::cout << "Set parameter successful" << (result.reason().empty() ? "" : ": " + result.reason()) << "\n";
      return 0;
    }
    std::cerr << "Setting parameter failed" << (result.reason().empty() ? "" : ": " + result.reason()) << "\n";
    return 1;
  }
  {  // dump
    const auto names = listNames(node, target, timeout);
    const auto values =
        names.empty() ? std::vector<ri::msg::ParameterValue>{} : getValues(node, target, names, timeout);
    if (values.size() != names.size()) throw std::runtime_error(target + " did not return every listed parameter");
    DumpTree tree;
    for (std::size_t i = 0; i < names.size(); ++i) tree.insert(names[i], &values[i]);
    std::cout << target << ":\n  ros__parameters:\n";
    tree.print(std::cout, 4);
    return 0;
  }
}

}  // namespace ironflight::cli
