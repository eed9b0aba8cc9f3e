#include "components.hpp"

#include <cctype>

#include "ironflight/framework/component_registry.hpp"

#include "ironflight/demo/demo_components.hpp"
#include "ironflight/flight_controller_node/flight_controller_node.hpp"
#include "ironflight/plant_node/plant_node.hpp"
#include "ironflight/jet_control_node/jet_control_node.hpp"
#include "ironflight/base_estimator_node/base_estimator_node.hpp"
#include "ironflight/safety_supervisor/safety_supervisor_node.hpp"
#include "ironflight/thrust_estimator_node/thrust_estimator_node.hpp"

namespace ironflight::cli {

void registerAllComponents() {
  static bool done = false;
  if (done) return;
  done = true;
  demo::registerComponents();
  ironflight::plant_node::registerComponents();
  jet_control_node::registerComponents();
  safety_supervisor::registerComponents();
  base_estimator_node::registerComponents();
  thrust_estimator_node::registerComponents();
  flight_controller_node::registerComponents();
}

DeclaredParameters declaredParameters(framework::Context& ctx, const std::string& type) {
  using namespace framework;
  std::string name = "params_";
  for (char c : type) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  auto node = ComponentRegistry::instance().create(type, ctx, name, NodeOptions{});
  node->configure();
  DeclaredParameters out;
  const bool configured = node->currentState().id == LifecycleStateId::Inactive;
  if (!configured) out.error = node->lastError().empty() ? "configure failed" : node->lastError();
  out.parameters = node->parameters().list();
  if (configured) node->cleanup();
  node->shutdown();
  return out;
}

}  // namespace ironflight::cli
