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
#include <nav_msgs/msg/OdometryPubSubTypes.h>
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

// Observes the flight (not a lockstep participant: it only listens): ground
// truth, the estimates against it, the reference, safety decisions.
struct Observer {
  explicit Observer(Context& ctx) : node(ctx, "closed_loop_observer") {
    const auto q = QosProfile{}.reliable().keepLast(1000);
    com_sub = node.createSubscription<geometry_msgs::msg::PoseStampedPubSubType>(
        "/ground_truth/com", q, [this](const geometry_msgs::msg::PoseStamped& m) {
          std::lock_guard<std::mutex> lock(mutex);
          const double t = toSeconds(m.header().stamp());
          com.push_back({t, toEigen(m.pose().position())});
          if (t >= next_print) {
            next_print = t + 2.0;
            std::cout << "[observer] t=" << t << " phase " << int(phase) << " CoM " << com.back().v.transpose()
                      << std::endl;
          }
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
    status_sub = node.createSubscription<msg::ControllerStatusPubSubType>(
        "/controller/status", q, [this](const msg::ControllerStatus& m) {
          std::lock_guard<std::mutex> lock(mutex);
          if (m.status() == msg::ControllerStatus_Constants::STATUS_FAILED) ++failed_cycles;
        });
    // Estimates against the truth of the same tick (the plant publishes the
    // truth every tick, before the estimators run on it).
    true_base_sub = node.createSubscription<nav_msgs::msg::OdometryPubSubType>(
        "/ground_truth/base", q, [this](const nav_msgs::msg::Odometry& m) {
          std::lock_guard<std::mutex> lock(mutex);
          base_truth = toEigen(m.pose().pose().position());
        });
    base_sub = node.createSubscription<nav_msgs::msg::OdometryPubSubType>(
        "/estimation/base", q, [this](const nav_msgs::msg::Odometry& m) {
          std::lock_guard<std::mutex> lock(mutex);
          if (takeoff_start < 0) return;  // from the start of the mission on
          max_base_error = std::max(max_base_error, (toEigen(m.pose().pose().position()) - base_truth).norm());
        });
    true_thrust_sub = node.createSubscription<msg::ThrustEstimatePubSubType>(
        "/ground_truth/thrust", q, [this](const msg::ThrustEstimate& m) {
          std::lock_guard<std::mutex> lock(mutex);
          for (int i = 0; i < 4; ++i) thrust_truth[i] = m.thrust()[static_cast<size_t>(i)];
        });
    thrust_sub = node.createSubscription<msg::ThrustEstimatePubSubType>(
        "/estimation/thrust", q, [this](const msg::ThrustEstimate& m) {
          std::lock_guard<std::mutex> lock(mutex);
          if (takeoff_start < 0) return;
          for (int i = 0; i < 4; ++i)
            max_thrust_error = std::max(max_thrust_error, std::abs(m.thrust()[static_cast<size_t>(i)] - thrust_truth[i]));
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
  Eigen::Vector3d base_truth = Eigen::Vector3d::Zero();
  double thrust_truth[4] = {0, 0, 0, 0};
  double max_base_error = 0.0, max_thrust_error = 0.0;
  std::shared_ptr<SubscriptionBase> com_sub, ref_sub, safety_sub, status_sub, true_base_sub, base_sub, true_thrust_sub,
      thrust_sub;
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
  // IRONFLIGHT_CLOSED_LOOP_CONFIG flies a variant (tuning experiments).
  const char* variant = std::getenv("IRONFLIGHT_CLOSED_LOOP_CONFIG");
  const LaunchConfig config =
      loadLaunchConfig(variant ? std::string(variant) : sourceDir() + "/launch_configs/takeoff_hover_short.yaml");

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
  // Mean absolute error per axis over the climb and hover (issue 5's goal:
  // 0.02 m per axis) and the horizontal drift during the alpha ramp (goal
  // 0.05 m; the feet must not slide while they unload).
  Eigen::Vector3d mae = Eigen::Vector3d::Zero();
  int n = 0;
  for (const auto& r : observer.reference) {
    if (r.t < t0 + 10.0 || r.t > t0 + 18.0) continue;
    mae += (at(observer.com, r.t) - r.v).cwiseAbs();
    ++n;
  }
  ASSERT_GT(n, 0);
  mae /= n;
  const double takeoff_drift = (at(observer.com, t0 + 10.0) - c0).head<2>().norm();
  std::cout << "max CoM error in climb + hover: " << max_error << " m; MAE x/y/z " << mae.transpose()
            << " m; horizontal drift over the alpha ramp " << takeoff_drift << " m" << std::endl;
  EXPECT_LT(max_error, 0.05);
  EXPECT_LT(mae.maxCoeff(), 0.02);
  EXPECT_LT(takeoff_drift, 0.05);
  EXPECT_EQ(observer.failed_cycles, 0);
  // The estimates the controller flew on, against the truth, from the mission start on.
  std::cout << "largest base position estimate error " << observer.max_base_error << " m, thrust estimate error "
            << observer.max_thrust_error << " N" << std::endl;
  EXPECT_LT(observer.max_base_error, 0.02);
  EXPECT_LT(observer.max_thrust_error, 10.0);
  // Landed: back near the initial height at the end.
  EXPECT_LT(std::abs(observer.com.back().v.z() - c0.z()), 0.05);
}
