#include "ironflight/thrust_estimator_node/thrust_estimator_node.hpp"

#include <geometry_msgs/msg/WrenchStampedPubSubTypes.h>
#include <ironflight_msgs/msg/JetCommandPubSubTypes.h>
#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <ironflight_msgs/msg/ThrustEstimatePubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>

#include <array>
#include <cmath>
#include <deque>
#include <iostream>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <vector>

#include "ironflight/estimation/thrust_ukf.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/msg_conversions.hpp"
#include "ironflight/jet_model/jet_model.hpp"

namespace ironflight::thrust_estimator_node {

using namespace framework;
namespace msg = ironflight_msgs::msg;
namespace est = ironflight::estimation;
using WrenchPST = geometry_msgs::msg::WrenchStampedPubSubType;

namespace {

template <class T>
T param(Parameters& p, const std::string& name, const T& def, const std::string& description,
        std::optional<ParameterRange> range = std::nullopt) {
  if (p.has(name)) return p.get<T>(name);
  return p.declare<T>(name, def, description, range);
}

std::uint8_t healthOf(est::EstimatorHealth h) {
  switch (h) {
    case est::EstimatorHealth::kOk: return msg::ThrustEstimate_Constants::HEALTH_OK;
    case est::EstimatorHealth::kDegraded: return msg::ThrustEstimate_Constants::HEALTH_DEGRADED;
    default: return msg::ThrustEstimate_Constants::HEALTH_FAILED;
  }
}

// Messages that other lockstep nodes publish in the same tick may reach this
// node before or after its timer runs at that tick; taking only those stamped
// strictly before now makes a tick's result independent of that race (inputs of
// earlier ticks are all in, docs/architecture.md "Lockstep").
template <class T>
class StampedHistory {
 public:
  void add(std::int64_t stamp_ns, const T& value) {
    if (entries_.size() >= 64) entries_.pop_front();
    entries_.emplace_back(stamp_ns, value);
  }
  // The newest value stamped before now_ns, if any; it and older ones are
  // removed (the caller keeps the current value).
  std::optional<T> latestBefore(std::int64_t now_ns) {
    std::optional<T> found;
    while (!entries_.empty() && entries_.front().first < now_ns) {
      found = entries_.front().second;
      entries_.pop_front();
    }
    return found;
  }
  void clear() { entries_.clear(); }

 private:
  std::deque<std::pair<std::int64_t, T>> entries_;  // in arrival order
};

class ThrustEstimatorNode : public LifecycleNode {
 public:
  using LifecycleNode::LifecycleNode;

 protected:
  CallbackResult on_configure(LifecycleStateId) override {
    try {
      auto& ps = parameters();
      const double rate = param<double>(ps, "rate_hz", 100.0, "output rate [Hz], node clock", ParameterRange{1.0, 1000.0});
      jets_ = param<std::vector<std::string>>(
          ps, "jets", {"l_arm_jet_turbine", "r_arm_jet_turbine", "chest_l_jet_turbine", "chest_r_jet_turbine"},
          "jet names (JET_* order); subscribes /ft/<jet>");
      if (jets_.size() != static_cast<std::size_t>(est::kJetCount))
        throw std::invalid_argument("parameter 'jets': expected " + std::to_string(est::kJetCount) + " names, got " +
                                    std::to_string(jets_.size()));
      for (const auto& j : jets_)
        if (j.empty()) throw std::invalid_argument("parameter 'jets': empty jet name");
      const auto jet_file =
          param<std::string>(ps, "jet_model", "models/ironflight-mk3/jets.yaml", "turbine model YAML (all jets)");
      est::ThrustUkfParameters p;
      const est::JetSensorParameters ds;
      est::JetSensorParameters s = ds;
      const auto axis = param<std::vector<double>>(ps, "jet_axis_sensor", {ds.jet_axis_sensor.x(),
                                                   ds.jet_axis_sensor.y(), ds.jet_axis_sensor.z()},
                                                   "thrust direction in the FT sensor frame (unit)");
      if (axis.size() != 3) throw std::invalid_argument("parameter 'jet_axis_sensor': expected 3 values [x, y, z]");
      s.jet_axis_sensor = Eigen::Vector3d(axis[0], axis[1], axis[2]);
      s.turbine_mass = param<double>(ps, "turbine_mass", ds.turbine_mass, "[kg] mass carried by each FT sensor");
      const auto masses = param<std::vector<double>>(
          ps, "turbine_masses", {}, "[kg] per jet (JET_* order), overrides turbine_mass; empty = turbine_mass for all");
      if (!masses.empty() && masses.size() != static_cast<std::size_t>(est::kJetCount))
        throw std::invalid_argument("parameter 'turbine_masses': expected " + std::to_string(est::kJetCount) +
                                    " values or none, got " + std::to_string(masses.size()));
      s.force_std = param<double>(ps, "force_std", ds.force_std, "[N]");
      s.vibration_std_per_newton = param<double>(ps, "vibration_std_per_newton", ds.vibration_std_per_newton, "[N/N]");
      s.force_saturation = param<double>(ps, "force_saturation", ds.force_saturation, "[N] per axis");
      s.rpm_std = param<double>(ps, "rpm_std", ds.rpm_std, "[kRPM]");
      s.rpm_fit_std = param<double>(ps, "rpm_fit_std", ds.rpm_fit_std, "[N]");
      const auto q_in_base = param<std::vector<double>>(
          ps, "ft_orientation_in_base", std::vector<double>{0, 0, 0, 1},
          "FT sensor -> base quaternion(s) [x,y,z,w]: 4 values for all jets or 16 (one per jet)");
      if (q_in_base.size() != 4 && q_in_base.size() != 16)
        throw std::invalid_argument("parameter 'ft_orientation_in_base': expected 4 or 16 values, got " +
                                    std::to_string(q_in_base.size()));
      for (int j = 0; j < est::kJetCount; ++j) {
        const std::size_t o = q_in_base.size() == 16 ? static_cast<std::size_t>(4 * j) : 0;
        const Eigen::Quaterniond q(q_in_base[o + 3], q_in_base[o], q_in_base[o + 1], q_in_base[o + 2]);
        if (!std::isfinite(q.norm()) || std::abs(q.norm() - 1.0) > 1e-3)
          throw std::invalid_argument("parameter 'ft_orientation_in_base': quaternion of jet " + std::to_string(j) +
                                      " is not unit");
        sensor_in_base_[static_cast<std::size_t>(j)] = q.normalized();
      }
      p.compensate_inertial_force = false;  // no turbine acceleration input on these ports
      p.thrust_acceleration_noise_density = param<double>(ps, "thrust_acceleration_noise_density",
                                                          p.thrust_acceleration_noise_density, "[N/s^2/sqrt(Hz)]");
      p.bias_random_walk = param<double>(ps, "bias_random_walk", p.bias_random_walk, "[N/sqrt(s)]");
      p.initial_thrust_std = param<double>(ps, "initial_thrust_std", p.initial_thrust_std, "[N]");
      p.initial_bias_std = param<double>(ps, "initial_bias_std", p.initial_bias_std, "[N]");
      p.rpm_timeout = param<double>(ps, "rpm_timeout", p.rpm_timeout, "[s]");
      p.force_torque_timeout = param<double>(ps, "force_torque_timeout", p.force_torque_timeout, "[s]");
      p.max_thrust_std = param<double>(ps, "max_thrust_std", p.max_thrust_std, "[N]");
      const auto model = jet_model::loadJetModelParameters(jet_file);
      for (int j = 0; j < est::kJetCount; ++j) {
        p.jet_models[static_cast<std::size_t>(j)] = model;
        p.sensors[static_cast<std::size_t>(j)] = s;
        if (!masses.empty()) p.sensors[static_cast<std::size_t>(j)].turbine_mass = masses[static_cast<std::size_t>(j)];
      }
      est::validate(p);
      ukf_params_ = p;
      ukf_.initialize(ukf_params_, clock().nowSeconds());
      period_ = std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(1e9 / rate)));
    } catch (const std::exception& e) {
      setError(e.what());
      std::cerr << "[" << fullyQualifiedName() << "] configure failed: " << e.what() << std::endl;
      return CallbackResult::Failure;
    }
    const auto reliable = QosProfile{}.reliable().keepLast(10);
    thrust_pub_ = createPublisher<msg::ThrustEstimatePubSubType>("/estimation/thrust", reliable);
    ft_subs_.clear();
    for (std::size_t j = 0; j < jets_.size(); ++j) {
      ft_subs_.push_back(createSubscription<WrenchPST>(
          "/ft/" + jets_[j], reliable, [this, j](const geometry_msgs::msg::WrenchStamped& m) {
            est::ForceTorqueSample s;
            s.stamp = toSeconds(m.header().stamp());
            s.force = toEigen(m.wrench().force());
            s.torque = toEigen(m.wrench().torque());
            std::lock_guard<std::mutex> lock(mutex_);
            ft_[j] = s;  // the newest sample; the UKF fuses the newest unfused one anyway
          }));
    }
    telemetry_sub_ = createSubscription<msg::JetTelemetryPubSubType>(
        "/jets/telemetry", reliable, [this](const msg::JetTelemetry& t) {
          std::lock_guard<std::mutex> lock(mutex_);
          const double stamp = toSeconds(t.header().stamp());
          for (std::size_t j = 0; j < 4; ++j) {
            rpm_[j] = est::RpmSample{stamp, t.rpm()[j] / 1000.0};  // NaN (missing) is rejected by the UKF
            telemetry_throttle_[j] = t.throttle()[j];
          }
          have_telemetry_throttle_ = true;
        });
    command_sub_ = createSubscription<msg::JetCommandPubSubType>(
        "/jets/command", reliable, [this](const msg::JetCommand& c) {
          std::array<double, 4> throttle{};
          for (std::size_t j = 0; j < 4; ++j) throttle[j] = c.throttle()[j];
          std::lock_guard<std::mutex> lock(mutex_);
          commands_.add(toNanoseconds(c.header().stamp()), throttle);
        });
    base_sub_ = createSubscription<nav_msgs::msg::OdometryPubSubType>(
        "/estimation/base", reliable, [this](const nav_msgs::msg::Odometry& o) {
          const Eigen::Quaterniond q = toEigen(o.pose().pose().orientation());
          if (!std::isfinite(q.norm()) || q.norm() < 0.5) return;
          std::lock_guard<std::mutex> lock(mutex_);
          base_orientations_.add(toNanoseconds(o.header().stamp()), q.normalized());
        });
    timer_ = createTimer(period_, [this] { step(); });
    return CallbackResult::Success;
  }
  CallbackResult on_activate(LifecycleStateId) override {
    std::lock_guard<std::mutex> lock(mutex_);
    ukf_.initialize(ukf_params_, clock().nowSeconds());  // fresh start at idle thrust
    for (auto& f : ft_) f.reset();
    for (auto& r : rpm_) r.reset();
    return CallbackResult::Success;
  }
  CallbackResult on_cleanup(LifecycleStateId) override {
    if (timer_) timer_->cancel();
    return CallbackResult::Success;
  }

 private:
  void step() {
    if (currentState().id != LifecycleStateId::Active) return;
    const std::int64_t now_ns = clock().nowNs();
    const double now = static_cast<double>(now_ns) * 1e-9;
    msg::ThrustEstimate out;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (const auto q = base_orientations_.latestBefore(now_ns)) base_orientation_ = *q;
      if (const auto c = commands_.latestBefore(now_ns)) {
        command_throttle_ = *c;
        have_command_ = true;
      }
      try {
        for (int j = 0; j < est::kJetCount; ++j) {
          const auto u = static_cast<std::size_t>(j);
          if (ft_[u]) {
            ft_[u]->sensor_orientation_world = base_orientation_ * sensor_in_base_[u];
            ukf_.setForceTorque(j, *ft_[u]);
            ft_[u].reset();
          }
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
        std::cerr << "[" << fullyQualifiedName() << "] t=" << now << ": " << e.what() << std::endl;
      }
      const auto& e = ukf_.getOutput();
      for (std::size_t j = 0; j < 4; ++j) {
        out.thrust()[j] = e.jets[j].thrust;
        out.thrust_rate()[j] = e.jets[j].thrust_rate;
        out.thrust_variance()[j] = e.jets[j].thrust_variance;
        out.thrust_rate_variance()[j] = e.jets[j].thrust_rate_variance;
        out.health()[j] = healthOf(e.jets[j].health);
      }
    }
    out.header().stamp(toTimeMsg(clock().nowNs()));
    thrust_pub_->publish(out);
  }

  std::vector<std::string> jets_;
  std::chrono::nanoseconds period_{10000000};
  est::ThrustUkfParameters ukf_params_;
  std::array<Eigen::Quaterniond, 4> sensor_in_base_{Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity(),
                                                    Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()};
  std::mutex mutex_;
  est::ThrustUkf ukf_;
  std::array<std::optional<est::ForceTorqueSample>, 4> ft_;
  std::array<std::optional<est::RpmSample>, 4> rpm_;
  std::array<double, 4> command_throttle_{};
  std::array<double, 4> telemetry_throttle_{};
  bool have_command_ = false;
  bool have_telemetry_throttle_ = false;
  Eigen::Quaterniond base_orientation_ = Eigen::Quaterniond::Identity();
  StampedHistory<Eigen::Quaterniond> base_orientations_;
  StampedHistory<std::array<double, 4>> commands_;
  std::shared_ptr<Publisher<msg::ThrustEstimatePubSubType>> thrust_pub_;
  std::vector<std::shared_ptr<Subscription<WrenchPST>>> ft_subs_;
  std::shared_ptr<Subscription<msg::JetTelemetryPubSubType>> telemetry_sub_;
  std::shared_ptr<Subscription<msg::JetCommandPubSubType>> command_sub_;
  std::shared_ptr<Subscription<nav_msgs::msg::OdometryPubSubType>> base_sub_;
  std::shared_ptr<Timer> timer_;
};

}  // namespace

void registerComponents() {
  ComponentRegistry::instance().add<ThrustEstimatorNode>(
      "ironflight/ThrustEstimator",
      "per-jet thrust UKF from /ft/<jet>, /jets/telemetry rpm and /jets/command -> /estimation/thrust");
}

}  // namespace ironflight::thrust_estimator_node
