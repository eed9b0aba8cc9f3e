#include "ironflight/framework/parameters.hpp"

#include <cmath>
#include <cstdlib>

namespace ironflight::framework {

std::string ParameterSource::where() const {
  return file.empty() ? std::string("override") : file + ":" + std::to_string(line);
}

template <>
const char* parameterTypeName<bool>() {
  return "bool";
}
template <>
const char* parameterTypeName<int>() {
  return "integer";
}
template <>
const char* parameterTypeName<long>() {
  return "integer";
}
template <>
const char* parameterTypeName<double>() {
  return "double";
}
template <>
const char* parameterTypeName<std::string>() {
  return "string";
}
template <>
const char* parameterTypeName<std::vector<double>>() {
  return "double_array";
}
template <>
const char* parameterTypeName<std::vector<std::string>>() {
  return "string_array";
}

namespace {
[[noreturn]] void typeError(const std::string& name, const ParameterSource& src, const char* expected) {
  std::string shown;
  try {
    shown = src.value.IsScalar() ? "'" + src.value.Scalar() + "'" : std::string("a non-scalar value");
  } catch (...) {
    shown = "an unreadable value";
  }
  throw ParameterError("parameter '" + name + "' (" + src.where() + "): expected " + expected + ", got " + shown);
}

template <class T>
T scalarAs(const std::string& name, const ParameterSource& src, const char* expected) {
  if (!src.value.IsScalar()) typeError(name, src, expected);
  try {
    return src.value.as<T>();
  } catch (const YAML::Exception&) {
    typeError(name, src, expected);
  }
}
}  // namespace

template <>
bool convertParameter<bool>(const std::string& n, const ParameterSource& s) {
  return scalarAs<bool>(n, s, "a bool (true/false)");
}
template <>
long convertParameter<long>(const std::string& n, const ParameterSource& s) {
  return scalarAs<long>(n, s, "an integer");
}
template <>
int convertParameter<int>(const std::string& n, const ParameterSource& s) {
  return scalarAs<int>(n, s, "an integer");
}
template <>
double convertParameter<double>(const std::string& n, const ParameterSource& s) {
  const double v = scalarAs<double>(n, s, "a number");
  if (!std::isfinite(v)) typeError(n, s, "a finite number");
  return v;
}
template <>
std::string convertParameter<std::string>(const std::string& n, const ParameterSource& s) {
  return scalarAs<std::string>(n, s, "a string");
}
template <>
std::vector<double> convertParameter<std::vector<double>>(const std::string& n, const ParameterSource& s) {
  if (!s.value.IsSequence()) typeError(n, s, "a list of numbers");
  std::vector<double> out;
  for (const auto& e : s.value) {
    ParameterSource one{e, s.file, static_cast<int>(e.Mark().line + 1)};
    out.push_back(convertParameter<double>(n, one));
  }
  return out;
}
template <>
std::vector<std::string> convertParameter<std::vector<std::string>>(const std::string& n, const ParameterSource& s) {
  if (!s.value.IsSequence()) typeError(n, s, "a list of strings");
  std::vector<std::string> out;
  for (const auto& e : s.value) {
    ParameterSource one{e, s.file, static_cast<int>(e.Mark().line + 1)};
    out.push_back(convertParameter<std::string>(n, one));
  }
  return out;
}

bool Parameters::has(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return declared_.count(name) > 0;
}

std::vector<ParameterDescriptor> Parameters::list() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<ParameterDescriptor> out;
  for (const auto& [k, d] : declared_) out.push_back(d);
  return out;
}

namespace {
std::string rangeReason(const std::string& name, const std::string& type) {
  return "Parameter {" + name + "} doesn't comply with " + (type == "integer" ? "integer" : "floating point") +
         " range.";
}
bool inRange(const ParameterRange& r, double v) { return v >= r.min && v <= r.max; }
}  // namespace

ParameterSetResult Parameters::check(const std::string& name, const std::string& type, const YAML::Node& value) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = declared_.find(name);
  if (it == declared_.end()) return {false, "parameter '" + name + "' cannot be set because it was not declared"};
  const ParameterDescriptor& d = it->second;
  if (d.type != type) {
    return {false, "Wrong parameter type, parameter {" + name + "} is of type {" + d.type + "}, setting it to {" +
                       type + "} is not allowed."};
  }
  if (d.read_only) return {false, "parameter '" + name + "' cannot be set because it is read-only"};
  ParameterSource src{value, "", 0};
  try {
    if (type == "bool") {
      convertParameter<bool>(name, src);
    } else if (type == "integer") {
      const long v = convertParameter<long>(name, src);
      if (d.range && !inRange(*d.range, static_cast<double>(v))) return {false, rangeReason(name, type)};
    } else if (type == "double") {
      const double v = convertParameter<double>(name, src);
      if (d.range && !inRange(*d.range, v)) return {false, rangeReason(name, type)};
    } else if (type == "string") {
      convertParameter<std::string>(name, src);
    } else if (type == "double_array") {
      for (double v : convertParameter<std::vector<double>>(name, src))
        if (d.range && !inRange(*d.range, v)) return {false, rangeReason(name, type)};
    } else if (type == "string_array") {
      convertParameter<std::vector<std::string>>(name, src);
    }
  } catch (const ParameterError& e) {
    return {false, e.what()};
  }
  return {};
}

ParameterSetResult Parameters::set(const std::string& name, const std::string& type, const YAML::Node& value) {
  ParameterSetResult result = check(name, type, value);
  if (!result.successful) return result;
  std::lock_guard<std::mutex> lock(mutex_);
  declared_[name].value = YAML::Clone(value);
  return result;
}

std::optional<ParameterDescriptor> Parameters::describe(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = declared_.find(name);
  if (it == declared_.end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> Parameters::undeclaredOverrides() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> out;
  for (const auto& [k, v] : overrides_) {
    if (!declared_.count(k) && k != "use_sim_time") out.push_back(k + " (" + v.where() + ")");
  }
  return out;
}

std::string substituteEnvironment(const std::string& text, const std::string& where) {
  static const std::string open = "$(env ";
  std::string out;
  std::size_t pos = 0;
  for (std::size_t start; (start = text.find(open, pos)) != std::string::npos;) {
    const std::size_t close = text.find(')', start);
    if (close == std::string::npos) throw ParameterError(where + ": unterminated '$(env ...)' in '" + text + "'");
    const std::string body = text.substr(start + open.size(), close - start - open.size());
    const std::size_t space = body.find(' ');
    const std::string name = body.substr(0, space);
    if (name.empty()) throw ParameterError(where + ": '$(env ...)' without a variable name in '" + text + "'");
    out += text.substr(pos, start - pos);
    const char* value = std::getenv(name.c_str());
    if (value && *value) {
      out += value;
    } else if (space != std::string::npos) {
      out += body.substr(space + 1);
    } else {
      throw ParameterError(where + ": environment variable " + name + " is not set (and '$(env " + name +
                           ")' has no default)");
    }
    pos = close + 1;
  }
  return out + text.substr(pos);
}

namespace {
// A scalar (or a list's scalars) with $(env ...) in it, substituted.
YAML::Node substituted(const YAML::Node& n, const std::string& where) {
  if (n.IsScalar() && n.Scalar().find("$(env ") != std::string::npos)
    return YAML::Node(substituteEnvironment(n.Scalar(), where));
  if (!n.IsSequence()) return n;
  bool any = false;
  for (const auto& e : n) any = any || (e.IsScalar() && e.Scalar().find("$(env ") != std::string::npos);
  if (!any) return n;
  YAML::Node copy(YAML::NodeType::Sequence);
  for (const auto& e : n) copy.push_back(substituted(e, where));
  return copy;
}

void flatten(const YAML::Node& m, const std::string& prefix, const std::string& file, ParameterOverrides* out) {
  for (const auto& kv : m) {
    const std::string key = prefix + kv.first.as<std::string>();
    if (kv.second.IsMap()) {
      flatten(kv.second, key + ".", file, out);
    } else {
      const int line = static_cast<int>(kv.second.Mark().line + 1);
      const std::string where = "parameter '" + key + "' (" + file + ":" + std::to_string(line) + ")";
      (*out)[key] = {substituted(kv.second, where), file, line};
    }
  }
}
}  // namespace

ParameterOverrides parameterOverridesFromYaml(const YAML::Node& mapping, const std::string& file) {
  ParameterOverrides out;
  if (!mapping) return out;
  if (!mapping.IsMap())
    throw ParameterError(file + ":" + std::to_string(mapping.Mark().line + 1) + ": 'parameters' must be a mapping");
  flatten(mapping, "", file, &out);
  return out;
}

}  // namespace ironflight::framework
