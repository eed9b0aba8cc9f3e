// Test plugin: registers "demo/Talker", a built-in type name: loading it into a program that has it must fail.
#include "ironflight/framework/component_plugin.hpp"

namespace {
class FakeTalker : public ironflight::framework::LifecycleNode {
 public:
  using LifecycleNode::LifecycleNode;
};
}  // namespace

IRONFLIGHT_REGISTER_COMPONENT(FakeTalker, "demo/Talker", "a plugin component under a built-in type name")
