#include "ironflight/plant_node/plant_node.hpp"

#include "ironflight/jet_model/jets.hpp"

#include <geometry_msgs/msg/PoseStampedPubSubTypes.h>
#include <geometry_msgs/msg/TwistStampedPubSubTypes.h>
#include <geometry_msgs/msg/WrenchStampedPubSubTypes.h>
#include <ironflight_msgs/msg/FaultInjectionPubSubTypes.h>
#include <ironflight_msgs/msg/JetCommandPubSubTypes.h>
#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <ironflight_msgs/msg/TetherStatePubSubTypes.h>
#include <ironflight_msgs/msg/ThrustEstimatePubSubTypes.h>
#include <ironflight_msgs/srv/InjectFaultPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <sensor_msgs/msg/ImuPubSubTypes.h>
#include <sensor_msgs/msg/JointStatePubSubTypes.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>

#include "ironflight/framework/data_path.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/input_checks.hpp"
#include "ironflight/framework/lockstep.hpp"
#include "ironflight/framework/msg_conversions.hpp"
#include "ironflight/plant/plant.hpp"
#include "ironflight/plant/plant_parameters.hpp"
#include "ironflight/plant_node/fault_requests.hpp"

namespace ironflight::plant_node {

using namespace framework;
namespace fw = framework;

namespace {

// The size of the ironflight_msgs jet arrays (the IDL's), which is the robot's jet count.
constexpr std::size_t kMsgJets =
    std::tuple_size_v<std::decay_t<decltype(std::declval<ironflight_msgs::msg::JetTelemetry&>().rpm())>>;
static_assert(kMsgJets == jet_model::kJetCount, "ironflight_msgs jet arrays and jet_model::kJetCount disagree");

using ImuPST = sensor_msgs::msg::ImuPubSubType;
using OdomPST = nav_msgs::msg::OdometryPubSubType;
using WrenchPST = geometry_msgs::msg::WrenchStampedPubSubType;
using JointStatePST = sensor_msgs::msg::JointStatePubSubType;
using TelemetryPST = ironflight_msgs::msg::JetTelemetryPubSubType;
using TetherPST = ironflight_msgs::msg::TetherStatePubSubType;
using ThrustPST = ironflight_msgs::msg::ThrustEstimatePubSubType;
using PosePST = geometry_msgs::msg::PoseStampedPubSubType;
using TwistPST = geometry_msgs::msg::TwistStampedPubSubType;
using JetCommandPST = ironflight_msgs::msg::JetCommandPubSubType;
using FaultPST = ironflight_msgs::msg::FaultInjectionPubSubType;
using InjectReqPST = ironflight_msgs::srv::InjectFault_RequestPubSubType;
using InjectRespPST = ironflight_msgs::srv::InjectFault_ResponsePubSubType;

// Sensors: reliable, keep-last, deep enough that a lockstep consumer (which
// the plant waits for every tick) never loses a sample.
QosProfile sensorQos() { return QosProfile{}.reliable().keepLast(100); }
QosProfile commandQos() { return QosProfile{}.reliable().keepLast(10); }

std::int64_t secondsToNs(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

void setHeader(std_msgs::msg::Header& h, std::int64_t stamp_ns, const std::string& frame) {
  h.stamp(toTimeMsg(stamp_ns));
  h.frame_id(frame);
}

void diagonal(std::array<double, 9>& c, double variance) {
  c.fill(0.0);
  c[0] = c[4] = c[8] = variance;
}
void diagonal(std::array<double, 36>& c, double v_lin, double v_ang) {
  c.fill(0.0);
  for (int i = 0; i < 3; ++i) c[static_cast<std::size_t>(i * 7)] = v_lin;
  for (int i = 3; i < 6; ++i) c[static_cast<std::size_t>(i * 7)] = v_ang;
}

std::uint8_t telemetryState(plant::TurbineStatus s, double throttle_held) {
  switch (s) {
    case plant::TurbineStatus::Off: return ironflight_msgs::msg::JetTelemetry_Constants::STATE_OFF;
    case plant::TurbineStatus::Starting: return ironflight_msgs::msg::JetTelemetry_Constants::STATE_STARTING;
    case plant::TurbineStatus::Running:
      return throttle_held <= 0.5 ? ironflight_msgs::msg::JetTelemetry_Constants::STATE_IDLE
                                  : ironflight_msgs::msg::JetTelemetry_Constants::STATE_RUNNING;
    case plant::TurbineStatus::ShuttingDown: return ironflight_msgs::msg::JetTelemetry_Constants::STATE_STOPPING;
    case plant::TurbineStatus::Failed: return ironflight_msgs::msg::JetTelemetry_Constants::STATE_FAULT;
  }
  return ironflight_msgs::msg::JetTelemetry_Constants::STATE_FAULT;
}

// The base Node treats a "lockstep" parameter as "this node is a lockstep
// participant" (acks every /clock tick). For the plant, which is the
// coordinator, the parameter means "wait for the participants": it is taken
// out of the overrides before the base class sees it and declared here.
NodeOptions withoutLockstep(NodeOptions o) {
  o.lockstep = false;
  o.parameter_overrides.erase("lockstep");
  return o;
}
std::optional<ParameterSource> lockstepSource(const NodeOptions& o) {
  auto it = o.parameter_overrides.find("lockstep");
  if (it == o.parameter_overrides.end()) return std::nullopt;
  return it->second;
}

struct Settings {
  std::string model, plant_config;
  long seed = -1;
  double step = 0.0, tick = 0.001;
  bool lockstep = true;
  std::vector<std::string> participants;
  double lockstep_timeout = 10.0;
  LockstepTimeoutPolicy lockstep_on_timeout = LockstepTimeoutPolicy::Stop;
  bool lockstep_overlap = true;
  double real_time_factor = 1.0;
  double ground_truth_rate = 1000.0;
  double tether_rate = 100.0;
  std::string world_frame = "world";
  struct ScheduledFault {
    plant::FaultRequest request;
    std::string where;  // file:line of the entry
  };
  std::vector<ScheduledFault> faults;
};

// Latest inputs, written by subscription callbacks, consumed once per tick.
struct Inputs {
  std::optional<std::array<double, kMsgJets>> throttle;
  std::array<std::uint8_t, kMsgJets> turbine_command{};  // latest non-zero command per jet since last tick
  std::optional<std::pair<std::vector<std::string>, std::vector<double>>> joint_references;
};

}  // namespace

struct PlantNode::Impl {
  explicit Impl(PlantNode& n, std::optional<ParameterSource> ls) : node(n), lockstep_source(std::move(ls)) {}
  PlantNode& node;
  std::optional<ParameterSource> lockstep_source;
  std::optional<Settings> settings;  // read on configure

  // The plant; loop thread advances it, service/topic callbacks inject faults.
  mutable std::mutex plant_mutex;
  std::unique_ptr<plant::Plant> plant;
  std::vector<std::string> jet_names, joint_names;
  std::vector<std::string> known_joints_warned;
  Eigen::Vector3d tether_anchor = Eigen::Vector3d::Zero();

  // Endpoints. Subscriptions, the service and the coordinator are created in
  // the constructor and kept (a Node cannot drop entities); publishers are
  // recreated per configure and released on cleanup.
  std::unique_ptr<LockstepCoordinator> coordinator;
  std::shared_ptr<Subscription<JetCommandPST>> jet_command_sub;
  std::shared_ptr<Subscription<JointStatePST>> joint_reference_sub;
  std::shared_ptr<Subscription<FaultPST>> fault_sub;
  std::shared_ptr<Service<InjectReqPST, InjectRespPST>> inject_service;

  std::shared_ptr<Publisher<ImuPST>> imu_pub;
  std::shared_ptr<Publisher<OdomPST>> camera_pub;
  std::vector<std::shared_ptr<Publisher<WrenchPST>>> ft_pubs;
  std::shared_ptr<Publisher<JointStatePST>> joint_state_pub;
  std::shared_ptr<Publisher<TelemetryPST>> telemetry_pub;
  std::shared_ptr<Publisher<TetherPST>> tether_pub;
  std::shared_ptr<Publisher<OdomPST>> gt_base_pub;
  std::shared_ptr<Publisher<PosePST>> gt_com_pub;
  std::shared_ptr<Publisher<TwistPST>> gt_com_velocity_pub;
  std::shared_ptr<Publisher<ThrustPST>> gt_thrust_pub;
  std::shared_ptr<Publisher<JointStatePST>> gt_joint_pub;
  std::vector<std::shared_ptr<Publisher<WrenchPST>>> gt_contact_pubs;
  PublisherBase* last_publisher = nullptr;  // managed publishers are enabled in creation order

  std::mutex inputs_mutex;
  Inputs inputs;

  // Simulation loop.
  std::thread loop;
  std::atomic<bool> stop{false};
  std::int64_t tick_ns = 1000000;
  std::atomic<std::int64_t> t_ns{0};
  std::atomic<std::uint64_t> tick_index{0};
  std::uint64_t gt_period = 1, tether_period = 10;
  bool initial_truth_published = false;
  std::vector<double> previous_thrust;
  std::array<double, kMsgJets> rpm{};
  mutable std::mutex error_mutex;
  std::string loop_error;

  Settings declareParameters();
  void configure();
  void createPublishers();
  void createEntities(const NodeOptions& options);
  std::optional<std::string> construction_error;
  void releasePlant();
  void startLoop();
  void stopLoop();
  void run();
  void applyInputs();
  void publishSamples();
  void publishGroundTruth();
  std::string injectFault(const plant::FaultRequest& f, bool* accepted);
};

// ---- parameters ---------------------------------------------------------

Settings PlantNode::Impl::declareParameters() {
  Parameters& p = node.parameters();
  Settings s;
  s.model = p.declare<std::string>("model", "models/ironflight-mk3/ironflight_mk3.urdf",
                                   "URDF of the robot (\"\" = the urdf_file named by plant_config)");
  s.plant_config = p.declare<std::string>("plant_config", "models/ironflight-mk3/plant.yaml", "plant.yaml");
  s.seed = p.declare<long>("seed", -1, "noise/gust seed (-1 = plant_config's seed)", ParameterRange{-1, 4.0e18});
  s.step = p.declare<double>("step", 0.0, "physics step [s] (0 = plant_config's integration_step)",
                             ParameterRange{0.0, 0.01});
  s.tick = p.declare<double>("tick", 0.001, "lockstep tick [s]: /clock period, command and publication grid",
                             ParameterRange{1e-5, 0.1});
  const bool lockstep_default = lockstep_source ? convertParameter<bool>("lockstep", *lockstep_source) : true;
  s.lockstep =
      p.declare<bool>("lockstep", lockstep_default, "wait each tick for every lockstep_participants acknowledgement");
  s.participants = p.declare<std::vector<std::string>>(
      "lockstep_participants", {}, "fully qualified names of the nodes that must acknowledge each tick");
  s.lockstep_timeout =
      p.declare<double>("lockstep_timeout", 10.0,
                        "[s] a participant silent this long stops the loop (or is dropped, see lockstep_on_timeout)",
                        ParameterRange{0.1, 3600.0});
  const std::string on_timeout =
      p.declare<std::string>("lockstep_on_timeout", "stop",
                             "stop: a silent participant stops the loop; drop: it is dropped and the loop goes on");
  try {
    s.lockstep_on_timeout = parseLockstepTimeoutPolicy(on_timeout);
  } catch (const std::exception& e) {
    auto src = p.overrides().find("lockstep_on_timeout");
    throw ParameterError("parameter 'lockstep_on_timeout' (" + src->second.where() + "): " + e.what());
  }
  s.lockstep_overlap =
      p.declare<bool>("lockstep_overlap", true,
                      "run the participants that send the plant nothing on a second thread while the plant integrates, "
                      "where measured faster (same result; docs/architecture.md)");
  s.real_time_factor = p.declare<double>("real_time_factor", 1.0,
                                         "pace against the wall clock (simulated / wall); 0 = as fast as possible",
                                         ParameterRange{0.0, 1000.0});
  s.ground_truth_rate =
      p.declare<double>("ground_truth_rate", 1000.0, "[Hz] /ground_truth/* (at most 1/tick)", ParameterRange{0.1, 1e6});
  s.tether_rate = p.declare<double>("tether_rate", 100.0, "[Hz] /tether", ParameterRange{0.1, 1e6});
  s.world_frame = p.declare<std::string>("world_frame", "world", "frame_id of world-frame data");
  for (const auto& name : s.participants) validateNodeName(name.substr(name.rfind('/') + 1));

  // faults: a list of "target:kind:start[:duration[:magnitude]]" strings or
  // maps, read from the raw override to keep each entry's line.
  const auto& ov = p.overrides();
  auto it = ov.find("faults");
  bool all_strings = true;
  if (it != ov.end()) {
    const ParameterSource& src = it->second;
    if (!src.value.IsSequence())
      throw ParameterError("parameter 'faults' (" + src.where() +
                           "): expected a list of \"target:kind:start[:duration[:magnitude]]\" strings or maps");
    for (const auto& e : src.value) {
      ParameterSource one{e, src.file, static_cast<int>(e.Mark().line + 1)};
      all_strings = all_strings && e.IsScalar();
      try {
        s.faults.push_back({faultFromYaml(e), one.where()});
      } catch (const std::exception& ex) {
        throw ParameterError("parameter 'faults' (" + one.where() + "): " + ex.what());
      }
    }
  }
  // Listed as a string array when it is one (a list with maps stays an
  // override only: declare<string_array> would refuse the maps).
  if (all_strings)
    p.declare<std::vector<std::string>>("faults", {}, "scheduled faults \"target:kind:start[:duration[:magnitude]]\"");
  return s;
}

// ---- configure ----------------------------------------------------------

void PlantNode::Impl::configure() {
  const Settings& s = *settings;
  auto where = [&](const std::string& name) {
    auto it = node.parameters().overrides().find(name);
    return it == node.parameters().overrides().end() ? std::string() : " (" + it->second.where() + ")";
  };
  const std::string config = resolveDataPath(s.plant_config);
  if (!std::ifstream(config).good())
    throw std::runtime_error("parameter 'plant_config'" + where("plant_config") + ": cannot read '" + s.plant_config +
                             "'");
  plant::PlantParameters pp = plant::loadPlantParameters(config);
  if (!s.model.empty()) {
    const std::string urdf = resolveDataPath(s.model);
    if (!std::ifstream(urdf).good())
      throw std::runtime_error("parameter 'model'" + where("model") + ": cannot read URDF '" + s.model + "'");
    pp.urdf_file = urdf;
  }
  if (s.seed >= 0) pp.seed = static_cast<unsigned long long>(s.seed);
  if (s.step > 0.0) pp.integration_step = s.step;
  coordinator->setOverlap(s.lockstep_overlap);

  auto p = std::make_unique<plant::Plant>();
  try {
    p->initialize(pp);
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot build the plant from '" + pp.urdf_file + "' and '" + config + "': " + e.what());
  }
  for (const auto& f : s.faults) {
    try {
      p->injectFault(f.request);
    } catch (const std::exception& e) {
      throw std::runtime_error("parameter 'faults' (" + f.where + "): " + e.what());
    }
  }
  tick_ns = secondsToNs(s.tick);
  gt_period =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(1.0 / (s.ground_truth_rate * s.tick))));
  tether_period = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(1.0 / (s.tether_rate * s.tick))));
  jet_names = p->jetNames();
  joint_names = p->jointNames();
  if (!pp.cables.empty()) {
    const auto& c = pp.cables[0];
    const Eigen::Vector3d attach = p->framePose(c.attach_frame) * c.attach_offset;
    tether_anchor = c.anchor;
    if (c.anchor_above_attach) tether_anchor.head<2>() = attach.head<2>();
  }
  previous_thrust = p->groundTruth().thrust;
  rpm.fill(std::numeric_limits<double>::quiet_NaN());
  {
    std::lock_guard<std::mutex> lock(plant_mutex);
    plant = std::move(p);
  }
  t_ns = 0;
  tick_index = 0;
  initial_truth_published = false;
  {
    std::lock_guard<std::mutex> lock(inputs_mutex);
    inputs = Inputs{};
  }
  createPublishers();
}

void PlantNode::Impl::createPublishers() {
  const auto q = sensorQos();
  imu_pub = node.createPublisher<ImuPST>("/imu", q);
  camera_pub = node.createPublisher<OdomPST>("/camera/odom", q);
  ft_pubs.clear();
  for (const auto& j : jet_names) ft_pubs.push_back(node.createPublisher<WrenchPST>("/ft/" + j, q));
  joint_state_pub = node.createPublisher<JointStatePST>("/joint_states", q);
  telemetry_pub = node.createPublisher<TelemetryPST>("/jets/telemetry", q);
  tether_pub = node.createPublisher<TetherPST>("/tether", q);
  gt_base_pub = node.createPublisher<OdomPST>("/ground_truth/base", q);
  gt_com_pub = node.createPublisher<PosePST>("/ground_truth/com", q);
  gt_com_velocity_pub = node.createPublisher<TwistPST>("/ground_truth/com_velocity", q);
  gt_thrust_pub = node.createPublisher<ThrustPST>("/ground_truth/thrust", q);
  gt_joint_pub = node.createPublisher<JointStatePST>("/ground_truth/joint_states", q);
  gt_contact_pubs.clear();
  for (const auto& foot : plant->parameters().contact.feet)
    gt_contact_pubs.push_back(node.createPublisher<WrenchPST>("/ground_truth/contact/" + foot.name, q));
  last_publisher = gt_contact_pubs.empty() ? static_cast<PublisherBase*>(gt_joint_pub.get())
                                           : static_cast<PublisherBase*>(gt_contact_pubs.back().get());
}

// Every entity an executor runs is created here, in the constructor, before
// the node is added to an executor: creating one later (in on_configure, which
// the change_state service runs on an executor thread) would race with the
// executor's pass over the node's entity list. The lockstep settings are read
// here for the coordinator and declared (same values) at configure.
void PlantNode::Impl::createEntities(const NodeOptions& options) {
  bool lockstep = true;
  std::vector<std::string> participants;
  double timeout_s = 10.0;
  LockstepTimeoutPolicy on_timeout = LockstepTimeoutPolicy::Stop;
  try {
    if (lockstep_source) lockstep = convertParameter<bool>("lockstep", *lockstep_source);
    auto it = options.parameter_overrides.find("lockstep_participants");
    if (it != options.parameter_overrides.end())
      participants = convertParameter<std::vector<std::string>>("lockstep_participants", it->second);
    it = options.parameter_overrides.find("lockstep_timeout");
    if (it != options.parameter_overrides.end()) timeout_s = convertParameter<double>("lockstep_timeout", it->second);
    if (!(timeout_s >= 0.1 && timeout_s <= 3600.0)) timeout_s = 10.0;  // the declaration at configure reports it
    it = options.parameter_overrides.find("lockstep_on_timeout");
    if (it != options.parameter_overrides.end()) {
      try {
        on_timeout = parseLockstepTimeoutPolicy(convertParameter<std::string>("lockstep_on_timeout", it->second));
      } catch (const std::invalid_argument&) {
        // the declaration at configure reports it
      }
    }
  } catch (const std::exception& e) {
    construction_error = e.what();  // reported by configure
  }
  LockstepOptions lockstep_options;
  lockstep_options.ack_timeout = std::chrono::milliseconds(static_cast<std::int64_t>(timeout_s * 1000.0));
  lockstep_options.on_timeout = on_timeout;
  coordinator = std::make_unique<LockstepCoordinator>(node, lockstep ? participants : std::vector<std::string>{},
                                                      lockstep_options);
  // Commands are taken in the middleware's thread, as they arrive: in lockstep
  // every command of tick t is in when step(t) returns (a participant publishes
  // before it acknowledges, on the same channel; docs/architecture.md), and no
  // executor thread is woken per sample.
  jet_command_sub = node.createSubscription<JetCommandPST>(
      "/jets/command", commandQos(),
      [this](const ironflight_msgs::msg::JetCommand& m) {
        // As an ECU would: a command it cannot read changes nothing (its command-loss failsafe times it).
        requireFinite(m.throttle().begin(), m.throttle().end(), "throttle");
        for (auto c : m.turbine_command())
          requireEnumAtMost(c, ironflight_msgs::msg::JetCommand_Constants::TURBINE_STOP, "turbine_command");
        std::lock_guard<std::mutex> lock(inputs_mutex);
        std::array<double, kMsgJets> th{};
        for (std::size_t i = 0; i < kMsgJets; ++i) th[i] = m.throttle()[i];
        inputs.throttle = th;
        for (std::size_t i = 0; i < kMsgJets; ++i)
          if (m.turbine_command()[i] != ironflight_msgs::msg::JetCommand_Constants::TURBINE_NO_CHANGE)
            inputs.turbine_command[i] = m.turbine_command()[i];
      },
      CallbackThread::Middleware);
  joint_reference_sub = node.createSubscription<JointStatePST>(
      "/joint_references", commandQos(),
      [this](const sensor_msgs::msg::JointState& m) {
        requireSizeAtMost(m.name().size(), 256, "joint names");
        requireInput(m.position().size() == m.name().size(), "joint references: positions and names differ in number");
        requireFinite(m.position().begin(), m.position().end(), "joint reference");
        std::lock_guard<std::mutex> lock(inputs_mutex);
        inputs.joint_references = std::make_pair(m.name(), m.position());
      },
      CallbackThread::Middleware);
  fault_sub = node.createSubscription<FaultPST>(
      "/faults/inject", commandQos(), [this](const ironflight_msgs::msg::FaultInjection& m) {
        // A target naming a node ("/flight_controller") is a component's fault, not the plant's.
        if (!m.target().empty() && m.target()[0] == '/') return;
        bool accepted = false;
        std::string message;
        try {
          message = injectFault(faultFromMessage(m), &accepted);
        } catch (const std::exception& e) {
          message = e.what();
        }
        IRONFLIGHT_WARN(node) << "/faults/inject: " << (accepted ? "" : "refused: ") << message;
      });
  inject_service = node.createService<InjectReqPST, InjectRespPST>(
      "~/inject_fault",
      [this](const ironflight_msgs::srv::InjectFault_Request& req, ironflight_msgs::srv::InjectFault_Response& resp) {
        bool accepted = false;
        std::string message;
        try {
          message = injectFault(faultFromMessage(req.fault()), &accepted);
        } catch (const std::exception& e) {
          message = e.what();
        }
        resp.accepted(accepted);
        resp.message(message);
      });
}

std::string PlantNode::Impl::injectFault(const plant::FaultRequest& f, bool* accepted) {
  std::lock_guard<std::mutex> lock(plant_mutex);
  *accepted = false;
  if (!plant) return "the plant is not configured";
  plant->injectFault(f);  // validates target/kind; throws std::invalid_argument
  *accepted = true;
  std::string note;
  if (f.start_time < plant->time())
    note = " (start is in the past: applies from now, t = " + std::to_string(plant->time()) + " s)";
  return "scheduled " + describe(f) + note;
}

void PlantNode::Impl::releasePlant() {
  stopLoop();
  std::lock_guard<std::mutex> lock(plant_mutex);
  plant.reset();
  imu_pub.reset();
  camera_pub.reset();
  ft_pubs.clear();
  joint_state_pub.reset();
  telemetry_pub.reset();
  tether_pub.reset();
  gt_base_pub.reset();
  gt_com_pub.reset();
  gt_com_velocity_pub.reset();
  gt_thrust_pub.reset();
  gt_joint_pub.reset();
  gt_contact_pubs.clear();
  last_publisher = nullptr;
}

// ---- loop -----------------------------------------------------------------

void PlantNode::Impl::startLoop() {
  stopLoop();
  {
    std::lock_guard<std::mutex> lock(error_mutex);
    loop_error.clear();
  }
  stop = false;
  loop = std::thread([this] { run(); });
}

void PlantNode::Impl::stopLoop() {
  stop = true;
  if (loop.joinable()) loop.join();
  if (coordinator) coordinator->stopDriving();  // the components' executors run them without ticks
}

void PlantNode::Impl::applyInputs() {
  Inputs in;
  {
    std::lock_guard<std::mutex> lock(inputs_mutex);
    in = inputs;
    inputs.throttle.reset();
    inputs.turbine_command.fill(0);
    inputs.joint_references.reset();
  }
  const std::size_t n = std::min(kMsgJets, jet_names.size());
  const plant::GroundTruth* truth = nullptr;
  std::optional<plant::GroundTruth> gt;
  if (in.throttle) {
    std::vector<double> th(jet_names.size(), 0.0);
    gt = plant->groundTruth();
    truth = &*gt;
    for (std::size_t i = 0; i < jet_names.size(); ++i) th[i] = i < n ? (*in.throttle)[i] : 0.0;
    try {
      plant->setThrottleCommands(th);
    } catch (const std::exception& e) {
      IRONFLIGHT_WARN(node) << "/jets/command ignored: " << e.what();
    }
  }
  bool any_power = false;
  for (std::size_t i = 0; i < n; ++i) any_power = any_power || in.turbine_command[i] != 0;
  if (any_power) {
    if (!truth) {
      gt = plant->groundTruth();
      truth = &*gt;
    }
    // "No change" must keep each turbine as it is: on for a starting/running
    // one, off otherwise (setJetPower(true) would restart a stopping turbine).
    std::vector<bool> on(jet_names.size());
    for (std::size_t i = 0; i < jet_names.size(); ++i) {
      const auto st = truth->turbine_status[i];
      on[i] = st == plant::TurbineStatus::Starting || st == plant::TurbineStatus::Running;
      if (i < n && in.turbine_command[i] == ironflight_msgs::msg::JetCommand_Constants::TURBINE_START) on[i] = true;
      if (i < n && in.turbine_command[i] == ironflight_msgs::msg::JetCommand_Constants::TURBINE_STOP) on[i] = false;
    }
    plant->setJetPower(on);
  }
  if (in.joint_references) {
    auto& [names, positions] = *in.joint_references;
    try {
      if (names.empty()) {
        plant->setJointReferences(positions);
      } else {
        if (names.size() != positions.size()) throw std::invalid_argument("names and positions differ in size");
        std::vector<std::string> known;
        std::vector<double> values;
        for (std::size_t k = 0; k < names.size(); ++k) {
          if (std::find(joint_names.begin(), joint_names.end(), names[k]) != joint_names.end()) {
            known.push_back(names[k]);
            values.push_back(positions[k]);
          } else if (std::find(known_joints_warned.begin(), known_joints_warned.end(), names[k]) ==
                     known_joints_warned.end()) {
            known_joints_warned.push_back(names[k]);
            IRONFLIGHT_WARN(node) << "/joint_references: no controlled joint '" << names[k] << "' (ignored)";
          }
        }
        plant->setJointReferences(known, values);
      }
    } catch (const std::exception& e) {
      IRONFLIGHT_WARN(node) << "/joint_references ignored: " << e.what();
    }
  }
}

void PlantNode::Impl::publishSamples() {
  const auto& sp = plant->parameters().sensors;
  const std::string& world = settings->world_frame;
  for (const auto& s : plant->takeImuSamples()) {
    sensor_msgs::msg::Imu m;
    setHeader(m.header(), secondsToNs(s.stamp), sp.imu.frame);
    m.orientation(toQuaternionMsg(s.orientation));
    m.angular_velocity(toVector3Msg(s.angular_velocity));
    m.linear_acceleration(toVector3Msg(s.linear_acceleration));
    diagonal(m.orientation_covariance(), sp.imu.orientation_std * sp.imu.orientation_std);
    diagonal(m.angular_velocity_covariance(), sp.imu.gyro.white_std * sp.imu.gyro.white_std);
    diagonal(m.linear_acceleration_covariance(), sp.imu.accelerometer.white_std * sp.imu.accelerometer.white_std);
    imu_pub->publish(m);
  }
  for (const auto& s : plant->takeCameraSamples()) {
    nav_msgs::msg::Odometry m;
    setHeader(m.header(), secondsToNs(s.stamp), world);
    m.child_frame_id(sp.camera.frame);
    m.pose().pose().position(toPointMsg(s.position));
    m.pose().pose().orientation(toQuaternionMsg(s.orientation));
    // ROS convention: the twist is expressed in child_frame_id.
    const Eigen::Matrix3d Rt = s.orientation.toRotationMatrix().transpose();
    m.twist().twist().linear(toVector3Msg(Rt * s.linear_velocity));
    m.twist().twist().angular(toVector3Msg(Rt * s.angular_velocity));
    diagonal(m.pose().covariance(), sp.camera.position_std * sp.camera.position_std,
             sp.camera.orientation_std * sp.camera.orientation_std);
    diagonal(m.twist().covariance(), sp.camera.linear_velocity_std * sp.camera.linear_velocity_std,
             sp.camera.angular_velocity_std * sp.camera.angular_velocity_std);
    camera_pub->publish(m);
  }
  const auto& jets = plant->parameters().jets.jets;
  for (const auto& s : plant->takeFtSamples()) {
    const auto j = static_cast<std::size_t>(s.jet);
    if (j >= ft_pubs.size()) continue;
    geometry_msgs::msg::WrenchStamped m;
    setHeader(m.header(), secondsToNs(s.stamp), jets[j].ft_frame.empty() ? jets[j].frame : jets[j].ft_frame);
    m.wrench().force(toVector3Msg(s.wrench.head<3>()));
    m.wrench().torque(toVector3Msg(s.wrench.tail<3>()));
    ft_pubs[j]->publish(m);
  }
  for (const auto& s : plant->takeJointStateSamples()) {
    sensor_msgs::msg::JointState m;
    setHeader(m.header(), secondsToNs(s.stamp), "");
    m.name(joint_names);
    m.position(s.position);
    m.velocity(s.velocity);
    m.effort(s.effort);
    joint_state_pub->publish(m);
  }
  // Telemetry goes out with each batch of RPM samples (the ECU's rate);
  // a jet whose RPM sample is missing from the batch reports NaN.
  const auto rpm_samples = plant->takeRpmSamples();
  if (!rpm_samples.empty()) {
    const plant::GroundTruth gt = plant->groundTruth();
    double stamp = 0.0;
    rpm.fill(std::numeric_limits<double>::quiet_NaN());
    for (const auto& s : rpm_samples) {
      if (static_cast<std::size_t>(s.jet) < kMsgJets) rpm[static_cast<std::size_t>(s.jet)] = s.krpm * 1000.0;
      stamp = std::max(stamp, s.stamp);
    }
    ironflight_msgs::msg::JetTelemetry m;
    setHeader(m.header(), secondsToNs(stamp), "");
    for (std::size_t i = 0; i < std::min(kMsgJets, jet_names.size()); ++i) {
      m.state()[i] = telemetryState(gt.turbine_status[i], gt.throttle[i]);
      m.throttle()[i] = gt.throttle[i];
      m.rpm()[i] = rpm[i];
      m.thrust_measured()[i] = 0.0;
      m.thrust_measured_valid()[i] = false;
      m.fault_code()[i] = gt.turbine_status[i] == plant::TurbineStatus::Failed ? 1 : 0;
    }
    telemetry_pub->publish(m);
  }
}

void PlantNode::Impl::publishGroundTruth() {
  const plant::GroundTruth gt = plant->groundTruth();
  const std::int64_t now = t_ns.load();
  const std::uint64_t k = tick_index.load();
  // Thrust rate: backward difference over one tick (the plant does not expose
  // the turbine model's internal thrust rate); kept every tick.
  std::vector<double> rate(gt.thrust.size(), 0.0);
  const double dt = static_cast<double>(tick_ns) * 1e-9;
  if (k > 0)
    for (std::size_t i = 0; i < gt.thrust.size() && i < previous_thrust.size(); ++i)
      rate[i] = (gt.thrust[i] - previous_thrust[i]) / dt;
  previous_thrust = gt.thrust;

  if (k % tether_period == 0 && !gt.cable_tension.empty()) {
    const auto& c = plant->parameters().cables[0];
    const Eigen::Vector3d attach = plant->framePose(c.attach_frame) * c.attach_offset;
    const double distance = (tether_anchor - attach).norm();
    ironflight_msgs::msg::TetherState m;
    setHeader(m.header(), now, settings->world_frame);
    m.tension(gt.cable_tension[0]);
    m.length(distance - gt.cable_stretch[0]);  // rope paid out = rest length
    m.taut(gt.cable_tension[0] > 0.0);
    tether_pub->publish(m);
  }
  if (k % gt_period != 0) return;
  const std::string& world = settings->world_frame;
  {
    nav_msgs::msg::Odometry m;
    setHeader(m.header(), now, world);
    m.child_frame_id(plant->parameters().root_link);
    m.pose().pose().position(toPointMsg(gt.base_position));
    m.pose().pose().orientation(toQuaternionMsg(gt.base_orientation));
    const Eigen::Matrix3d Rt = gt.base_orientation.toRotationMatrix().transpose();
    m.twist().twist().linear(toVector3Msg(Rt * gt.base_linear_velocity));
    m.twist().twist().angular(toVector3Msg(Rt * gt.base_angular_velocity));
    gt_base_pub->publish(m);
  }
  {
    geometry_msgs::msg::PoseStamped m;
    setHeader(m.header(), now, world);
    m.pose().position(toPointMsg(gt.com_position));
    gt_com_pub->publish(m);
    geometry_msgs::msg::TwistStamped v;
    setHeader(v.header(), now, world);
    v.twist().linear(toVector3Msg(gt.com_velocity));
    gt_com_velocity_pub->publish(v);
  }
  {
    ironflight_msgs::msg::ThrustEstimate m;
    setHeader(m.header(), now, "");
    for (std::size_t i = 0; i < std::min(kMsgJets, gt.thrust.size()); ++i) {
      m.thrust()[i] = gt.thrust[i];
      m.thrust_rate()[i] = rate[i];
      m.health()[i] = gt.turbine_status[i] == plant::TurbineStatus::Failed
                          ? ironflight_msgs::msg::ThrustEstimate_Constants::HEALTH_FAILED
                          : ironflight_msgs::msg::ThrustEstimate_Constants::HEALTH_OK;
    }
    gt_thrust_pub->publish(m);
  }
  {
    sensor_msgs::msg::JointState m;
    setHeader(m.header(), now, "");
    m.name(joint_names);
    m.position(gt.joint_position);
    m.velocity(gt.joint_velocity);
    m.effort(gt.joint_torque);
    gt_joint_pub->publish(m);
  }
  for (std::size_t f = 0; f < gt.feet.size() && f < gt_contact_pubs.size(); ++f) {
    geometry_msgs::msg::WrenchStamped m;
    setHeader(m.header(), now, world);
    m.wrench().force(toVector3Msg(gt.feet[f].force));
    m.wrench().torque(toVector3Msg(gt.feet[f].torque));
    gt_contact_pubs[f]->publish(m);
  }
}

void PlantNode::Impl::run() {
  // Managed publishers are enabled right after on_activate returns.
  while (!stop && !(last_publisher && last_publisher->enabled()))
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  const double rtf = settings->real_time_factor;
  const auto wall0 = std::chrono::steady_clock::now();
  const std::int64_t sim0 = t_ns.load();
  if (!stop && !initial_truth_published) {
    std::lock_guard<std::mutex> lock(plant_mutex);
    publishGroundTruth();
    initial_truth_published = true;
  }
  while (!stop) {
    try {
      coordinator->step(t_ns.load());
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(error_mutex);
      loop_error = e.what();
      IRONFLIGHT_ERROR(node) << "simulation stopped: " << e.what();
      return;
    }
    try {
      std::lock_guard<std::mutex> lock(plant_mutex);
      applyInputs();
      plant->advance(static_cast<double>(tick_ns) * 1e-9);
      tick_index = tick_index.load() + 1;
      t_ns = static_cast<std::int64_t>(tick_index.load()) * tick_ns;
      publishSamples();
      publishGroundTruth();
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(error_mutex);
      loop_error = e.what();
      IRONFLIGHT_ERROR(node) << "simulation stopped: " << e.what();
      return;
    }
    if (rtf > 0.0) {
      const auto due =
          wall0 + std::chrono::nanoseconds(static_cast<std::int64_t>(static_cast<double>(t_ns.load() - sim0) / rtf));
      std::this_thread::sleep_until(due);
    }
  }
}

// ---- PlantNode ----------------------------------------------------------------

PlantNode::PlantNode(Context& context, const std::string& name, const NodeOptions& options)
    : LifecycleNode(context, name, withoutLockstep(options)),
      impl_(std::make_unique<Impl>(*this, lockstepSource(options))) {
  impl_->createEntities(options);
}

PlantNode::~PlantNode() { impl_->stopLoop(); }

std::int64_t PlantNode::simulatedTimeNs() const { return impl_->t_ns.load(); }
std::uint64_t PlantNode::ticks() const { return impl_->tick_index.load(); }
std::string PlantNode::loopError() const {
  std::lock_guard<std::mutex> lock(impl_->error_mutex);
  return impl_->loop_error;
}
std::vector<std::string> PlantNode::lostParticipants() const { return impl_->coordinator->lostParticipants(); }
std::vector<LockstepLoss> PlantNode::lockstepLosses() const { return impl_->coordinator->losses(); }

CallbackResult PlantNode::on_configure(LifecycleStateId) {
  try {
    if (impl_->construction_error) throw std::runtime_error(*impl_->construction_error);
    // Declared on the first configure, re-read on every later one: a value set since (ros2 param set) applies now.
    impl_->settings = impl_->declareParameters();
    impl_->configure();
  } catch (const std::exception& e) {
    impl_->releasePlant();
    setError(std::string("plant: ") + e.what());
    IRONFLIGHT_ERROR(*this) << "configure failed: " << e.what();
    return CallbackResult::Failure;
  }
  return CallbackResult::Success;
}

CallbackResult PlantNode::on_activate(LifecycleStateId) {
  impl_->startLoop();
  return CallbackResult::Success;
}

CallbackResult PlantNode::on_deactivate(LifecycleStateId) {
  impl_->stopLoop();
  return CallbackResult::Success;
}

CallbackResult PlantNode::on_cleanup(LifecycleStateId) {
  impl_->releasePlant();
  return CallbackResult::Success;
}

CallbackResult PlantNode::on_shutdown(LifecycleStateId) {
  impl_->releasePlant();
  return CallbackResult::Success;
}

CallbackResult PlantNode::on_error(LifecycleStateId) {
  impl_->releasePlant();
  return CallbackResult::Success;
}

void registerComponents() {
  ComponentRegistry::instance().add<PlantNode>(
      "ironflight/Plant",
      "Simbody plant + lockstep coordinator: /clock, sensors (/imu, /camera/odom, /ft/*, /joint_states, "
      "/jets/telemetry, /tether), /ground_truth/*; commands /jets/command, /joint_references; faults");
}

}  // namespace ironflight::plant_node
