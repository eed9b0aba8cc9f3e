// Test plugin: registers "test_plugin/Ticker" again (the ticker plugin's type): loading both must fail.
#include "ironflight/framework/component_plugin.hpp"

namespace {
class OtherTicker : public ironflight::framework::LifecycleNode {
 public:
  using LifecycleNode::LifecycleNode;
};
}  // namespace

IRONFLIGHT_REGISTER_COMPONENT(OtherTicker, "test_plugin/Ticker", "a second component under the ticker's type name")
