#include "ironflight/framework/component_registry.hpp"

#include <stdexcept>

namespace ironflight::framework {

ComponentRegistry& ComponentRegistry::instance() {
  static ComponentRegistry registry;
  return registry;
}

void ComponentRegistry::add(const std::string& type, const std::string& description, ComponentFactory factory) {
  factories_[type] = {description, std::move(factory)};
}

bool ComponentRegistry::has(const std::string& type) const { return factories_.count(type) > 0; }

std::unique_ptr<LifecycleNode> ComponentRegistry::create(const std::string& type, Context& ctx,
                                                         const std::string& node_name,
                                                         const NodeOptions& options) const {
  auto it = factories_.find(type);
  if (it == factories_.end()) {
    std::string known;
    for (const auto& [k, v] : factories_) known += (known.empty() ? "" : ", ") + k;
    throw std::invalid_argument("unknown component type '" + type + "' (known: " + known + ")");
  }
  return it->second.second(ctx, node_name, options);
}

std::vector<std::pair<std::string, std::string>> ComponentRegistry::types() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [k, v] : factories_) out.emplace_back(k, v.first);
  return out;
}

}  // namespace ironflight::framework
