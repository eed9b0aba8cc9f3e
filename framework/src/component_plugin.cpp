#include "ironflight/framework/component_plugin.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "ironflight/framework/data_path.hpp"

namespace ironflight::framework {

namespace {

struct PendingComponent {
  std::string type;
  std::string description;
  ComponentFactory factory;
};

// The queue of the plugin being loaded by this thread (its static initialisers run inside dlopen, on this thread).
thread_local std::vector<PendingComponent>* t_loading = nullptr;

std::mutex g_mutex;
std::map<std::string, std::vector<std::string>> g_loaded;  // canonical path -> its types
std::map<std::string, std::string> g_type_origin;          // plugin type -> canonical path of its plugin

bool isPathEntry(const std::string& e) {
  return e.find('/') != std::string::npos || (e.size() > 3 && e.compare(e.size() - 3, 3, ".so") == 0) ||
         e.find(".so.") != std::string::npos;
}

}  // namespace

namespace detail {
bool queuePluginComponent(const char* type, const char* description, ComponentFactory factory) {
  if (t_loading) {
    t_loading->push_back({type, description, std::move(factory)});
  } else {
    // Not inside loadComponentPlugin (the library was linked, not loaded): register at once.
    ComponentRegistry::instance().add(type, description, std::move(factory));
  }
  return true;
}
}  // namespace detail

std::string resolvePluginPath(const std::string& entry, const std::string& base_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (entry.empty()) throw PluginError("empty plugin name");
  if (isPathEntry(entry)) {
    const fs::path p = fs::path(entry).is_absolute() || base_dir.empty() ? fs::path(entry) : fs::path(base_dir) / entry;
    if (!fs::is_regular_file(p, ec)) throw PluginError("no such file '" + p.string() + "'");
    return p.string();
  }
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("IRONFLIGHT_PLUGIN_PATH")) {
    std::stringstream ss(env);
    for (std::string d; std::getline(ss, d, ':');)
      if (!d.empty()) dirs.push_back(d);
  }
  if (const std::string lib = frameworkLibraryDir(); !lib.empty()) dirs.push_back(lib);
  const std::string file = "lib" + entry + ".so";
  std::string tried;
  for (const auto& d : dirs) {
    const fs::path p = fs::path(d) / file;
    if (fs::is_regular_file(p, ec)) return p.string();
    tried += (tried.empty() ? "" : ", ") + d;
  }
  throw PluginError("no " + file + " in $IRONFLIGHT_PLUGIN_PATH nor the install's lib folder (tried: " +
                    (tried.empty() ? "nothing" : tried) + ")");
}

std::vector<std::string> loadComponentPlugin(const std::string& path) {
  namespace fs = std::filesystem;
  std::lock_guard<std::mutex> lock(g_mutex);
  std::error_code ec;
  const fs::path canonical = fs::canonical(path, ec);
  if (ec) throw PluginError("plugin '" + path + "': " + ec.message());
  const std::string file = canonical.string();
  if (const auto it = g_loaded.find(file); it != g_loaded.end()) return it->second;

  std::vector<PendingComponent> pending;
  t_loading = &pending;
  // RTLD_NOW: a missing symbol is reported here, with the file, rather than when a component first calls it.
  void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  t_loading = nullptr;
  if (!handle) {
    const char* err = dlerror();
    throw PluginError("plugin '" + path + "' cannot be loaded: " + (err ? err : "unknown dlopen error"));
  }
  auto fail = [&](const std::string& what) {
    pending.clear();  // the factories point into the library
    dlclose(handle);
    throw PluginError("plugin '" + path + "' " + what);
  };
  if (pending.empty())
    fail("registers no component type (a plugin has one IRONFLIGHT_REGISTER_COMPONENT line per type)");
  auto& registry = ComponentRegistry::instance();
  std::set<std::string> own;
  for (const auto& c : pending) {
    if (!own.insert(c.type).second) fail("registers component type '" + c.type + "' twice");
    if (registry.has(c.type)) {
      const auto origin = g_type_origin.find(c.type);
      fail("registers component type '" + c.type + "', already registered by " +
           (origin == g_type_origin.end() ? std::string("a built-in component") : "plugin '" + origin->second + "'"));
    }
  }
  // The library stays loaded for the life of the process: its components' code must outlive every node.
  std::vector<std::string> types;
  for (auto& c : pending) {
    types.push_back(c.type);
    g_type_origin[c.type] = file;
    registry.add(c.type, c.description, std::move(c.factory));
  }
  g_loaded[file] = types;
  return types;
}

void loadLaunchPlugins(const LaunchConfig& config) {
  const std::string base_dir = std::filesystem::path(config.file).parent_path().string();
  for (const auto& p : config.plugins) {
    try {
      loadComponentPlugin(resolvePluginPath(p.name, base_dir));
    } catch (const PluginError& e) {
      throw LaunchError(config.file + ":" + std::to_string(p.line) + ": plugin '" + p.name + "': " + e.what());
    }
  }
}

}  // namespace ironflight::framework
