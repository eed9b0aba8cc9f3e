#include "ironflight/thrust_estimator_node/thrust_estimator_node.hpp"

#include <geometry_msgs/msg/WrenchStampedPubSubTypes.h>
#include <ironflight_msgs/msg/JetCommandPubSubTypes.h>
#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <ironflight_msgs/msg/ThrustEstimatePubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <sensor_msgs/msg/ImuPubSubTypes.h>
#include <sensor_msgs/msg/JointStatePubSubTypes.h>

#include <array>
#include <cmath>
#include <iostream>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "ironflight/estimation/stamped_history.hpp"
#include "ironflight/estimation/thrust_ukf.hpp"
#include "ironflight/estimation/thrust_ukf_configuration.hpp"
#include "ironflight/framework/data_path.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/input_checks.hpp"
#include "ironflight/framework/msg_conversions.hpp"
#include "ironflight/jet_model/turbine_state.hpp"
#include "ironflight/jet_model/jet_model.hpp"
#include "ironflight/robot_model/joint_patterns.hpp"
#include "ironflight/robot_model/sensor_frame_kinematics.hpp"

namespace ironflight::thrust_estimator_node {

using namespace framework;
namespace msg = ironflight_msgs::msg;
namespace est = ironflight::estimation;
using WrenchPST = geometry_msgs::msg::WrenchStampedPubSubType;

namespace {

// An array holding `value` for every jet.
template <class T>
std::array<T, est::kJetCount> everyJet(T value) {
  std::array<T, est::kJetCount> a;
  a.fill(value);
  return a;
}

template <class T>
T param(Parameters& p, const std::string& name, const T& def, const std::string& description,
        std::optional<ParameterRange> range = std::nullopt) {
  if (p.has(name)) return p.get<T>(name);
  return p.declare<T>(name, def, description, range);
}

std::uint8_t healthOf(est::EstimatorHealth h) {
  switch (h) {
    case est::EstimatorHealth::Ok: return msg::ThrustEstimate_Constants::HEALTH_OK;
    case est::EstimatorHealth::Degraded: return msg::ThrustEstimate_Constants::HEALTH_DEGRADED;
    default: return msg::ThrustEstimate_Constants::HEALTH_FAILED;
  }
}

// The node's parameters (docs/estimator_components.md), as on_configure reads them.
struct NodeParameters {
  double rate_hz = 100.0;
  std::vector<std::string> jets;           // JET_* order: subscribes /ft/<jet>
  std::string jet_model;                   // turbine model YAML (all jets)
  est::JetSensorParameters sensor;         // shared by the four jets
  std::vector<double> turbine_masses;      // [kg] per jet, overrides sensor.turbine_mass; empty: none
  std::string model;                       // URDF: FT sensor frames and turbine centres of mass
  std::vector<std::string> ft_frames;      // URDF links of the FT sensors, JET_* order
  std::vector<std::string> locked_joints;  // patterns of the joints the plant welds
  std::vector<std::string> turbine_links;  // URDF links of the turbines, JET_* order
  est::ThrustUkfParameters filter;         // noise, timeouts, options; the jets' models and sensors are not set yet
};

// Declares (once) and reads the node's parameters, checking each list's shape as it is read.
NodeParameters readParameters(Parameters& ps) {
  NodeParameters n;
  n.rate_hz = param<double>(ps, "rate_hz", 100.0, "output rate [Hz], node clock", ParameterRange{1.0, 1000.0});
  n.jets = param<std::vector<std::string>>(ps, "jets", jet_model::jetFrameNames(),
                                           "jet names (JET_* order); subscribes /ft/<jet>");
  est::validateJetNames(n.jets);
  n.jet_model = param<std::string>(ps, "jet_model", "models/ironflight-mk3/jets.yaml", "turbine model YAML (all jets)");
  const est::JetSensorParameters ds;
  est::JetSensorParameters& s = n.sensor;
  s.jet_axis_sensor = est::jetAxisFromList(param<std::vector<double>>(
      ps, "jet_axis_sensor", {ds.jet_axis_sensor.x(), ds.jet_axis_sensor.y(), ds.jet_axis_sensor.z()},
      "thrust direction in the FT sensor frame (unit)"));
  s.turbine_mass = param<double>(ps, "turbine_mass", ds.turbine_mass, "[kg] mass carried by each FT sensor");
  n.turbine_masses = param<std::vector<double>>(
      ps, "turbine_masses", {}, "[kg] per jet (JET_* order), overrides turbine_mass; empty = turbine_mass for all");
  est::validateTurbineMasses(n.turbine_masses);
  s.force_std = param<double>(ps, "force_std", ds.force_std, "[N]");
  s.vibration_std_per_newton = param<double>(ps, "vibration_std_per_newton", ds.vibration_std_per_newton, "[N/N]");
  s.force_saturation = param<double>(ps, "force_saturation", ds.force_saturation, "[N] per axis");
  s.rpm_std = param<double>(ps, "rpm_std", ds.rpm_std, "[kRPM]");
  s.rpm_fit_std = param<double>(ps, "rpm_fit_std", ds.rpm_fit_std, "[N]");
  // The FT sensors sit on the jet mounts; the forearm ones turn with the
  // arm joints, so their orientation comes from /joint_states and the
  // robot's kinematics, composed with the estimated base orientation.
  n.model = param<std::string>(ps, "model", "models/ironflight-mk3/ironflight_mk3.urdf",
                               "URDF of the robot: FT sensor frames from /joint_states");
  n.ft_frames = param<std::vector<std::string>>(ps, "ft_frames",
                                                {"l_arm_jet_ft", "r_arm_jet_ft", "chest_l_jet_ft", "chest_r_jet_ft"},
                                                "URDF links of the 4 jet-mount FT sensors (JET_* order)");
  est::requireOnePerJet("ft_frames", n.ft_frames.size(), "link names");
  // Joints the plant welds (absent from /joint_states): welded at 0 here too.
  n.locked_joints = param<std::vector<std::string>>(
      ps, "locked_joints", {},
      "URDF joints welded at 0, as the plant's joint_control.locked_joints (not in /joint_states); "
      "'*' suffix = prefix match");
  n.turbine_links = param<std::vector<std::string>>(
      ps, "turbine_links", jet_model::jetFrameNames(),
      "URDF links of the 4 turbines (JET_* order): their centre of mass moves with the arm joints");
  est::requireOnePerJet("turbine_links", n.turbine_links.size(), "link names");
  est::ThrustUkfParameters& p = n.filter;
  p.compensate_inertial_force =
      param<bool>(ps, "compensate_inertial_force", true,
                  "remove the turbine's inertial force m*a from the FT reading: a = the IMU's acceleration in world "
                  "plus the turbine's own from the arm joint velocities (the base's rotation terms are left out)");
  p.thrust_acceleration_noise_density =
      param<double>(ps, "thrust_acceleration_noise_density", p.thrust_acceleration_noise_density, "[N/s^2/sqrt(Hz)]");
  p.bias_random_walk = param<double>(ps, "bias_random_walk", p.bias_random_walk, "[N/sqrt(s)]");
  p.initial_thrust_std = param<double>(ps, "initial_thrust_std", p.initial_thrust_std, "[N]");
  p.initial_bias_std = param<double>(ps, "initial_bias_std", p.initial_bias_std, "[N]");
  p.efficiency_random_walk =
      param<double>(ps, "efficiency_random_walk", p.efficiency_random_walk, "[1/sqrt(s)] thrust efficiency drift");
  p.efficiency_reset_window = param<double>(
      ps, "efficiency_reset_window", p.efficiency_reset_window,
      "[s] force-torque gated this long (RPM in use) with agreeing implied efficiencies: efficiency reset");
  p.efficiency_reset_spread = param<double>(ps, "efficiency_reset_spread", p.efficiency_reset_spread,
                                            "[-] largest std of the implied efficiencies for a reset");
  p.efficiency_min_thrust = param<double>(ps, "efficiency_min_thrust", p.efficiency_min_thrust,
                                          "[N] no efficiency reset below this core thrust");
  p.rpm_timeout = param<double>(ps, "rpm_timeout", p.rpm_timeout, "[s]");
  p.force_torque_timeout = param<double>(ps, "force_torque_timeout", p.force_torque_timeout, "[s]");
  p.max_thrust_std = param<double>(ps, "max_thrust_std", p.max_thrust_std, "[N]");
  return n;
}

class ThrustEstimatorNode : public LifecycleNode {
 public:
  using LifecycleNode::LifecycleNode;

 protected:
  CallbackResult on_configure(LifecycleStateId) override {
    try {
      const NodeParameters p = readParameters(parameters());
      jets_ = p.jets;
      loadRobot(p);
      ukf_params_ = est::buildThrustUkfParameters(
          p.filter, jet_model::loadJetModelParameters(resolveDataPath(p.jet_model)), p.sensor, p.turbine_masses);
      ukf_.initialize(ukf_params_, clock().nowSeconds());
      period_ = std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(1e9 / p.rate_hz)));
    } catch (const std::exception& e) {
      setError(e.what());
      IRONFLIGHT_ERROR(*this) << "configure failed: " << e.what();
      return CallbackResult::Failure;
    }
    createEndpoints();
    createTimer(period_, [this] { step(); });
    return CallbackResult::Success;
  }
  CallbackResult on_activate(LifecycleStateId) override {
    std::lock_guard<std::mutex> lock(mutex_);
    ukf_.initialize(ukf_params_, clock().nowSeconds());  // fresh start at idle thrust
    for (auto& f : ft_) f.reset();
    for (auto& r : rpm_) r.reset();
    imu_accelerations_.clear();
    lit_.fill(true);
    was_lit_.fill(true);
    lit_history_.clear();
    arm_velocity_stamp_.reset();
    for (auto& a : arm_acceleration_) a.setZero();
    return CallbackResult::Success;
  }
  CallbackResult on_deactivate(LifecycleStateId) override {
    // What the run's sensors were worth: a jet whose force-torque samples
    // were mostly gated ran on its RPM alone.
    std::lock_guard<std::mutex> lock(mutex_);
    const auto& e = ukf_.getOutput();
    std::ostringstream s;
    s << "deactivated; per jet FT accepted/gated/saturated/non-finite, RPM accepted/gated:";
    for (const auto& j : e.jets)
      s << "  " << j.counters.force_torque_accepted << "/" << j.counters.force_torque_gated << "/"
        << j.counters.force_torque_saturated << "/" << j.counters.force_torque_rejected_non_finite << ", "
        << j.counters.rpm_accepted << "/" << j.counters.rpm_gated;
    IRONFLIGHT_INFO(*this) << s.str();
    return CallbackResult::Success;
  }

 private:
  // The URDF (with the locked joints welded) for the FT sensor frames and the turbines' centres of mass.
  void loadRobot(const NodeParameters& p) {
    robot_model::RobotModel robot;
    const std::string model_path = resolveDataPath(p.model);
    try {
      robot = robot_model::loadRobotModel(model_path);
      if (!p.locked_joints.empty()) {
        std::set<std::string> locked;
        try {
          locked = robot_model::matchingJoints(robot, p.locked_joints);
        } catch (const std::invalid_argument& e) {
          throw std::invalid_argument(std::string("parameter 'locked_joints': ") + e.what());
        }
        robot = robot_model::loadRobotModel(model_path, locked);
      }
    } catch (const std::invalid_argument&) {
      throw;
    } catch (const std::exception& e) {
      throw std::invalid_argument("parameter 'model': " + std::string(e.what()));
    }
    try {
      sensor_frames_.initialize(robot, p.ft_frames);
    } catch (const std::out_of_range& e) {
      throw std::invalid_argument(std::string("parameter 'ft_frames': ") + e.what());
    }
    turbine_links_ = p.turbine_links;
    for (std::size_t j = 0; j < turbine_links_.size(); ++j) {
      try {
        turbine_com_[j] = robot.link(turbine_links_[j]).mass_properties.com;
      } catch (const std::out_of_range& e) {
        throw std::invalid_argument(std::string("parameter 'turbine_links': ") + e.what());
      }
    }
  }

  // The output and the subscriptions (/imu only with inertial compensation); the callbacks cache, step() fuses. The
  // subscriptions (and step()'s timer) are kept by the node, which releases them with the configuration.
  void createEndpoints() {
    const auto reliable = QosProfile{}.reliable().keepLast(10);
    thrust_pub_ = createPublisher<msg::ThrustEstimatePubSubType>("/estimation/thrust", reliable);
    for (std::size_t j = 0; j < jets_.size(); ++j) {
      createSubscription<WrenchPST>("/ft/" + jets_[j], reliable,
                                    [this, j](const geometry_msgs::msg::WrenchStamped& m) { onForceTorque(j, m); });
    }
    createSubscription<msg::JetTelemetryPubSubType>("/jets/telemetry", reliable,
                                                    [this](const msg::JetTelemetry& t) { onTelemetry(t); });
    createSubscription<msg::JetCommandPubSubType>("/jets/command", reliable,
                                                  [this](const msg::JetCommand& c) { onCommand(c); });
    createSubscription<sensor_msgs::msg::JointStatePubSubType>(
        "/joint_states", QosProfile{}.reliable().keepLast(100),
        [this](const sensor_msgs::msg::JointState& m) { onJointState(m); });
    if (ukf_params_.compensate_inertial_force) {
      createSubscription<sensor_msgs::msg::ImuPubSubType>("/imu", QosProfile{}.reliable().keepLast(100),
                                                          [this](const sensor_msgs::msg::Imu& m) { onImu(m); });
    }
    createSubscription<nav_msgs::msg::OdometryPubSubType>(
        "/estimation/base", reliable, [this](const nav_msgs::msg::Odometry& o) { onBaseEstimate(o); });
  }

  void onForceTorque(std::size_t j, const geometry_msgs::msg::WrenchStamped& m) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ft_stamps_[j].check(toSeconds(m.header().stamp()), clock().nowSeconds());
    }
    est::ForceTorqueSample s;
    s.stamp = toSeconds(m.header().stamp());
    s.force = toEigen(m.wrench().force());
    s.torque = toEigen(m.wrench().torque());
    std::lock_guard<std::mutex> lock(mutex_);
    ft_[j] = s;  // the newest sample; the UKF fuses the newest unfused one anyway
  }

  void onTelemetry(const msg::JetTelemetry& t) {
    for (auto st : t.state()) requireEnumAtMost(st, msg::JetTelemetry_Constants::STATE_FAULT, "turbine state");
    std::lock_guard<std::mutex> lock(mutex_);
    telemetry_stamps_.check(toSeconds(t.header().stamp()), clock().nowSeconds());
    const double stamp = toSeconds(t.header().stamp());
    std::array<bool, est::kJetCount> lit{};
    for (std::size_t j = 0; j < est::kJetCount; ++j) {
      rpm_[j] = est::RpmSample{stamp, t.rpm()[j] / 1000.0};  // NaN (missing) is rejected by the UKF
      telemetry_throttle_[j] = t.throttle()[j];
      lit[j] = jet_model::isLit(jet_model::turbineStateFromTelemetry(t.state()[j]));
    }
    lit_history_.add(toNanoseconds(t.header().stamp()), lit);
    have_telemetry_throttle_ = true;
  }

  void onCommand(const msg::JetCommand& c) {
    std::array<double, est::kJetCount> throttle{};
    for (std::size_t j = 0; j < est::kJetCount; ++j) throttle[j] = c.throttle()[j];
    requireFinite(throttle.begin(), throttle.end(), "throttle");
    std::lock_guard<std::mutex> lock(mutex_);
    command_stamps_.check(toSeconds(c.header().stamp()), clock().nowSeconds());
    commands_.add(toNanoseconds(c.header().stamp()), throttle);
  }

  void onJointState(const sensor_msgs::msg::JointState& m) {
    requireSizeAtMost(m.name().size(), kMaxJointStateEntries, "joint names");
    requireInput(m.position().size() <= m.name().size() && m.velocity().size() <= m.name().size(),
                 "more positions or velocities than joint names");
    std::lock_guard<std::mutex> lock(mutex_);
    joints_stamps_.check(toSeconds(m.header().stamp()), clock().nowSeconds());
    joint_states_.add(toNanoseconds(m.header().stamp()),
                      JointPositions{toSeconds(m.header().stamp()), m.name(), m.position(), m.velocity()});
  }

  void onImu(const sensor_msgs::msg::Imu& m) {
    // Acceleration of the IMU in world: its specific force turned by its
    // own orientation estimate, plus gravity.
    const Eigen::Quaterniond q = toEigen(m.orientation());
    const Eigen::Vector3d a = q.normalized() * toEigen(m.linear_acceleration()) + ukf_params_.gravity_world;
    if (!a.allFinite() || std::abs(q.norm() - 1.0) > 0.1) return;  // the base estimator reports bad IMU data
    std::lock_guard<std::mutex> lock(mutex_);
    imu_stamps_.check(toSeconds(m.header().stamp()), clock().nowSeconds());
    imu_accelerations_.add(toNanoseconds(m.header().stamp()), a);
  }

  void onBaseEstimate(const nav_msgs::msg::Odometry& o) {
    const Eigen::Quaterniond q = toEigen(o.pose().pose().orientation());
    if (!std::isfinite(q.norm()) || q.norm() < 0.5) return;
    std::lock_guard<std::mutex> lock(mutex_);
    base_stamps_.check(toSeconds(o.header().stamp()), clock().nowSeconds());
    base_orientations_.add(toNanoseconds(o.header().stamp()), q.normalized());
  }

  void step() {
    if (currentState().id != LifecycleStateId::Active) return;
    const std::int64_t now_ns = clock().nowNs();
    const double now = static_cast<double>(now_ns) * 1e-9;
    msg::ThrustEstimate out;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      // Only inputs stamped before now: other lockstep nodes publish theirs at
      // this same tick, before or after this timer runs (StampedHistory).
      if (const auto q = base_orientations_.latestBefore(now_ns)) base_orientation_ = *q;
      if (const auto l = lit_history_.latestBefore(now_ns)) lit_ = *l;
      if (const auto js = joint_states_.latestBefore(now_ns)) {
        try {
          sensor_frames_.setJointState(js->names, js->positions, js->velocities);
          have_joint_states_ = true;
          if (ukf_params_.compensate_inertial_force) updateArmAccelerations(js->stamp);
        } catch (const std::exception& e) {
          // Keeps the last good pose; the error names the joint.
          IRONFLIGHT_WARN(*this) << "t=" << now << ": " << e.what();
        }
      }
      if (const auto c = commands_.latestBefore(now_ns)) {
        command_throttle_ = *c;
        have_command_ = true;
      }
      try {
        for (int j = 0; j < est::kJetCount; ++j) {
          const auto u = static_cast<std::size_t>(j);
          // The jet model describes a lit turbine only: a starting or stopped
          // one reads nearly no thrust while the model expects idle, and the
          // filter would learn that gap as sensor bias. So its samples are not
          // fused, and it starts afresh at idle once lit.
          if (lit_[u] && !was_lit_[u]) ukf_.resetJet(j);
          was_lit_[u] = lit_[u];
          if (!lit_[u]) {
            ft_[u].reset();
            rpm_[u].reset();
          }
          // Without joint states the forearm sensors' orientation is unknown:
          // their samples wait (the UKF runs on the model and RPM meanwhile).
          if (ft_[u] && have_joint_states_) {
            ft_[u]->sensor_orientation_world =
                base_orientation_ * Eigen::Quaterniond(sensor_frames_.frameInBase(u).linear());
            // The base's acceleration from the IMU sample of the same instant
            // (at contact the acceleration changes within milliseconds) plus
            // the turbine's own from the arm joints; no such IMU sample: weight only.
            const auto imu = imu_accelerations_.atOrBefore(static_cast<std::int64_t>(std::llround(ft_[u]->stamp * 1e9)),
                                                           kImuMatchWindowNs);
            if (ukf_params_.compensate_inertial_force && imu)
              ft_[u]->turbine_acceleration_world = *imu + arm_acceleration_[u];
            ukf_.setForceTorque(j, *ft_[u]);
          }
          ft_[u].reset();
          if (rpm_[u]) {
            ukf_.setRpm(j, *rpm_[u]);
            rpm_[u].reset();
          }
        }
        ukf_.advance(now);
        // The throttle is the process input from now on (the library holds it
        // until the next call): set after the prediction to now, so a command
        // is not applied to the interval before it was received.
        for (int j = 0; j < est::kJetCount; ++j) {
          const auto u = static_cast<std::size_t>(j);
          if (have_command_) ukf_.setThrottle(j, command_throttle_[u]);
          else if (have_telemetry_throttle_) ukf_.setThrottle(j, telemetry_throttle_[u]);
        }
      } catch (const std::exception& e) {
        IRONFLIGHT_WARN(*this) << "t=" << now << ": " << e.what();
      }
      const auto& e = ukf_.getOutput();
      for (std::size_t j = 0; j < est::kJetCount; ++j) {
        out.thrust()[j] = e.jets[j].thrust;
        out.thrust_rate()[j] = e.jets[j].thrust_rate;
        out.thrust_variance()[j] = e.jets[j].thrust_variance;
        out.thrust_rate_variance()[j] = e.jets[j].thrust_rate_variance;
        out.efficiency()[j] = e.jets[j].efficiency;
        out.health()[j] = healthOf(e.jets[j].health);
      }
    }
    out.header().stamp(toTimeMsg(clock().nowNs()));
    thrust_pub_->publish(out);
  }

  std::vector<std::string> jets_;
  std::chrono::nanoseconds period_{10000000};
  est::ThrustUkfParameters ukf_params_;
  // Acceleration of each turbine's centre of mass due to the arm joints alone,
  // in world axes: the difference of its velocity between two joint states.
  void updateArmAccelerations(double stamp) {
    for (std::size_t j = 0; j < turbine_links_.size(); ++j) {
      const Eigen::Vector3d v =
          base_orientation_ * sensor_frames_.linkPointVelocityInBase(turbine_links_[j], turbine_com_[j]);
      if (arm_velocity_stamp_ && stamp > *arm_velocity_stamp_)
        arm_acceleration_[j] = (v - arm_velocity_[j]) / (stamp - *arm_velocity_stamp_);
      arm_velocity_[j] = v;
    }
    arm_velocity_stamp_ = stamp;
  }

  struct JointPositions {
    double stamp;
    std::vector<std::string> names;
    std::vector<double> positions;
    std::vector<double> velocities;
  };
  std::vector<std::string> turbine_links_;
  std::array<Eigen::Vector3d, est::kJetCount> turbine_com_{};  // in the turbine link
  std::array<Eigen::Vector3d, est::kJetCount> arm_velocity_{}, arm_acceleration_{};
  std::optional<double> arm_velocity_stamp_;
  robot_model::SensorFrameKinematics sensor_frames_;
  est::StampedHistory<JointPositions> joint_states_;
  est::StampedHistory<Eigen::Vector3d> imu_accelerations_;
  static constexpr std::int64_t kImuMatchWindowNs = 3000000;  // the IMU runs at 400 Hz
  bool have_joint_states_ = false;
  std::mutex mutex_;
  // Out-of-order and far-future stamps are refused (the histories are in stamp order).
  std::array<StampGate, est::kJetCount> ft_stamps_;
  StampGate telemetry_stamps_, command_stamps_, joints_stamps_, imu_stamps_, base_stamps_;
  static constexpr std::size_t kMaxJointStateEntries = 256;
  est::ThrustUkf ukf_;
  std::array<std::optional<est::ForceTorqueSample>, est::kJetCount> ft_;
  std::array<std::optional<est::RpmSample>, est::kJetCount> rpm_;
  std::array<double, est::kJetCount> command_throttle_{};
  std::array<double, est::kJetCount> telemetry_throttle_{};
  // Telemetry says IDLE or RUNNING; until the first telemetry, assume lit
  // (a rig without turbine telemetry still gets estimates).
  std::array<bool, est::kJetCount> lit_ = everyJet(true), was_lit_ = everyJet(true);
  est::StampedHistory<std::array<bool, est::kJetCount>> lit_history_;
  bool have_command_ = false;
  bool have_telemetry_throttle_ = false;
  Eigen::Quaterniond base_orientation_ = Eigen::Quaterniond::Identity();
  est::StampedHistory<Eigen::Quaterniond> base_orientations_;
  est::StampedHistory<std::array<double, est::kJetCount>> commands_;
  std::shared_ptr<Publisher<msg::ThrustEstimatePubSubType>> thrust_pub_;
};

}  // namespace

void registerComponents() {
  ComponentRegistry::instance().add<ThrustEstimatorNode>(
      "ironflight/ThrustEstimator",
      "per-jet thrust UKF from /ft/<jet>, /jets/telemetry rpm and /jets/command -> /estimation/thrust");
}

}  // namespace ironflight::thrust_estimator_node
