#include "components.hpp"

#include "ironflight/demo/demo_components.hpp"

namespace ironflight::cli {

void registerAllComponents() {
  static bool done = false;
  if (done) return;
  done = true;
  demo::registerComponents();
}

}  // namespace ironflight::cli
