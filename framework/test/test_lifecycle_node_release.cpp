// LifecycleNode releases what on_configure created (Node::release) when the node leaves its configuration: after
// cleanup, a failed or throwing configure, error processing and shutdown. The probe component creates a timer and a
// subscription in on_configure, holds neither, and does nothing in on_cleanup / on_error.
#include <gtest/gtest.h>

#include <std_msgs/msg/HeaderPubSubTypes.h>

#include <algorithm>
#include <memory>
#include <stdexcept>

#include "ironflight/framework/lifecycle_node.hpp"
#include "ironflight/testing/dds_test_support.hpp"

using namespace ironflight::framework;
using ironflight::testing::isolatedOptions;

namespace {

class Probe : public LifecycleNode {
 public:
  using LifecycleNode::LifecycleNode;
  // How the next on_configure ends after creating its endpoints, and what on_activate returns.
  enum class ConfigureEnd { Success, Failure, Throw };
  ConfigureEnd configure_end = ConfigureEnd::Success;
  CallbackResult activate_result = CallbackResult::Success;
  // The endpoints of the last configure, watched weakly (the node is their only owner).
  std::weak_ptr<Executable> timer, subscription;

 protected:
  CallbackResult on_configure(LifecycleStateId) override {
    timer = createTimer(std::chrono::seconds(1), [] {});
    subscription = createSubscription<std_msgs::msg::HeaderPubSubType>("probe_input", QosProfile{}, [](const auto&) {});
    if (configure_end == ConfigureEnd::Throw) throw std::runtime_error("configure throws");
    return configure_end == ConfigureEnd::Failure ? CallbackResult::Failure : CallbackResult::Success;
  }
  CallbackResult on_activate(LifecycleStateId) override { return activate_result; }
  CallbackResult on_cleanup(LifecycleStateId) override { return CallbackResult::Success; }
  CallbackResult on_error(LifecycleStateId) override { return CallbackResult::Success; }
};

bool holds(Node& node, const std::weak_ptr<Executable>& w) {
  const auto e = w.lock();
  if (!e) return false;
  const auto list = node.executables();
  return std::find(list->begin(), list->end(), e) != list->end();
}

// The probe's endpoints of the last configure are gone: not in executables(), destroyed, and the count is back to
// what the node had before any configure.
void expectReleased(Probe& probe, std::size_t unconfigured_count) {
  EXPECT_FALSE(holds(probe, probe.timer));
  EXPECT_FALSE(holds(probe, probe.subscription));
  EXPECT_TRUE(probe.timer.expired());
  EXPECT_TRUE(probe.subscription.expired());
  EXPECT_EQ(probe.executables()->size(), unconfigured_count);
}

}  // namespace

TEST(LifecycleNodeRelease, CleanupReleasesWhatConfigureCreatedAndTheNextConfigureHasTheOnlyOnes) {
  Context ctx(isolatedOptions("release_cleanup"));
  Probe probe(ctx, "probe");
  const std::size_t unconfigured_count = probe.executables()->size();
  ASSERT_EQ(probe.configure().final_state, LifecycleStateId::Inactive);
  EXPECT_TRUE(holds(probe, probe.timer));
  EXPECT_TRUE(holds(probe, probe.subscription));
  EXPECT_EQ(probe.executables()->size(), unconfigured_count + 2);
  ASSERT_EQ(probe.cleanup().final_state, LifecycleStateId::Unconfigured);
  expectReleased(probe, unconfigured_count);
  ASSERT_EQ(probe.configure().final_state, LifecycleStateId::Inactive);
  EXPECT_TRUE(holds(probe, probe.timer));
  EXPECT_EQ(probe.executables()->size(), unconfigured_count + 2);
  ASSERT_EQ(probe.shutdown().final_state, LifecycleStateId::Finalized);
  expectReleased(probe, unconfigured_count);
}

TEST(LifecycleNodeRelease, ErrorProcessingFromAConfiguredStateReleasesThem) {
  Context ctx(isolatedOptions("release_error"));
  Probe probe(ctx, "probe");
  const std::size_t unconfigured_count = probe.executables()->size();
  ASSERT_EQ(probe.configure().final_state, LifecycleStateId::Inactive);
  probe.activate_result = CallbackResult::Error;  // activating -> errorprocessing -> unconfigured
  ASSERT_EQ(probe.activate().final_state, LifecycleStateId::Unconfigured);
  expectReleased(probe, unconfigured_count);
  probe.activate_result = CallbackResult::Success;
  ASSERT_EQ(probe.configure().final_state, LifecycleStateId::Inactive);
  ASSERT_EQ(probe.activate().final_state, LifecycleStateId::Active);
  EXPECT_EQ(probe.executables()->size(), unconfigured_count + 2);
  ASSERT_EQ(probe.shutdown().final_state, LifecycleStateId::Finalized);
  expectReleased(probe, unconfigured_count);
}

TEST(LifecycleNodeRelease, AFailedOrThrowingConfigureReleasesWhatItCreated) {
  Context ctx(isolatedOptions("release_configure"));
  Probe probe(ctx, "probe");
  const std::size_t unconfigured_count = probe.executables()->size();
  probe.configure_end = Probe::ConfigureEnd::Failure;
  ASSERT_EQ(probe.configure().final_state, LifecycleStateId::Unconfigured);
  expectReleased(probe, unconfigured_count);
  probe.configure_end = Probe::ConfigureEnd::Throw;  // configuring -> errorprocessing -> unconfigured
  ASSERT_EQ(probe.configure().final_state, LifecycleStateId::Unconfigured);
  expectReleased(probe, unconfigured_count);
}
