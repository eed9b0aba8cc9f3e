// The whole flight stack in closed loop on the Simbody plant, from the launch
// config an operator would use (launch_configs/takeoff_hover_short.yaml):
// plant + base pose and thrust estimators + jet control + safety supervisor +
// flight controller, lockstep on simulated time, one process. The test
// activates the graph, lets the jets light and the controller fly the
// take-off (alpha ramp), climb, hover, descent and landing, and checks the
// flight against the ground truth: lift-off, tracking, no safety action.
#include <gtest/gtest.h>

#include <geometry_msgs/msg/PoseStampedPubSubTypes.h>
#include <ironflight_msgs/msg/ControllerStatusPubSubTypes.h>
#include <ironflight_msgs/msg/FlightReferencePubSubTypes.h>
#include <ironflight_msgs/msg/SafetyStatusPubSubTypes.h>
#include <ironflight_msgs/msg/ThrustEstimatePubSubTypes.h>

#include <cmath>
#include <iostream>
#include <mutex>

#include "ironflight/base_estimator_node/base_estimator_node.hpp"
#include "ironflight/flight_controller_node/flight_controller_node.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/launch_config.hpp"
#include "ironflight/framework/msg_conversions.hpp"
#include "ironflight/jet_control_node/jet_control_node.hpp"
#include "ironflight/plant_node/plant_node.hpp"
#include "ironflight/safety_supervisor/safety_supervisor_node.hpp"
#include "ironflight/testing/dds_test_support.hpp"
#include "ironflight/thrust_estimator_node/thrust_estimator_node.hpp"

using namespace ironflight::framework;
namespace msg = ironflight_msgs::msg;

namespace {

std::string sourceDir() {
  const char* d = std::getenv("IRONFLIGHT_SOURCE_DIR");
  return d ? d : ".";
}

struct Sample {
  double t;
  Eigen::Vector3d v;
};

// Observes the flight (not a lockstep participant: it only listens).
struct Observer {
  explicit Observer(Context& ctx) : node(ctx, "closed_loop_observer") {
    const auto q = QosProfile{}.reliable().keepLast(1000);
    com_sub = node.createSubscription<geometry_msgs::msg::PoseStampedPubSubType>(
        "/ground_truth/com", q, [this](const geometry_msgs::msg::PoseStamped& m) {
          std::lock_guard<std::mutex> lock(mutex);
          com.push_back({toSeconds(m.header().stamp()), toEigen(m.pose().position())});
        });
    ref_sub = node.createSubscription<msg::FlightReferencePubSubType>(
        "/flight/reference", q, [this](const msg::FlightReference& m) {
          std::lock_guard<std::mutex> lock(mutex);
          reference.push_back({toSeconds(m.header().stamp()), toEigen(m.com_position())});
          phase = m.phase();
          if (m.phase() == msg::FlightReference_Constants::PHASE_TAKEOFF && takeoff_start < 0)
            takeoff_start = toSeconds(m.header().stamp());
        });
    safety_sub = node.createSubscription<msg::SafetyStatusPubSubType>(
        "/safety/status", q, [this](const msg::SafetyStatus& m) {
          std::lock_guard<std::mutex> lock(mutex);
          if (m.action() != msg::SafetyStatus_Constants::ACTION_NONE && first_action.empty())
            first_action = m.message() + " (action " + std::to_string(m.action()) + ") at t=" +
                           std::to_string(toSeconds(m.header().stamp()));
        });
    thrust_sub = node.createSubscription<msg::ThrustEstimatePubSubType>(
        "/ground_truth/thrust", q, [this](const msg::ThrustEstimate& m) {
          const double t = toSeconds(m.header().stamp());
          if (t < next_print) return;
          next_print = t + 2.0;
          std::cout << "[observer] t=" << t << " true thrust " << m.thrust()[0] << " " << m.thrust()[1] << " "
                    << m.thrust()[2] << " " << m.thrust()[3] << std::endl;
        });
    status_sub = node.createSubscription<msg::ControllerStatusPubSubType>(
        "/controller/status", q, [this](const msg::ControllerStatus& m) {
          std::lock_guard<std::mutex> lock(mutex);
          if (m.status() == msg::ControllerStatus_Constants::STATUS_FAILED) ++failed_cycles;
        });
  }
  Node node;
  std::mutex mutex;
  std::vector<Sample> com, reference;
  std::uint8_t phase = 0;
  double takeoff_start = -1.0;
  std::string first_action;
  int failed_cycles = 0;
  double next_print = 0.0;
  std::shared_ptr<SubscriptionBase> com_sub, ref_sub, safety_sub, status_sub, thrust_sub;
};

// Ground-truth CoM at time t (the last sample at or before t).
Eigen::Vector3d at(const std::vector<Sample>& s, double t) {
  Eigen::Vector3d v = s.empty() ? Eigen::Vector3d::Zero() : s.front().v;
  for (const auto& x : s) {
    if (x.t > t) break;
    v = x.v;
  }
  return v;
}

}  // namespace

TEST(ClosedLoop, TakeoffClimbHoverAndLandOnTheSimbodyPlant) {
  ironflight::plant_node::registerComponents();
  ironflight::base_estimator_node::registerComponents();
  ironflight::thrust_estimator_node::registerComponents();
  ironflight::jet_control_node::registerComponents();
  ironflight::safety_supervisor::registerComponents();
  ironflight::flight_controller_node::registerComponents();
  const LaunchConfig config = loadLaunchConfig(sourceDir() + "/launch_configs/takeoff_hover_short.yaml");

  Context ctx(ironflight::testing::isolatedOptions("closed_loop"));
  std::vector<std::unique_ptr<LifecycleNode>> nodes;
  for (const auto& cc : config.components) {
    NodeOptions o;
    o.name_space = cc.name_space;
    o.remappings = cc.remappings;
    o.parameter_overrides = cc.parameters;
    nodes.push_back(ComponentRegistry::instance().create(cc.type, ctx, cc.node_name, o));
  }
  Observer observer(ctx);
  Executor exec(2);
  for (auto& n : nodes) exec.add(*n);
  exec.add(observer.node);
  ironflight::testing::SpinThread spin(exec);
  // The launch config's own sequence: configure all, then activate in order.
  for (const auto& step : config.sequence) {
    for (const auto& name : step.components) {
      for (size_t i = 0; i < config.components.size(); ++i) {
        if (config.components[i].name != name) continue;
        const auto out = nodes[i]->trigger(step.transition);
        ASSERT_EQ(out.result, CallbackResult::Success) << step.transition << " " << name << ": " << nodes[i]->lastError();
      }
    }
  }
  // Fly until the reference says landed (simulated ~6 s spool-up + 28 s mission).
  const bool landed = ironflight::testing::eventually(
      [&] {
        std::lock_guard<std::mutex> lock(observer.mutex);
        return observer.phase == msg::FlightReference_Constants::PHASE_LANDED || !observer.first_action.empty();
      },
      std::chrono::seconds(240));
  for (auto it = nodes.rbegin(); it != nodes.rend(); ++it) (*it)->deactivate();

  std::lock_guard<std::mutex> lock(observer.mutex);
  EXPECT_TRUE(observer.first_action.empty()) << "the supervisor acted: " << observer.first_action;
  ASSERT_TRUE(landed) << "mission did not finish in time";
  ASSERT_FALSE(observer.com.empty());
  ASSERT_GT(observer.takeoff_start, 0.0);
  const double t0 = observer.takeoff_start;
  const Eigen::Vector3d c0 = at(observer.com, t0);
  // Launch config: takeoff 10 s, climb 0.5 m in 5 s, hover 3 s, descent 5 s, landing 10 s.
  const double hover_mid = t0 + 10.0 + 5.0 + 1.5;
  const Eigen::Vector3d c_hover = at(observer.com, hover_mid);
  std::cout << "CoM at take-off start " << c0.transpose() << ", mid-hover " << c_hover.transpose() << std::endl;
  EXPECT_GT(c_hover.z() - c0.z(), 0.4) << "did not climb";
  EXPECT_LT(c_hover.z() - c0.z(), 0.6);
  // Tracking against the reference over the climb and hover (ground truth).
  double max_error = 0.0;
  for (const auto& r : observer.reference) {
    if (r.t < t0 + 10.0 || r.t > t0 + 18.0) continue;
    max_error = std::max(max_error, (at(observer.com, r.t) - r.v).norm());
  }
  std::cout << "max CoM error in climb + hover: " << max_error << " m" << std::endl;
  EXPECT_LT(max_error, 0.15);
  EXPECT_EQ(observer.failed_cycles, 0);
  // Landed: back near the initial height at the end.
  EXPECT_LT(std::abs(observer.com.back().v.z() - c0.z()), 0.05);
}
