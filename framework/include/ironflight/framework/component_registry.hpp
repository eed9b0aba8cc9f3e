// Component types a launch config can name ("demo/Talker",
// "ironflight/BasePoseEstimator", ...), as rclcpp_components' registry.
// Each component library exposes a register function; programs that launch
// components call them explicitly (no static-initialisation tricks, which
// static libraries would silently drop).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "ironflight/framework/lifecycle_node.hpp"

namespace ironflight::framework {

using ComponentFactory =
    std::function<std::unique_ptr<LifecycleNode>(Context&, const std::string& node_name, const NodeOptions&)>;

class ComponentRegistry {
 public:
  // The process-wide registry (not thread-safe: register everything before launching).
  static ComponentRegistry& instance();
  // Registers (or replaces) a factory under `type`; the description is shown by `ironflight launch --list-components`.
  void add(const std::string& type, const std::string& description, ComponentFactory factory);
  // Registers a LifecycleNode subclass constructible as T(Context&, name, NodeOptions).
  template <class T>
  void add(const std::string& type, const std::string& description) {
    add(type, description,
        [](Context& ctx, const std::string& name, const NodeOptions& o) -> std::unique_ptr<LifecycleNode> {
          return std::make_unique<T>(ctx, name, o);
        });
  }
  // Whether `type` is registered; types() lists (type, description) pairs sorted by type.
  bool has(const std::string& type) const;
  // Throws std::invalid_argument listing the known types when `type` is unknown.
  std::unique_ptr<LifecycleNode> create(const std::string& type, Context& ctx, const std::string& node_name,
                                        const NodeOptions& options) const;
  std::vector<std::pair<std::string, std::string>> types() const;  // type, description

 private:
  std::map<std::string, std::pair<std::string, ComponentFactory>> factories_;
};

}  // namespace ironflight::framework
