// Typed, declared node parameters with defaults and ranges, as rclcpp's
// declare_parameter. Values come from launch YAML (ParameterOverrides keep the
// file and line of each value), so a bad value is an error that names the
// parameter, the file and the line.
#pragma once

#include <yaml-cpp/yaml.h>

#include <functional>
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
  bool read_only = false;  // set() refuses it; only a launch override or the default gives its value
};

// The outcome of Parameters::set (rcl_interfaces/msg/SetParametersResult): refused with a reason, or successful.
struct ParameterSetResult {
  bool successful = true;
  std::string reason;  // why it was refused; empty when successful
};

// One value to set, as the set services receive it: name, ParameterDescriptor::type name, value.
struct ParameterAssignment {
  std::string name;
  std::string type;
  YAML::Node value;
};

// "bool", "integer" (int, long), "double", "string", "double_array", "string_array": ParameterDescriptor::type.
template <class T>
const char* parameterTypeName();

class Parameters {
 public:
  // Without overrides every declare() returns its default; overrides come from launch YAML or NodeOptions.
  Parameters() = default;
  explicit Parameters(ParameterOverrides overrides) : overrides_(std::move(overrides)) {}

  // Declares a parameter and returns its value: the override when one was
  // given (checked for type and range), else the default. Declaring it again
  // (a second configure) returns its current value: the one last set(), else
  // the override, else the default; description, range and read_only stay
  // those of the first declaration. Throws ParameterError naming the
  // parameter when it was declared with another type.
  template <class T>
  T declare(const std::string& name, const T& default_value, const std::string& description = "",
            std::optional<ParameterRange> range = std::nullopt, bool read_only = false);

  // Whether `value` (of `type`, a ParameterDescriptor::type name) may be set on `name`: declared, of the declared
  // type, inside its range (every element of a double_array), not read-only. The reasons are rclcpp's.
  ParameterSetResult check(const std::string& name, const std::string& type, const YAML::Node& value) const;
  // check(), then stores the value (a copy): what get() and the next declare() return. Thread-safe.
  ParameterSetResult set(const std::string& name, const std::string& type, const YAML::Node& value);
  template <class T>
  ParameterSetResult set(const std::string& name, const T& value) {
    return set(name, parameterTypeName<T>(), YAML::Node(value));
  }
  // A declared parameter's descriptor and current value; std::nullopt when `name` was never declared.
  std::optional<ParameterDescriptor> describe(const std::string& name) const;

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
  // Called after each first declaration, outside the lock (the Node publishes it on /parameter_events, as rclcpp's
  // declare_parameter does). Set before the first declare().
  void onDeclared(std::function<void(const ParameterDescriptor&)> callback) { on_declared_ = std::move(callback); }

 private:
  ParameterOverrides overrides_;
  std::function<void(const ParameterDescriptor&)> on_declared_;
  mutable std::mutex mutex_;
  std::map<std::string, ParameterDescriptor> declared_;
};

// Converts one YAML value, throwing ParameterError that names the parameter and its source.
template <class T>
T convertParameter(const std::string& name, const ParameterSource& src);

template <class T>
T Parameters::declare(const std::string& name, const T& default_value, const std::string& description,
                      std::optional<ParameterRange> range, bool read_only) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto known = declared_.find(name);
    if (known != declared_.end()) {
      if (known->second.type != parameterTypeName<T>())
        throw ParameterError("parameter '" + name + "' is declared as " + known->second.type + " and again as " +
                             parameterTypeName<T>());
      return known->second.value.as<T>();
    }
  }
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
  ParameterDescriptor declared;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // Two threads declaring the same name at once: the first one's value stands.
    if (declared_.count(name)) return declared_[name].value.template as<T>();
    declared_[name] =
        ParameterDescriptor{name, parameterTypeName<T>(), description, range, YAML::Node(value), read_only};
    declared = declared_[name];
  }
  if (on_declared_) on_declared_(declared);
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
