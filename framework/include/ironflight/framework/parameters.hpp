// Typed, declared node parameters with defaults and ranges, as rclcpp's
// declare_parameter. Values come from launch YAML (ParameterOverrides keep the
// file and line of each value), so a bad value is an error that names the
// parameter, the file and the line.
#pragma once

#include <yaml-cpp/yaml.h>

#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ironflight::framework {

struct ParameterError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct ParameterSource {
  YAML::Node value;
  std::string file;           // empty when set from code or the command line
  int line = 0;               // 1-based
  std::string where() const;  // "file:line" or "override"
};
using ParameterOverrides = std::map<std::string, ParameterSource>;

struct ParameterRange {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};

struct ParameterDescriptor {
  std::string name;
  std::string type;  // bool, integer, double, string, double_array, string_array
  std::string description;
  std::optional<ParameterRange> range;
  YAML::Node value;
};

class Parameters {
 public:
  // Without overrides every declare() returns its default; overrides come from launch YAML or NodeOptions.
  Parameters() = default;
  explicit Parameters(ParameterOverrides overrides) : overrides_(std::move(overrides)) {}

  // Declares a parameter and returns its value: the override when one was
  // given (checked for type and range), else the default.
  template <class T>
  T declare(const std::string& name, const T& default_value, const std::string& description = "",
            std::optional<ParameterRange> range = std::nullopt);

  // A declared parameter's value; throws ParameterError if `name` was never declared (an override alone is not enough).
  template <class T>
  T get(const std::string& name) const;

  // Whether `name` was declared; list(): every declared parameter, sorted by name.
  bool has(const std::string& name) const;
  std::vector<ParameterDescriptor> list() const;
  // Overrides that no declaration consumed (typos in a launch file).
  std::vector<std::string> undeclaredOverrides() const;
  // Every override given, consumed or not.
  const ParameterOverrides& overrides() const { return overrides_; }

 private:
  ParameterOverrides overrides_;
  mutable std::mutex mutex_;
  std::map<std::string, ParameterDescriptor> declared_;
};

// "bool", "integer" (int, long), "double", "string", "double_array", "string_array": ParameterDescriptor::type.
template <class T>
const char* parameterTypeName();

// Converts one YAML value, throwing ParameterError that names the parameter and its source.
template <class T>
T convertParameter(const std::string& name, const ParameterSource& src);

template <class T>
T Parameters::declare(const std::string& name, const T& default_value, const std::string& description,
                      std::optional<ParameterRange> range) {
  T value = default_value;
  std::string where = "default";
  auto it = overrides_.find(name);
  if (it != overrides_.end()) {
    value = convertParameter<T>(name, it->second);
    where = it->second.where();
  }
  if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
    if (range && (static_cast<double>(value) < range->min || static_cast<double>(value) > range->max)) {
      throw ParameterError("parameter '" + name + "' (" + where + "): value " + std::to_string(value) +
                           " is outside its range [" + std::to_string(range->min) + ", " + std::to_string(range->max) +
                           "]");
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (declared_.count(name)) throw ParameterError("parameter '" + name + "' is declared twice");
  ParameterDescriptor d{name, parameterTypeName<T>(), description, range, YAML::Node(value)};
  declared_[name] = d;
  return value;
}

template <class T>
T Parameters::get(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = declared_.find(name);
  if (it == declared_.end()) throw ParameterError("parameter '" + name + "' is not declared");
  return it->second.value.as<T>();
}

// Reads the `parameters:` mapping of one node from a launch YAML node,
// keeping file and line. Nested mappings become dotted names ("ukf.alpha").
// String values (and strings in lists) have `$(env NAME)` and
// `$(env NAME DEFAULT)` replaced, as ROS 2 launch files do: the variable's
// value, or DEFAULT when it is unset or empty; unset without a default throws
// ParameterError naming the parameter, file and line.
ParameterOverrides parameterOverridesFromYaml(const YAML::Node& mapping, const std::string& file);

// The `$(env NAME [DEFAULT])` substitution of parameterOverridesFromYaml on
// one string; `where` prefixes the error message.
std::string substituteEnvironment(const std::string& text, const std::string& where);

}  // namespace ironflight::framework
