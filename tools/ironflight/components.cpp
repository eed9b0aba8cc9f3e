#include "components.hpp"

#include "ironflight/demo/demo_components.hpp"
#include "ironflight/jet_control_node/jet_control_node.hpp"

namespace ironflight::cli {

void registerAllComponents() {
  static bool done = false;
  if (done) return;
  done = true;
  demo::registerComponents();
  jet_control_node::registerComponents();
}

}  // namespace ironflight::cli
