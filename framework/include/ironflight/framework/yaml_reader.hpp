// Reads a YAML schema with errors that name the file and line
// ("x.yaml:12: 'timeout' must be a number"); `Error` is the exception thrown
// (constructible from the message). Shared by the launch config and the
// mission schema so both report errors the same way.
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <vector>

namespace ironflight::framework {

template <class Error>
struct YamlReader {
  std::string file;

  // Throws Error("file:line: msg"), the line (1-based) being n's.
  [[noreturn]] void fail(const YAML::Node& n, const std::string& msg) const {
    throw Error(file + ":" + std::to_string(n.Mark().line + 1) + ": " + msg);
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
  // parent[key] as a number, or `fallback` when absent; fails on anything else.
  double num(const YAML::Node& parent, const std::string& key, double fallback) const {
    const YAML::Node n = parent[key];
    if (!n) return fallback;
    try {
      return n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, "'" + key + "' must be a number");
    }
  }
  // parent[key] as a YAML boolean (true/false, yes/no, on/off), or `fallback` when absent.
  bool boolean(const YAML::Node& parent, const std::string& key, bool fallback) const {
    const YAML::Node n = parent[key];
    if (!n) return fallback;
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(n, "'" + key + "' must be true or false");
    }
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

}  // namespace ironflight::framework
