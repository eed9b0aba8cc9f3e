// Test plugin: calls a function no library defines: dlopen (RTLD_NOW) must fail with "undefined symbol".
#include "ironflight/framework/component_plugin.hpp"

void ironflightSymbolNobodyDefines();

namespace {
class Broken : public ironflight::framework::LifecycleNode {
 public:
  Broken(ironflight::framework::Context& c, const std::string& n, const ironflight::framework::NodeOptions& o)
      : LifecycleNode(c, n, o) {
    ironflightSymbolNobodyDefines();
  }
};
}  // namespace

IRONFLIGHT_REGISTER_COMPONENT(Broken, "test_plugin/Broken", "needs a symbol nobody defines")
