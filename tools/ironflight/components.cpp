#include "components.hpp"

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

}  // namespace ironflight::cli
