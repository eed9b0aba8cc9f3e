#include "closed_loop_flight.hpp"

#include <geometry_msgs/msg/PoseStampedPubSubTypes.h>
#include <ironflight_msgs/msg/ControllerStatusPubSubTypes.h>
#include <ironflight_msgs/msg/FlightReferencePubSubTypes.h>
#include <ironflight_msgs/msg/SafetyStatusPubSubTypes.h>
#include <ironflight_msgs/msg/ThrustEstimatePubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <sensor_msgs/msg/JointStatePubSubTypes.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <mutex>

#include "ironflight/base_estimator_node/base_estimator_node.hpp"
#include "ironflight/flight_controller_node/flight_controller_node.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/msg_conversions.hpp"
#include "ironflight/jet_control_node/jet_control_node.hpp"
#include "ironflight/plant_node/plant_node.hpp"
#include "ironflight/robot_model/robot_model.hpp"
#include "ironflight/safety_supervisor/safety_supervisor_node.hpp"
#include "ironflight/testing/dds_test_support.hpp"
#include "ironflight/thrust_estimator_node/thrust_estimator_node.hpp"
#include "ironflight/testing/paths.hpp"

namespace ironflight::closed_loop {
namespace {

using namespace ironflight::framework;
namespace msg = ironflight_msgs::msg;

struct Sample {
  double t;
  Eigen::Vector3d v;
};

struct ReferenceSample {
  double t;
  Eigen::Vector3d com;
  Eigen::Quaterniond orientation;  // the reference's base orientation
  double alpha;
  std::uint8_t phase;
};

// A base pose and twist (ground truth or estimate) and a set of four thrusts, stamped.
struct BaseSample {
  double t;
  Eigen::Vector3d position;
  Eigen::Quaterniond orientation;
  Eigen::Vector3d velocity;
};
struct ThrustSample {
  double t;
  std::array<double, 4> thrust;
};

// The sample of tick t in a stream stamped by tick (the last at or before t), or null. The observer pairs each
// estimate and reference with the truth of its own tick by stamp, after the flight: callbacks of different topics run
// in whatever order the executor takes them, so "the latest truth" when an estimate arrives depends on timing.
template <class S>
const S* atTick(const std::vector<S>& stream, double t) {
  auto it = std::upper_bound(stream.begin(), stream.end(), t + 1e-9, [](double x, const S& a) { return x < a.t; });
  return it == stream.begin() ? nullptr : &*std::prev(it);
}

// Observes the flight (not a lockstep participant: it only listens): ground
// truth, the estimates against it, the reference, safety decisions.
struct Observer {
  Observer(Context& ctx, double progress_period, const robot_model::RobotModel& model)
      : node(ctx, "closed_loop_observer"), progress_period(progress_period) {
    const auto q = QosProfile{}.reliable().keepLast(1000);
    for (const auto& j : model.joints)
      if (j.has_position_limits) limits[j.name] = {j.lower, j.upper};
    // How far the measured joints went past the model's limits (< 0: inside).
    joints_sub = node.createSubscription<sensor_msgs::msg::JointStatePubSubType>(
        "/joint_states", q, [this](const sensor_msgs::msg::JointState& m) {
          std::lock_guard<std::mutex> lock(mutex);
          for (std::size_t k = 0; k < m.name().size() && k < m.position().size(); ++k) {
            const auto it = limits.find(m.name()[k]);
            if (it == limits.end()) continue;
            const double past = std::max(it->second.first - m.position()[k], m.position()[k] - it->second.second);
            if (past > joint_limit_excess) {
              joint_limit_excess = past;
              joint_limit_joint = m.name()[k];
            }
          }
        });
    com_sub = node.createSubscription<geometry_msgs::msg::PoseStampedPubSubType>(
        "/ground_truth/com", q, [this](const geometry_msgs::msg::PoseStamped& m) {
          std::lock_guard<std::mutex> lock(mutex);
          const double t = toSeconds(m.header().stamp());
          com.push_back({t, toEigen(m.pose().position())});
          if (this->progress_period > 0.0 && t >= next_print) {
            next_print = t + this->progress_period;
            std::cout << "[observer] t=" << t << " phase " << int(phase) << " CoM " << com.back().v.transpose()
                      << std::endl;
          }
        });
    // The plant stamps the truth with the tick it describes, as the estimators stamp their estimates.
    true_base_sub = node.createSubscription<nav_msgs::msg::OdometryPubSubType>(
        "/ground_truth/base", q, [this](const nav_msgs::msg::Odometry& m) {
          std::lock_guard<std::mutex> lock(mutex);
          base_truth.push_back(baseSample(m));
        });
    ref_sub = node.createSubscription<msg::FlightReferencePubSubType>(
        "/flight/reference", q, [this](const msg::FlightReference& m) {
          std::lock_guard<std::mutex> lock(mutex);
          const double t = toSeconds(m.header().stamp());
          const Eigen::Quaterniond q_ref = toEigen(m.base_orientation()).normalized();
          reference.push_back({t, toEigen(m.com_position()), q_ref, m.alpha(), m.phase()});
          phase = m.phase();
          if (m.phase() == msg::FlightReference_Constants::PHASE_LANDED && landed_time < 0) landed_time = t;
          // The landing, traced (descent on): where a tip-over starts.
          if (this->progress_period > 0.0 && m.phase() >= msg::FlightReference_Constants::PHASE_DESCENT &&
              t >= next_landing_print) {
            next_landing_print = t + 0.5;
            const Eigen::Vector3d c = com.empty() ? Eigen::Vector3d::Zero() : com.back().v;
            const double attitude_error =
                base_truth.empty() ? 0.0 : base_truth.back().orientation.angularDistance(q_ref);  // progress only
            std::cout << "[landing] t=" << t << " phase " << int(m.phase()) << " alpha " << m.alpha()
                      << " attitude error " << attitude_error * 180.0 / M_PI << " deg, CoM " << c.transpose()
                      << " (ref " << reference.back().com.transpose() << ")" << std::endl;
          }
          if (m.phase() == msg::FlightReference_Constants::PHASE_TAKEOFF && takeoff_start < 0) takeoff_start = t;
        });
    safety_sub =
        node.createSubscription<msg::SafetyStatusPubSubType>("/safety/status", q, [this](const msg::SafetyStatus& m) {
          std::lock_guard<std::mutex> lock(mutex);
          if (m.action() != msg::SafetyStatus_Constants::ACTION_NONE && first_action.empty())
            first_action = m.message() + " (action " + std::to_string(m.action()) +
                           ") at t=" + std::to_string(toSeconds(m.header().stamp()));
        });
    status_sub = node.createSubscription<msg::ControllerStatusPubSubType>(
        "/controller/status", q, [this](const msg::ControllerStatus& m) {
          std::lock_guard<std::mutex> lock(mutex);
          if (m.status() == msg::ControllerStatus_Constants::STATUS_FAILED) ++failed_cycles;
        });
    base_sub = node.createSubscription<nav_msgs::msg::OdometryPubSubType>("/estimation/base", q,
                                                                          [this](const nav_msgs::msg::Odometry& m) {
                                                                            std::lock_guard<std::mutex> lock(mutex);
                                                                            base_estimate.push_back(baseSample(m));
                                                                          });
    true_thrust_sub = node.createSubscription<msg::ThrustEstimatePubSubType>("/ground_truth/thrust", q,
                                                                             [this](const msg::ThrustEstimate& m) {
                                                                               std::lock_guard<std::mutex> lock(mutex);
                                                                               thrust_truth.push_back(thrustSample(m));
                                                                             });
    thrust_sub = node.createSubscription<msg::ThrustEstimatePubSubType>("/estimation/thrust", q,
                                                                        [this](const msg::ThrustEstimate& m) {
                                                                          std::lock_guard<std::mutex> lock(mutex);
                                                                          thrust_estimate.push_back(thrustSample(m));
                                                                        });
  }
  static BaseSample baseSample(const nav_msgs::msg::Odometry& m) {
    // Both twists in the base frame (nav_msgs/Odometry: child frame).
    return {toSeconds(m.header().stamp()), toEigen(m.pose().pose().position()),
            toEigen(m.pose().pose().orientation()).normalized(), toEigen(m.twist().twist().linear())};
  }
  static ThrustSample thrustSample(const msg::ThrustEstimate& m) {
    ThrustSample s{toSeconds(m.header().stamp()), {}};
    for (std::size_t i = 0; i < 4; ++i) s.thrust[i] = m.thrust()[i];
    return s;
  }
  Node node;
  double progress_period;
  std::mutex mutex;
  std::vector<Sample> com;
  std::vector<ReferenceSample> reference;
  std::uint8_t phase = 0;
  double takeoff_start = -1.0;
  double landed_time = -1.0;  // [s] simulated, first PHASE_LANDED
  double next_landing_print = 0.0;
  std::string first_action;
  int failed_cycles = 0;
  double next_print = 0.0;
  std::vector<BaseSample> base_truth, base_estimate;
  std::vector<ThrustSample> thrust_truth, thrust_estimate;
  std::map<std::string, std::pair<double, double>> limits;  // joint -> [lower, upper]
  double joint_limit_excess = -1e9;
  std::string joint_limit_joint;
  std::shared_ptr<SubscriptionBase> joints_sub, com_sub, true_base_sub, ref_sub, safety_sub, status_sub, base_sub,
      true_thrust_sub, thrust_sub;
};

// Ground-truth CoM at time t (the last sample at or before t).
Eigen::Vector3d at(const std::vector<Sample>& s, double t) {
  auto it = std::upper_bound(s.begin(), s.end(), t, [](double x, const Sample& a) { return x < a.t; });
  if (it == s.begin()) return s.empty() ? Eigen::Vector3d::Zero() : s.front().v;
  return std::prev(it)->v;
}

}  // namespace

void registerFlightComponents() {
  plant_node::registerComponents();
  base_estimator_node::registerComponents();
  thrust_estimator_node::registerComponents();
  jet_control_node::registerComponents();
  safety_supervisor::registerComponents();
  flight_controller_node::registerComponents();
}

void applyProfile(framework::LaunchConfig& config, const FlightProfile& p) {
  for (auto& cc : config.components) {
    if (cc.type != "ironflight/FlightController") continue;
    auto set = [&cc](const char* name, double v) {
      cc.parameters[name] = framework::ParameterSource{YAML::Node(v), "", 0};
    };
    set("takeoff_duration", p.takeoff);
    set("climb_height", p.climb_height);
    set("climb_duration", p.climb);
    set("square_side", p.square_side);
    set("square_leg_duration", p.square_leg);
    set("hover_duration", p.hover);
    set("descent_duration", p.descent);
    set("landing_duration", p.landing);
  }
}

FlightFigures fly(const framework::LaunchConfig& config, const FlightProfile& profile,
                  std::chrono::seconds wall_timeout, double progress_period) {
  registerFlightComponents();
  FlightFigures f;
  const auto wall_start = std::chrono::steady_clock::now();
  Context ctx(ironflight::testing::isolatedOptions("closed_loop"));
  std::vector<std::unique_ptr<LifecycleNode>> nodes;
  for (const auto& cc : config.components) {
    NodeOptions o;
    o.name_space = cc.name_space;
    o.remappings = cc.remappings;
    o.parameter_overrides = cc.parameters;
    nodes.push_back(ComponentRegistry::instance().create(cc.type, ctx, cc.node_name, o));
  }
  // The joint limits the flight is judged against: the flight controller's model.
  std::string model_file = sourceDir() + "/models/ironflight-mk3/ironflight_mk3.urdf";
  for (const auto& cc : config.components)
    if (cc.type == "ironflight/FlightController" && cc.parameters.count("model"))
      model_file = cc.parameters.at("model").value.as<std::string>();
  Observer observer(ctx, progress_period, robot_model::loadRobotModel(model_file));
  // One executor thread: runs then repeat bit for bit and the flight is faster
  // (with two, flights part after 10-30 s, the cause not found;
  // docs/architecture.md, "Lockstep").
  Executor exec(1);
  for (auto& n : nodes) exec.add(*n);
  exec.add(observer.node);
  ironflight::testing::SpinThread spin(exec);
  // The launch config's own sequence: configure all, then activate in order.
  f.configured = true;
  for (const auto& step : config.sequence) {
    for (const auto& name : step.components) {
      for (size_t i = 0; i < config.components.size() && f.configured; ++i) {
        if (config.components[i].name != name) continue;
        const auto out = nodes[i]->trigger(step.transition);
        if (out.result != CallbackResult::Success) {
          f.configured = false;
          f.error = step.transition + " " + name + ": " + nodes[i]->lastError();
        }
      }
    }
  }
  if (f.configured) {
    f.landed = ironflight::testing::eventually(
        [&] {
          std::lock_guard<std::mutex> lock(observer.mutex);
          // Landed and then stood `settle` simulated seconds (a tip-over shows there).
          const bool stood = observer.landed_time >= 0.0 && !observer.com.empty() &&
                             observer.com.back().t >= observer.landed_time + profile.settle;
          return stood || !observer.first_action.empty();
        },
        wall_timeout);
  }
  for (auto it = nodes.rbegin(); it != nodes.rend(); ++it) (*it)->deactivate();
  f.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  std::lock_guard<std::mutex> lock(observer.mutex);
  f.landed = f.landed && observer.phase == msg::FlightReference_Constants::PHASE_LANDED;
  f.first_action = observer.first_action;
  f.failed_cycles = observer.failed_cycles;
  f.takeoff_start = observer.takeoff_start;
  const double takeoff = observer.takeoff_start;
  // Estimates against the truth of their own tick, from the take-off on.
  double max_base_orientation_error = 0.0, base_velocity_sq_sum = 0.0;
  long base_velocity_samples = 0;
  for (const auto& e : observer.base_estimate) {
    const BaseSample* truth = atTick(observer.base_truth, e.t);
    if (takeoff < 0.0 || e.t < takeoff || !truth) continue;
    f.max_base_position_error = std::max(f.max_base_position_error, (e.position - truth->position).norm());
    max_base_orientation_error =
        std::max(max_base_orientation_error, e.orientation.angularDistance(truth->orientation));
    base_velocity_sq_sum += (e.velocity - truth->velocity).squaredNorm();
    ++base_velocity_samples;
  }
  f.max_base_orientation_error_deg = max_base_orientation_error * 180.0 / M_PI;
  if (base_velocity_samples > 0)
    f.base_velocity_rmse = std::sqrt(base_velocity_sq_sum / static_cast<double>(base_velocity_samples));
  for (const auto& truth : observer.thrust_truth) {
    if (takeoff < 0.0 || truth.t < takeoff) continue;
    for (int i = 0; i < 4; ++i) {
      if (truth.thrust[i] <= f.max_true_thrust) continue;
      f.max_true_thrust = truth.thrust[i];
      f.max_true_thrust_jet = i;
    }
  }
  for (const auto& e : observer.thrust_estimate) {
    const ThrustSample* truth = atTick(observer.thrust_truth, e.t);
    if (takeoff < 0.0 || e.t < takeoff || !truth) continue;
    for (int i = 0; i < 4; ++i) {
      const double err = std::abs(e.thrust[i] - truth->thrust[i]);
      if (err <= f.max_thrust_error) continue;
      f.max_thrust_error = err;
      f.max_thrust_error_jet = i;
      f.max_thrust_error_time = e.t;
    }
  }
  f.joint_limit_excess = observer.joint_limit_excess;
  f.joint_limit_joint = observer.joint_limit_joint;
  if (observer.com.empty() || observer.takeoff_start < 0.0) return f;
  f.simulated_seconds = observer.com.back().t;
  const double t0 = observer.takeoff_start;
  f.com_start = at(observer.com, t0);
  f.com_mid_hover = at(observer.com, t0 + profile.trackingEnd() - 0.5 * profile.hover);
  f.com_final = observer.com.back().v;
  f.takeoff_drift = (at(observer.com, t0 + profile.takeoff) - f.com_start).head<2>().norm();
  for (const auto& c : observer.com)
    if (c.t >= t0) f.farthest_horizontal = std::max(f.farthest_horizontal, (c.v - f.com_start).head<2>().norm());
  int n = 0;
  // True base orientation against the reference's, same tick.
  auto attitudeError = [&](const ReferenceSample& r) {
    const BaseSample* truth = atTick(observer.base_truth, r.t);
    return truth ? truth->orientation.angularDistance(r.orientation) : 0.0;
  };
  for (const auto& ref : observer.reference) {
    if (ref.t < t0) continue;
    struct {
      double t, attitude_error, alpha;
      Eigen::Vector3d com;
    } r{ref.t, attitudeError(ref), ref.alpha, ref.com};
    if (r.t <= t0 + profile.trackingEnd() && r.attitude_error > f.attitude_max_error_deg) {
      f.attitude_max_error_deg = r.attitude_error;
      f.attitude_max_error_time = r.t;
    }
    if (r.t > t0 + profile.trackingEnd() && r.attitude_error > f.landing_attitude_max_error_deg) {
      f.landing_attitude_max_error_deg = r.attitude_error;
      f.landing_attitude_max_error_time = r.t;
      f.landing_attitude_max_error_alpha = r.alpha;
    }
    if (r.t < t0 + profile.trackingStart() || r.t > t0 + profile.trackingEnd()) continue;
    const Eigen::Vector3d e = at(observer.com, r.t) - r.com;
    f.com_mae += e.cwiseAbs();
    f.com_max_error = std::max(f.com_max_error, e.norm());
    ++n;
  }
  if (n > 0) f.com_mae /= n;
  f.attitude_max_error_deg *= 180.0 / M_PI;
  f.landing_attitude_max_error_deg *= 180.0 / M_PI;
  if (!observer.reference.empty()) f.final_attitude_error_deg = attitudeError(observer.reference.back()) * 180.0 / M_PI;
  return f;
}

}  // namespace ironflight::closed_loop
