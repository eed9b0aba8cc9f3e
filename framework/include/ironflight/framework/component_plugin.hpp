// Out-of-tree component types, as rclcpp_components does with class_loader: a
// shared library (a "plugin") holds LifecycleNode subclasses and one
// IRONFLIGHT_REGISTER_COMPONENT line per type; a launch config names the
// library in `plugins:` and the launcher loads it (dlopen) before it creates
// any component, in every process of the launch. The types then sit in the
// ComponentRegistry beside the built-in ones. docs/writing_a_component.md.
//
//   #include <ironflight/framework/component_plugin.hpp>
//   class AltitudeFilter : public ironflight::framework::LifecycleNode { ... };
//   IRONFLIGHT_REGISTER_COMPONENT(AltitudeFilter, "example/AltitudeFilter", "low-pass altitude estimate")
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/launch_config.hpp"

namespace ironflight::framework {

// A plugin that cannot be found or loaded, registers a type already known, or registers none.
struct PluginError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

namespace detail {
// Called by IRONFLIGHT_REGISTER_COMPONENT while the plugin is being loaded: queues the type for loadComponentPlugin.
bool queuePluginComponent(const char* type, const char* description, ComponentFactory factory);
template <class T>
bool queuePluginComponent(const char* type, const char* description) {
  return queuePluginComponent(
      type, description,
      [](Context& ctx, const std::string& name, const NodeOptions& o) -> std::unique_ptr<LifecycleNode> {
        return std::make_unique<T>(ctx, name, o);
      });
}
}  // namespace detail

// The library a `plugins:` entry names: an entry with a '/' or ending in ".so" is a path (relative ones from
// `base_dir`); a bare name N is libN.so in each folder of $IRONFLIGHT_PLUGIN_PATH (':'-separated), then in
// frameworkLibraryDir(). Throws PluginError listing the folders tried.
std::string resolvePluginPath(const std::string& entry, const std::string& base_dir);

// Loads the plugin at `path` (once per process; loading it again returns the same types) and registers its types
// with ComponentRegistry::instance(). Throws PluginError naming the file: dlerror's text, a type registered twice,
// or no IRONFLIGHT_REGISTER_COMPONENT in it.
std::vector<std::string> loadComponentPlugin(const std::string& path);

// The plugins of a launch config, in order; errors are LaunchError "file:line: plugin 'entry': ...".
void loadLaunchPlugins(const LaunchConfig& config);

}  // namespace ironflight::framework

#define IRONFLIGHT_COMPONENT_CONCAT_INNER(a, b) a##b
#define IRONFLIGHT_COMPONENT_CONCAT(a, b) IRONFLIGHT_COMPONENT_CONCAT_INNER(a, b)
// Registers the LifecycleNode subclass `Class` (constructible as Class(Context&, name, NodeOptions)) under the type
// name `type` when the plugin holding this line is loaded. At namespace scope, once per type, in a plugin only.
#define IRONFLIGHT_REGISTER_COMPONENT(Class, type, description)                                         \
  namespace {                                                                                           \
  [[maybe_unused]] const bool IRONFLIGHT_COMPONENT_CONCAT(ironflight_component_registered_, __LINE__) = \
      ::ironflight::framework::detail::queuePluginComponent<Class>(type, description);                  \
  }
