// Reads a YAML configuration file with errors that name the file and line
// ("x.yaml:12: 'timeout' must be a number"). The one reader of the project:
// launch configs, missions and every block's parameter file report errors
// the same way. `Error` is the exception thrown (constructible from the
// message); plain C++ over yaml-cpp, so the math libraries can use it.
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace ironflight::config {

template <class Error = std::runtime_error>
struct YamlReader {
  std::string file;

  // The parsed file; an unreadable file or a syntax error becomes an Error
  // naming the file (and the line).
  YAML::Node load() const {
    try {
      return YAML::LoadFile(file);
    } catch (const YAML::BadFile&) {
      throw Error(file + ": cannot be read");
    } catch (const YAML::Exception& e) {
      throw Error(file + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
    }
  }
  // Throws "file:line: msg", the line being the node's.
  [[noreturn]] void fail(const YAML::Node& n, const std::string& msg) const {
    if (n.IsDefined() && n.Mark().line >= 0) throw Error(file + ":" + std::to_string(n.Mark().line + 1) + ": " + msg);
    throw Error(file + ": " + msg);
  }
  // Every key of `map` is one of `keys`; `what` names the mapping in the error.
  void allowOnly(const YAML::Node& map, const std::string& what, const std::set<std::string>& keys) const {
    if (!map.IsMap()) fail(map, what + " must be a mapping");
    for (const auto& kv : map) {
      const std::string k = kv.first.as<std::string>();
      if (!keys.count(k)) {
        std::string allowed;
        for (const auto& a : keys) allowed += (allowed.empty() ? "" : ", ") + a;
        fail(kv.first, "unknown key '" + k + "' in " + what + " (allowed: " + allowed + ")");
      }
    }
  }
  // `n` as T; `key` names it and `expected` names T in the error ("a number").
  template <class T>
  T as(const YAML::Node& n, const std::string& key, const char* expected) const {
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      fail(n, "'" + key + "' must be " + expected);
    }
  }
  // `n` as a number (`key` names it in the error).
  double number(const YAML::Node& n, const std::string& key) const { return as<double>(n, key, "a number"); }
  // parent[key], which must be there (`what` names `parent` in the error).
  YAML::Node need(const YAML::Node& parent, const std::string& key, const std::string& what) const {
    const YAML::Node n = parent[key];
    if (!n) fail(parent, what + " needs '" + key + "'");
    return n;
  }
  // parent[key] into `out` when present and not null; `field` names it in the
  // error (the dotted path, e.g. "rules.tether.threshold"). True when read.
  template <class T>
  bool read(const YAML::Node& parent, const std::string& key, const std::string& field, T& out,
            const char* expected) const {
    const YAML::Node n = parent[key];
    if (!n || n.IsNull()) return false;
    out = as<T>(n, field, expected);
    return true;
  }
  // A list of exactly `size` numbers (`field` names it in the error).
  std::vector<double> numbers(const YAML::Node& n, const std::string& field, std::size_t size) const {
    if (!n.IsSequence() || n.size() != size)
      fail(n, "'" + field + "' must be a list of " + std::to_string(size) + " numbers");
    std::vector<double> out;
    for (std::size_t i = 0; i < size; ++i) out.push_back(number(n[i], field + "[" + std::to_string(i) + "]"));
    return out;
  }
  // A scalar node as a string (`key` names it in the error).
  std::string scalar(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, "'" + key + "' must be a string");
    return n.as<std::string>();
  }
  // parent[key] as a string; `fallback` when absent unless `required`.
  std::string str(const YAML::Node& parent, const std::string& key, const std::string& what, bool required,
                  const std::string& fallback = "") const {
    const YAML::Node n = parent[key];
    if (!n) {
      if (required) fail(parent, what + " needs '" + key + "'");
      return fallback;
    }
    return scalar(n, key);
  }
  // parent[key] as a number; `fallback` when absent.
  double num(const YAML::Node& parent, const std::string& key, double fallback) const {
    const YAML::Node n = parent[key];
    return n ? number(n, key) : fallback;
  }
  // parent[key] as a boolean; `fallback` when absent.
  bool boolean(const YAML::Node& parent, const std::string& key, bool fallback) const {
    const YAML::Node n = parent[key];
    return n ? as<bool>(n, key, "true or false") : fallback;
  }
  // parent[key] as a list of strings; empty when absent.
  std::vector<std::string> list(const YAML::Node& parent, const std::string& key) const {
    const YAML::Node n = parent[key];
    std::vector<std::string> out;
    if (!n) return out;
    if (!n.IsSequence()) fail(n, "'" + key + "' must be a list");
    for (const auto& e : n) {
      if (!e.IsScalar()) fail(e, "items of '" + key + "' must be strings");
      out.push_back(e.as<std::string>());
    }
    return out;
  }
};

}  // namespace ironflight::config
