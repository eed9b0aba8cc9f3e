// The ROS 2 parameter services of every Node and /parameter_events, as
// rclcpp's ParameterService and NodeParameters serve them (Humble).
#include <rcl_interfaces/msg/ParameterEventPubSubTypes.h>
#include <rcl_interfaces/msg/ParameterType.h>
#include <rcl_interfaces/srv/DescribeParametersPubSubTypes.h>
#include <rcl_interfaces/srv/GetParameterTypesPubSubTypes.h>
#include <rcl_interfaces/srv/GetParametersPubSubTypes.h>
#include <rcl_interfaces/srv/ListParametersPubSubTypes.h>
#include <rcl_interfaces/srv/SetParametersAtomicallyPubSubTypes.h>
#include <rcl_interfaces/srv/SetParametersPubSubTypes.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "ironflight/framework/node.hpp"

namespace ironflight::framework {

namespace ri = rcl_interfaces;
namespace pt = rcl_interfaces::msg::ParameterType_Constants;

namespace {

std::uint8_t typeCode(const std::string& type) {
  if (type == "bool") return pt::PARAMETER_BOOL;
  if (type == "integer") return pt::PARAMETER_INTEGER;
  if (type == "double") return pt::PARAMETER_DOUBLE;
  if (type == "string") return pt::PARAMETER_STRING;
  if (type == "double_array") return pt::PARAMETER_DOUBLE_ARRAY;
  if (type == "string_array") return pt::PARAMETER_STRING_ARRAY;
  return pt::PARAMETER_NOT_SET;
}

// rclcpp::to_string(ParameterType): the names Parameters uses, and those it has no parameter of.
std::string typeName(std::uint8_t code) {
  switch (code) {
    case pt::PARAMETER_BOOL: return "bool";
    case pt::PARAMETER_INTEGER: return "integer";
    case pt::PARAMETER_DOUBLE: return "double";
    case pt::PARAMETER_STRING: return "string";
    case pt::PARAMETER_BYTE_ARRAY: return "byte_array";
    case pt::PARAMETER_BOOL_ARRAY: return "bool_array";
    case pt::PARAMETER_INTEGER_ARRAY: return "integer_array";
    case pt::PARAMETER_DOUBLE_ARRAY: return "double_array";
    case pt::PARAMETER_STRING_ARRAY: return "string_array";
    default: return "not set";
  }
}

ri::msg::ParameterValue toMsg(const ParameterDescriptor& d) {
  ri::msg::ParameterValue v;
  v.type(typeCode(d.type));
  switch (v.type()) {
    case pt::PARAMETER_BOOL: v.bool_value(d.value.as<bool>()); break;
    case pt::PARAMETER_INTEGER: v.integer_value(d.value.as<std::int64_t>()); break;
    case pt::PARAMETER_DOUBLE: v.double_value(d.value.as<double>()); break;
    case pt::PARAMETER_STRING: v.string_value(d.value.as<std::string>()); break;
    case pt::PARAMETER_DOUBLE_ARRAY: v.double_array_value(d.value.as<std::vector<double>>()); break;
    case pt::PARAMETER_STRING_ARRAY: v.string_array_value(d.value.as<std::vector<std::string>>()); break;
    default: break;
  }
  return v;
}

// The value of a request as Parameters holds it; types Parameters has no parameter of keep their name (so the
// check refuses them as a type mismatch) and an empty value.
ParameterAssignment fromMsg(const ri::msg::Parameter& p) {
  ParameterAssignment a{p.name(), typeName(p.value().type()), YAML::Node()};
  const auto& v = p.value();
  switch (v.type()) {
    case pt::PARAMETER_BOOL: a.value = YAML::Node(v.bool_value()); break;
    case pt::PARAMETER_INTEGER: a.value = YAML::Node(static_cast<long>(v.integer_value())); break;
    case pt::PARAMETER_DOUBLE: a.value = YAML::Node(v.double_value()); break;
    case pt::PARAMETER_STRING: a.value = YAML::Node(v.string_value()); break;
    case pt::PARAMETER_DOUBLE_ARRAY: a.value = YAML::Node(v.double_array_value()); break;
    case pt::PARAMETER_STRING_ARRAY: a.value = YAML::Node(v.string_array_value()); break;
    default: break;
  }
  return a;
}

ri::msg::ParameterDescriptor toDescriptorMsg(const ParameterDescriptor& d) {
  ri::msg::ParameterDescriptor m;
  m.name(d.name);
  m.type(typeCode(d.type));
  m.description(d.description);
  m.read_only(d.read_only);
  m.dynamic_typing(false);
  if (d.range && d.type == "integer") {
    // The integer bounds inside the range (an unbounded side: the int64 limit).
    constexpr double kLow = static_cast<double>(std::numeric_limits<std::int64_t>::min());
    constexpr double kHigh = static_cast<double>(std::numeric_limits<std::int64_t>::max());
    ri::msg::IntegerRange r;
    r.from_value(d.range->min <= kLow ? std::numeric_limits<std::int64_t>::min()
                                      : static_cast<std::int64_t>(std::ceil(d.range->min)));
    r.to_value(d.range->max >= kHigh ? std::numeric_limits<std::int64_t>::max()
                                     : static_cast<std::int64_t>(std::floor(d.range->max)));
    r.step(0);
    m.integer_range().push_back(r);
  } else if (d.range && (d.type == "double" || d.type == "double_array")) {
    ri::msg::FloatingPointRange r;
    r.from_value(d.range->min);
    r.to_value(d.range->max);
    r.step(0.0);
    m.floating_point_range().push_back(r);
  }
  return m;
}

// rclcpp's NodeParameters::list_parameters: with no prefix every name whose
// dots are fewer than `depth` (0: any); with prefixes the names equal to one
// or under "prefix." within `depth` more dots. Each listed name's part before
// its last dot is a prefix of the result.
ri::msg::ListParametersResult listParameters(const std::vector<ParameterDescriptor>& declared,
                                             const std::vector<std::string>& prefixes, std::uint64_t depth) {
  constexpr std::uint64_t kRecursive = ri::srv::ListParameters_Request_Constants::DEPTH_RECURSIVE;
  auto dots = [](const std::string& s) { return static_cast<std::uint64_t>(std::count(s.begin(), s.end(), '.')); };
  ri::msg::ListParametersResult result;
  for (const auto& d : declared) {
    const std::string& name = d.name;
    const bool all = prefixes.empty() && (depth == kRecursive || dots(name) < depth);
    const bool under = std::any_of(prefixes.begin(), prefixes.end(), [&](const std::string& prefix) {
      if (name == prefix) return true;
      if (name.rfind(prefix + ".", 0) != 0) return false;
      return depth == kRecursive || dots(name.substr(prefix.size())) < depth;
    });
    if (!all && !under) continue;
    result.names().push_back(name);
    const auto last = name.find_last_of('.');
    if (last == std::string::npos) continue;
    const std::string prefix = name.substr(0, last);
    if (std::find(result.prefixes().begin(), result.prefixes().end(), prefix) == result.prefixes().end())
      result.prefixes().push_back(prefix);
  }
  return result;
}

}  // namespace

struct Node::ParameterServices {
  std::mutex set_mutex;  // one set at a time: check, offer and store are one step
  std::shared_ptr<Publisher<ri::msg::ParameterEventPubSubType>> events;
  std::vector<std::shared_ptr<Executable>> services;
};

ParameterSetResult Node::onSetParameter(const std::string&, const YAML::Node&) { return {}; }

std::vector<ParameterSetResult> Node::setParameters(const std::vector<ParameterAssignment>& assignments) {
  std::vector<ParameterSetResult> results;
  for (const auto& a : assignments) results.push_back(setParametersAtomically({a}));
  return results;
}

ParameterSetResult Node::setParametersAtomically(const std::vector<ParameterAssignment>& assignments) {
  std::lock_guard<std::mutex> lock(parameter_services_->set_mutex);
  for (const auto& a : assignments) {
    ParameterSetResult r = parameters_.check(a.name, a.type, a.value);
    if (!r.successful) return r;
  }
  for (const auto& a : assignments) {
    ParameterSetResult r = onSetParameter(a.name, a.value);
    if (!r.successful) return r;
  }
  storeParameters(assignments);
  return {};
}

namespace {
ri::msg::ParameterEvent parameterEvent(std::int64_t now_ns, const std::string& node) {
  ri::msg::ParameterEvent event;
  event.stamp().sec(static_cast<std::int32_t>(now_ns / 1000000000));
  event.stamp().nanosec(static_cast<std::uint32_t>(now_ns % 1000000000));
  event.node(node);
  return event;
}
}  // namespace

void Node::storeParameters(const std::vector<ParameterAssignment>& assignments) {
  ri::msg::ParameterEvent event = parameterEvent(clock_.nowNs(), fullyQualifiedName());
  for (const auto& a : assignments) {
    parameters_.set(a.name, a.type, a.value);
    ri::msg::Parameter p;
    p.name(a.name);
    p.value(toMsg(*parameters_.describe(a.name)));
    event.changed_parameters().push_back(p);
  }
  if (parameter_services_->events) parameter_services_->events->publish(event);
}

void Node::createParameterServices(bool serve) {
  parameter_services_ = std::make_shared<ParameterServices>();
  if (!serve) return;
  ParameterServices& ps = *parameter_services_;
  const QosProfile qos = QosProfile::parameters();  // rmw_qos_profile_parameters and _parameter_events
  ps.events = std::make_shared<Publisher<ri::msg::ParameterEventPubSubType>>(*this, "/parameter_events", qos);
  keepPublisher(ps.events);
  // A declaration is a new_parameters event, as rclcpp's declare_parameter publishes it.
  parameters_.onDeclared([this, events = ps.events](const ParameterDescriptor& d) {
    ri::msg::ParameterEvent event = parameterEvent(clock_.nowNs(), fullyQualifiedName());
    ri::msg::Parameter p;
    p.name(d.name);
    p.value(toMsg(d));
    event.new_parameters().push_back(p);
    events->publish(event);
  });

  using ListReq = ri::srv::ListParameters_RequestPubSubType;
  using ListResp = ri::srv::ListParameters_ResponsePubSubType;
  ps.services.push_back(createService<ListReq, ListResp>(
      "~/list_parameters",
      [this](const ri::srv::ListParameters_Request& req, ri::srv::ListParameters_Response& resp) {
        resp.result(listParameters(parameters_.list(), req.prefixes(), req.depth()));
      },
      qos));

  // As rclcpp: a name that is not declared makes the whole answer empty.
  using GetReq = ri::srv::GetParameters_RequestPubSubType;
  using GetResp = ri::srv::GetParameters_ResponsePubSubType;
  ps.services.push_back(createService<GetReq, GetResp>(
      "~/get_parameters",
      [this](const ri::srv::GetParameters_Request& req, ri::srv::GetParameters_Response& resp) {
        std::vector<ri::msg::ParameterValue> values;
        for (const auto& name : req.names()) {
          const auto d = parameters_.describe(name);
          if (!d) return;
          values.push_back(toMsg(*d));
        }
        resp.values(values);
      },
      qos));

  using SetReq = ri::srv::SetParameters_RequestPubSubType;
  using SetResp = ri::srv::SetParameters_ResponsePubSubType;
  ps.services.push_back(createService<SetReq, SetResp>(
      "~/set_parameters",
      [this](const ri::srv::SetParameters_Request& req, ri::srv::SetParameters_Response& resp) {
        std::vector<ParameterAssignment> assignments;
        for (const auto& p : req.parameters()) assignments.push_back(fromMsg(p));
        for (const auto& r : setParameters(assignments)) {
          ri::msg::SetParametersResult m;
          m.successful(r.successful);
          m.reason(r.reason);
          resp.results().push_back(m);
        }
      },
      qos));

  using AtomicReq = ri::srv::SetParametersAtomically_RequestPubSubType;
  using AtomicResp = ri::srv::SetParametersAtomically_ResponsePubSubType;
  ps.services.push_back(createService<AtomicReq, AtomicResp>(
      "~/set_parameters_atomically",
      [this](const ri::srv::SetParametersAtomically_Request& req, ri::srv::SetParametersAtomically_Response& resp) {
        std::vector<ParameterAssignment> assignments;
        for (const auto& p : req.parameters()) assignments.push_back(fromMsg(p));
        const ParameterSetResult r = setParametersAtomically(assignments);
        resp.result().successful(r.successful);
        resp.result().reason(r.reason);
      },
      qos));

  using DescribeReq = ri::srv::DescribeParameters_RequestPubSubType;
  using DescribeResp = ri::srv::DescribeParameters_ResponsePubSubType;
  ps.services.push_back(createService<DescribeReq, DescribeResp>(
      "~/describe_parameters",
      [this](const ri::srv::DescribeParameters_Request& req, ri::srv::DescribeParameters_Response& resp) {
        std::vector<ri::msg::ParameterDescriptor> descriptors;
        for (const auto& name : req.names()) {
          const auto d = parameters_.describe(name);
          if (!d) return;
          descriptors.push_back(toDescriptorMsg(*d));
        }
        resp.descriptors(descriptors);
      },
      qos));

  using TypesReq = ri::srv::GetParameterTypes_RequestPubSubType;
  using TypesResp = ri::srv::GetParameterTypes_ResponsePubSubType;
  ps.services.push_back(createService<TypesReq, TypesResp>(
      "~/get_parameter_types",
      [this](const ri::srv::GetParameterTypes_Request& req, ri::srv::GetParameterTypes_Response& resp) {
        for (const auto& name : req.names()) {
          const auto d = parameters_.describe(name);
          resp.types().push_back(d ? typeCode(d->type) : pt::PARAMETER_NOT_SET);
        }
      },
      qos));
}

}  // namespace ironflight::framework
