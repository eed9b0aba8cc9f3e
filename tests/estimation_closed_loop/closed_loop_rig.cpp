#include "closed_loop_rig.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <ironflight_msgs/msg/EstimatorHealthPubSubTypes.h>
#include <ironflight_msgs/msg/JetCommandPubSubTypes.h>
#include <ironflight_msgs/msg/ThrustEstimatePubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "ironflight/base_estimator_node/base_estimator_node.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/context.hpp"
#include "ironflight/framework/executor.hpp"
#include "ironflight/framework/lifecycle_node.hpp"
#include "ironflight/framework/msg_conversions.hpp"
#include "ironflight/jet_model/jet_model.hpp"
#include "ironflight/plant/plant.hpp"
#include "ironflight/plant/plant_parameters.hpp"
#include "ironflight/plant_node/plant_node.hpp"
#include "ironflight/testing/dds_test_support.hpp"
#include "ironflight/thrust_estimator_node/thrust_estimator_node.hpp"
#include "ironflight/testing/paths.hpp"

namespace ironflight::estimation_closed_loop {

using namespace framework;
namespace msg = ironflight_msgs::msg;
using ironflight::testing::isolatedOptions;
using ironflight::testing::SpinThread;

namespace {

using ironflight::testing::sourceDir;

// plant.yaml with the turbines already running (the real 6 s start-up would
// make every test long) and absolute paths, written once per process.
// Removes the file when the process ends.
struct TemporaryFile {
  std::string path;
  ~TemporaryFile() {
    if (!path.empty()) std::remove(path.c_str());
  }
};

const std::string& plantConfigPath() {
  static const TemporaryFile file{[] {
    YAML::Node cfg = YAML::LoadFile(sourceDir() + "/models/ironflight-mk3/plant.yaml");
    cfg["urdf_file"] = sourceDir() + "/models/ironflight-mk3/ironflight_mk3.urdf";
    cfg["jets"]["model_file"] = sourceDir() + "/models/ironflight-mk3/jets.yaml";
    cfg["jets"]["start_running"] = true;
    const std::string p = "/tmp/ironflight_estimation_closed_loop_" + std::to_string(getpid()) + ".yaml";
    std::ofstream(p) << cfg;
    return p;
  }()};
  return file.path;
}

jet_model::JetModelParameters jetModel() {
  static const auto m = jet_model::loadJetModelParameters(sourceDir() + "/models/ironflight-mk3/jets.yaml");
  return m;
}

void set(NodeOptions& o, const std::string& name, const YAML::Node& v) {
  o.parameter_overrides[name] = ParameterSource{v, "", 0};
}
YAML::Node seq(const std::vector<double>& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (double x : v) n.push_back(x);
  return n;
}
std::vector<double> xyzw(const Eigen::Quaterniond& q) { return {q.x(), q.y(), q.z(), q.w()}; }
std::vector<double> xyz(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// What the estimators are told about the robot: the sensor placement in the
// model (the same URDF and plant.yaml), at the initial standing pose.
struct Calibration {
  Eigen::Isometry3d imu_in_base, camera_in_base;
  std::vector<std::string> ft_frames;  // the estimator turns them with /joint_states
  std::array<double, kJetCount> turbine_mass{};
  double gravity = 9.81;
  plant::SensorParameters sensors;  // noise figures of plant.yaml
};

Calibration calibration() {
  plant::Plant p;
  p.initialize(plant::loadPlantParameters(plantConfigPath()));
  const auto& pp = p.parameters();
  const Eigen::Isometry3d base = p.framePose(pp.root_link);
  Calibration c;
  c.imu_in_base = base.inverse() * p.framePose(pp.sensors.imu.frame);
  c.camera_in_base = base.inverse() * p.framePose(pp.sensors.camera.frame);
  for (int j = 0; j < kJetCount; ++j) {
    const auto& jet = pp.jets.jets[static_cast<std::size_t>(j)];
    const std::string ft = jet.ft_frame.empty() ? jet.frame : jet.ft_frame;
    c.ft_frames.push_back(ft);
    c.turbine_mass[static_cast<std::size_t>(j)] =
        p.robotModel().link(jet.turbine_link.empty() ? jet.frame : jet.turbine_link).mass_properties.mass;
  }
  c.gravity = pp.gravity;
  c.sensors = pp.sensors;
  return c;
}

NodeOptions baseEstimatorOptions(const Calibration& c, double total_thrust) {
  const plant::SensorParameters& s = c.sensors;
  NodeOptions o;
  set(o, "lockstep", YAML::Node(true));
  set(o, "imu_in_base.position", seq(xyz(c.imu_in_base.translation())));
  set(o, "imu_in_base.orientation", seq(xyzw(Eigen::Quaterniond(c.imu_in_base.linear()).normalized())));
  set(o, "camera_in_base.position", seq(xyz(c.camera_in_base.translation())));
  set(o, "camera_in_base.orientation", seq(xyzw(Eigen::Quaterniond(c.camera_in_base.linear()).normalized())));
  set(o, "gravity_world", seq({0.0, 0.0, -c.gravity}));
  // Per-sample white noise of the plant's IMU grows with the total thrust
  // (vibration); densities = std / sqrt(rate).
  const double sqrt_rate = std::sqrt(s.imu.rate);
  set(o, "gyro_noise_density",
      YAML::Node((s.imu.gyro.white_std + s.imu.gyro.vibration_std_per_newton * total_thrust) / sqrt_rate));
  set(o, "accel_noise_density",
      YAML::Node((s.imu.accelerometer.white_std + s.imu.accelerometer.vibration_std_per_newton * total_thrust) /
                 sqrt_rate));
  set(o, "nominal_imu_rate_hz", YAML::Node(s.imu.rate));
  set(o, "camera_position_std", YAML::Node(s.camera.position_std));
  set(o, "camera_orientation_std", YAML::Node(s.camera.orientation_std));
  set(o, "camera_linear_velocity_std", YAML::Node(s.camera.linear_velocity_std));
  set(o, "camera_angular_velocity_std", YAML::Node(s.camera.angular_velocity_std));
  set(o, "ahrs_tilt_std", YAML::Node(s.imu.orientation_std * 5.0));
  set(o, "fusion_delay", YAML::Node(s.camera.latency + 0.01));
  return o;
}

NodeOptions thrustEstimatorOptions(const Calibration& c, double total_thrust) {
  const plant::SensorParameters& s = c.sensors;
  NodeOptions o;
  set(o, "lockstep", YAML::Node(true));
  set(o, "jet_model", YAML::Node(sourceDir() + "/models/ironflight-mk3/jets.yaml"));
  // The thrust acts along -z of the jet frame; the FT frame has the jet's orientation.
  set(o, "jet_axis_sensor", seq({0.0, 0.0, -1.0}));
  set(o, "model", YAML::Node(sourceDir() + "/models/ironflight-mk3/ironflight_mk3.urdf"));
  set(o, "ft_frames", YAML::Node(c.ft_frames));
  set(o, "turbine_masses", seq({c.turbine_mass[0], c.turbine_mass[1], c.turbine_mass[2], c.turbine_mass[3]}));
  // FT white noise plus the vibration part, which grows with the total thrust.
  set(o, "force_std", YAML::Node(s.ft.force.white_std + s.ft.force.vibration_std_per_newton * total_thrust));
  set(o, "vibration_std_per_newton", YAML::Node(0.0));
  set(o, "rpm_std", YAML::Node(s.rpm.std_krpm));
  return o;
}

// The test's own lockstep participant: commands the jets, records outputs.
class Driver {
 public:
  Driver(Context& ctx, const RunOptions& options, RunRecord& record)
      : node_(ctx, "driver", lockstepOptions()), options_(options), record_(record) {
    const auto q = QosProfile{}.reliable().keepLast(100);
    jets_ = node_.createPublisher<msg::JetCommandPubSubType>("/jets/command", QosProfile{}.reliable().keepLast(10));
    subs_.push_back(node_.createSubscription<nav_msgs::msg::OdometryPubSubType>(
        "/estimation/base", q, [this](const nav_msgs::msg::Odometry& m) { keepBase(m, record_.estimate); }));
    subs_.push_back(node_.createSubscription<nav_msgs::msg::OdometryPubSubType>(
        "/ground_truth/base", q, [this](const nav_msgs::msg::Odometry& m) { keepBase(m, record_.truth); }));
    subs_.push_back(node_.createSubscription<msg::ThrustEstimatePubSubType>(
        "/estimation/thrust", q, [this](const msg::ThrustEstimate& m) { keepThrust(m, record_.thrust_estimate); }));
    subs_.push_back(node_.createSubscription<msg::ThrustEstimatePubSubType>(
        "/ground_truth/thrust", q, [this](const msg::ThrustEstimate& m) { keepThrust(m, record_.thrust_truth); }));
    subs_.push_back(node_.createSubscription<msg::EstimatorHealthPubSubType>(
        "/estimation/base/health", q, [this](const msg::EstimatorHealth& m) {
          std::lock_guard<std::mutex> l(mutex_);
          record_.health[toNanoseconds(m.header().stamp())] = HealthSample{m.status(), m.message()};
        }));
    // The ECUs sample the throttle at 10 Hz on the simulated-time grid: so does the driver.
    timer_ = node_.createTimer(std::chrono::milliseconds(100), [this] { command(); });
  }
  Node& node() { return node_; }
  double now() const { return node_.clock().nowSeconds(); }
  bool matched() const {
    for (const auto& s : subs_)
      if (s->matchedPublishers() == 0) return false;
    return jets_->matchedSubscriptions() >= 2;  // plant and thrust estimator
  }
  std::mutex& mutex() { return mutex_; }

 private:
  static NodeOptions lockstepOptions() {
    NodeOptions o;
    o.lockstep = true;
    return o;
  }
  void command() {
    const double t = now();
    msg::JetCommand c;
    c.header().stamp(toTimeMsg(node_.clock().nowNs()));
    const auto th = options_.throttle ? options_.throttle(t) : defaultThrottle(t);
    for (int i = 0; i < kJetCount; ++i) {
      c.throttle()[static_cast<std::size_t>(i)] = th[static_cast<std::size_t>(i)];
      c.turbine_command()[static_cast<std::size_t>(i)] =
          first_ ? msg::JetCommand_Constants::TURBINE_START : msg::JetCommand_Constants::TURBINE_NO_CHANGE;
    }
    first_ = false;
    jets_->publish(c);
  }
  void keepBase(const nav_msgs::msg::Odometry& m, std::map<std::int64_t, BaseSample>& into) {
    BaseSample s;
    s.position = toEigen(m.pose().pose().position());
    s.orientation = toEigen(m.pose().pose().orientation());
    s.linear_velocity_base = toEigen(m.twist().twist().linear());
    s.pose_covariance = m.pose().covariance();
    std::lock_guard<std::mutex> l(mutex_);
    into[toNanoseconds(m.header().stamp())] = s;
  }
  void keepThrust(const msg::ThrustEstimate& m, std::map<std::int64_t, ThrustSample>& into) {
    ThrustSample s;
    s.thrust = m.thrust();
    s.variance = m.thrust_variance();
    s.health = m.health();
    std::lock_guard<std::mutex> l(mutex_);
    into[toNanoseconds(m.header().stamp())] = s;
  }

  Node node_;
  RunOptions options_;
  RunRecord& record_;
  std::mutex mutex_;
  bool first_ = true;
  std::shared_ptr<Publisher<msg::JetCommandPubSubType>> jets_;
  std::vector<std::shared_ptr<SubscriptionBase>> subs_;
  std::shared_ptr<Timer> timer_;
};

std::unique_ptr<LifecycleNode> create(const std::string& type, Context& ctx, const std::string& name,
                                      const NodeOptions& o) {
  static const bool registered = [] {
    plant_node::registerComponents();
    base_estimator_node::registerComponents();
    thrust_estimator_node::registerComponents();
    return true;
  }();
  (void)registered;
  return ComponentRegistry::instance().create(type, ctx, name, o);
}

}  // namespace

std::array<double, kJetCount> defaultThrottle(double t) {
  const auto m = jetModel();
  auto u = [&](double thrust) { return jet_model::steadyStateThrottle(m, thrust); };
  if (t < 0.25) return {0.0, 0.0, 0.0, 0.0};
  if (t < 1.45) return {u(110), u(110), u(110), u(110)};
  if (t < 2.55) return {u(90), u(90), u(130), u(130)};
  return {u(120), u(120), u(120), u(120)};
}

RunRecord runClosedLoop(const RunOptions& options) {
  RunRecord record;
  const Calibration cal = calibration();
  // Noise figures are set for the largest total thrust of the default profile.
  const double total_thrust = 480.0;

  NodeOptions po;
  set(po, "lockstep", YAML::Node(true));
  YAML::Node participants(YAML::NodeType::Sequence);
  for (const char* p : {"/base_estimator", "/thrust_estimator", "/driver"}) participants.push_back(p);
  set(po, "lockstep_participants", participants);
  set(po, "real_time_factor", YAML::Node(0.0));
  set(po, "lockstep_timeout", YAML::Node(30.0));
  set(po, "plant_config", YAML::Node(plantConfigPath()));
  set(po, "seed", YAML::Node(options.seed));
  // Ground truth every tick: the estimators' timers run on the 1 ms grid with
  // a phase set by when they started, so every output stamp has its truth.
  set(po, "ground_truth_rate", YAML::Node(1000.0));
  YAML::Node faults(YAML::NodeType::Sequence);
  for (const auto& f : options.faults) faults.push_back(f);
  if (!options.faults.empty()) set(po, "faults", faults);

  Context plant_ctx(isolatedOptions("closed_loop_plant"));
  auto plant = create("ironflight/Plant", plant_ctx, "plant", po);
  Executor plant_exec;
  plant_exec.add(*plant);
  SpinThread plant_spin(plant_exec);

  Context est_ctx(isolatedOptions("closed_loop_estimators"));
  auto base =
      create("ironflight/BasePoseEstimator", est_ctx, "base_estimator", baseEstimatorOptions(cal, total_thrust));
  auto thrust =
      create("ironflight/ThrustEstimator", est_ctx, "thrust_estimator", thrustEstimatorOptions(cal, total_thrust));
  // Configure and activate before the executor walks the nodes (entities are created in configure).
  EXPECT_EQ(base->configure().final_state, LifecycleStateId::Inactive) << base->lastError();
  EXPECT_EQ(base->activate().final_state, LifecycleStateId::Active) << base->lastError();
  EXPECT_EQ(thrust->configure().final_state, LifecycleStateId::Inactive) << thrust->lastError();
  EXPECT_EQ(thrust->activate().final_state, LifecycleStateId::Active) << thrust->lastError();
  Driver driver(est_ctx, options, record);
  Executor est_exec;
  est_exec.add(*base);
  est_exec.add(*thrust);
  est_exec.add(driver.node());
  SpinThread est_spin(est_exec);

  EXPECT_EQ(plant->configure().final_state, LifecycleStateId::Inactive) << plant->lastError();
  const bool matched = ironflight::testing::eventually([&] { return driver.matched(); }, std::chrono::seconds(20));
  EXPECT_TRUE(matched) << "driver endpoints did not match the plant and estimators";
  // The estimators' subscriptions match the plant's publishers at about the same time.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));

  const auto wall0 = std::chrono::steady_clock::now();
  EXPECT_EQ(plant->activate().final_state, LifecycleStateId::Active) << plant->lastError();
  auto& plant_node = static_cast<plant_node::PlantNode&>(*plant);
  const bool done = ironflight::testing::eventually(
      [&] { return driver.now() >= options.duration + 0.02 || !plant_node.loopError().empty(); },
      std::chrono::seconds(120));
  record.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  record.plant_error = plant_node.loopError();
  EXPECT_TRUE(done) << "simulation did not reach " << options.duration << " s";
  EXPECT_EQ(record.plant_error, "");
  plant->deactivate();
  record.simulated_seconds = static_cast<double>(plant_node.simulatedTimeNs()) * 1e-9;
  // Outputs of the last ticks are in flight: let them land.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  plant_exec.remove(*plant);
  est_exec.remove(driver.node());
  est_exec.remove(*thrust);
  est_exec.remove(*base);
  std::lock_guard<std::mutex> l(driver.mutex());
  return record;
}

ErrorStats baseError(const RunRecord& r, double from, double to, const BaseErrorFn& f) {
  ErrorStats s;
  double sum = 0.0;
  for (const auto& [stamp, e] : r.estimate) {
    const double t = static_cast<double>(stamp) * 1e-9;
    if (t < from || t > to) continue;
    auto it = r.truth.find(stamp);
    if (it == r.truth.end()) continue;
    const double err = f(e, it->second);
    sum += err * err;
    const double abs_err = std::isfinite(err) ? err : INFINITY;
    if (abs_err > s.max || s.samples == 0) {
      s.max = abs_err;
      s.max_time = t;
    }
    ++s.samples;
  }
  s.rms = s.samples > 0 ? std::sqrt(sum / s.samples) : NAN;
  return s;
}

ErrorStats thrustError(const RunRecord& r, int jet, double from, double to) {
  ErrorStats s;
  double sum = 0.0;
  const auto j = static_cast<std::size_t>(jet);
  for (const auto& [stamp, e] : r.thrust_estimate) {
    const double t = static_cast<double>(stamp) * 1e-9;
    if (t < from || t > to) continue;
    auto it = r.thrust_truth.find(stamp);
    if (it == r.thrust_truth.end()) continue;
    const double err = std::abs(e.thrust[j] - it->second.thrust[j]);
    sum += err * err;
    const double abs_err = std::isfinite(err) ? err : INFINITY;
    if (abs_err > s.max || s.samples == 0) {
      s.max = abs_err;
      s.max_time = t;
    }
    ++s.samples;
  }
  s.rms = s.samples > 0 ? std::sqrt(sum / s.samples) : NAN;
  return s;
}

double positionError(const BaseSample& e, const BaseSample& t) { return (e.position - t.position).norm(); }
double orientationErrorDeg(const BaseSample& e, const BaseSample& t) {
  return e.orientation.angularDistance(t.orientation) * 180.0 / M_PI;
}
double velocityError(const BaseSample& e, const BaseSample& t) {
  return (e.linear_velocity_base - t.linear_velocity_base).norm();
}

long healthCounter(const std::string& message, const std::string& key) {
  // Keys are matched after "(" or ", " so that "imu" does not match "imu rejected".
  for (const std::string lead : {"(", ", "}) {
    const std::string needle = lead + key + " ";
    const auto pos = message.find(needle);
    if (pos == std::string::npos) continue;
    return std::strtol(message.c_str() + pos + needle.size(), nullptr, 10);
  }
  return -1;
}

}  // namespace ironflight::estimation_closed_loop
