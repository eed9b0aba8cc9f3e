#include "fault_rig.hpp"

#include "closed_loop_flight.hpp"

#include <geometry_msgs/msg/PoseStampedPubSubTypes.h>
#include <ironflight_msgs/msg/FaultInjectionPubSubTypes.h>
#include <ironflight_msgs/msg/FlightReferencePubSubTypes.h>
#include <ironflight_msgs/msg/HeartbeatPubSubTypes.h>
#include <ironflight_msgs/msg/JetCommandPubSubTypes.h>
#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyEventPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyStatusPubSubTypes.h>
#include <ironflight_msgs/msg/TetherStatePubSubTypes.h>
#include <ironflight_msgs/srv/InjectFaultPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "ironflight/base_estimator_node/base_estimator_node.hpp"
#include "ironflight/flight_controller_node/flight_controller_node.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/launch_config.hpp"
#include "ironflight/framework/msg_conversions.hpp"
#include "ironflight/jet_control_node/jet_control_node.hpp"
#include "ironflight/plant_node/plant_node.hpp"
#include "ironflight/safety/safety_rules.hpp"
#include "ironflight/safety_supervisor/safety_supervisor_node.hpp"
#include "ironflight/testing/dds_test_support.hpp"
#include "ironflight/thrust_estimator_node/thrust_estimator_node.hpp"

namespace ironflight::fault_injection {

using namespace framework;
namespace msg = ::ironflight_msgs::msg;
namespace Ref = msg::FlightReference_Constants;
namespace Tel = msg::JetTelemetry_Constants;
namespace Status = msg::SafetyStatus_Constants;

const char* toString(Phase p) {
  switch (p) {
    case Phase::Takeoff: return "alpha ramp";
    case Phase::Hover: return "hover";
    case Phase::Square: return "square";
  }
  return "?";
}

const char* toString(EndState e) {
  switch (e) {
    case EndState::JetsOff: return "jets off";
    case EndState::Safe: return "jets off or landing";
    case EndState::Flying: return "flying";
  }
  return "?";
}

namespace {

const char* actionName(std::uint8_t a) {
  switch (a) {
    case Status::ACTION_NONE: return "none";
    case Status::ACTION_WARN: return "warn";
    case Status::ACTION_HOLD: return "hold";
    case Status::ACTION_LAND: return "land";
    case Status::ACTION_JETS_SHUTDOWN: return "jets_shutdown";
  }
  return "?";
}

std::string joined(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

std::string fixed(double v, int digits) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << v;
  return o.str();
}

using closed_loop::sourceDir;

// "thrust_mismatch" matches "thrust_mismatch[2]"; "jet_fault[0]" only itself.
bool ruleMatches(const std::string& fired, const std::string& expected) {
  if (fired == expected) return true;
  return expected.find('[') == std::string::npos && fired.rfind(expected + "[", 0) == 0;
}

struct StatusChange {
  double t;
  std::uint8_t action;
  std::vector<std::string> rules;
  std::string message;
};

// Listens to the flight (not a lockstep participant).
struct Observer {
  explicit Observer(Context& ctx) : node(ctx, "fault_observer") {
    // IRONFLIGHT_FAULT_TRACE=<file>: ground-truth base and rope tension per sample (debugging a cell).
    if (const char* t = std::getenv("IRONFLIGHT_FAULT_TRACE")) trace.open(t);
    const auto q = QosProfile{}.reliable().keepLast(1000);
    ref_sub = node.createSubscription<msg::FlightReferencePubSubType>(
        "/flight/reference", q, [this](const msg::FlightReference& m) {
          std::lock_guard<std::mutex> lock(mutex);
          const double t = toSeconds(m.header().stamp());
          if (m.phase() == Ref::PHASE_TAKEOFF && takeoff_start < 0) takeoff_start = t;
          if (m.phase() != phase) phases.push_back({t, m.phase()});
          phase = m.phase();
        });
    status_sub =
        node.createSubscription<msg::SafetyStatusPubSubType>("/safety/status", q, [this](const msg::SafetyStatus& m) {
          std::lock_guard<std::mutex> lock(mutex);
          const double t = toSeconds(m.header().stamp());
          last_status = std::max(last_status, t);
          if (m.action() != action) changes.push_back({t, m.action(), m.fired_rules(), m.message()});
          action = m.action();
        });
    event_sub =
        node.createSubscription<msg::SafetyEventPubSubType>("/safety/events", q, [this](const msg::SafetyEvent& e) {
          std::lock_guard<std::mutex> lock(mutex);
          if (e.header().frame_id() != "fired") return;
          fired.push_back({toSeconds(e.header().stamp()), e.rule()});
          if (e.action() == Status::ACTION_WARN) warnings.push_back({toSeconds(e.header().stamp()), e.rule()});
        });
    telemetry_sub =
        node.createSubscription<msg::JetTelemetryPubSubType>("/jets/telemetry", q, [this](const msg::JetTelemetry& m) {
          std::lock_guard<std::mutex> lock(mutex);
          for (std::size_t i = 0; i < 4; ++i) jet_state[i] = m.state()[i];
          telemetry_stamp = toSeconds(m.header().stamp());
          telemetry.push_back({telemetry_stamp, jet_state});
          if (trace) {
            trace << "telemetry " << telemetry_stamp;
            for (std::size_t i = 0; i < 4; ++i) trace << " " << m.throttle()[i];
            trace << "\n";
          }
        });
    command_sub =
        node.createSubscription<msg::JetCommandPubSubType>("/jets/command", q, [this](const msg::JetCommand& m) {
          bool all_stop = true;
          for (std::size_t i = 0; i < 4; ++i)
            all_stop = all_stop && m.turbine_command()[i] == msg::JetCommand_Constants::TURBINE_STOP;
          std::lock_guard<std::mutex> lock(mutex);
          if (all_stop && first_all_stop < 0) first_all_stop = toSeconds(m.header().stamp());
          if (trace) {
            trace << "command " << toSeconds(m.header().stamp());
            for (std::size_t i = 0; i < 4; ++i) trace << " " << m.throttle()[i];
            trace << "\n";
          }
        });
    base_sub = node.createSubscription<nav_msgs::msg::OdometryPubSubType>(
        "/ground_truth/base", q, [this](const nav_msgs::msg::Odometry& m) {
          const auto& p = m.pose().pose().position();
          std::lock_guard<std::mutex> lock(mutex);
          const double horizontal = std::hypot(p.x() - crane_x, p.y() - crane_y);
          base.push_back({toSeconds(m.header().stamp()), horizontal, p.z()});
          max_horizontal = std::max(max_horizontal, horizontal);
          if (left_envelope < 0 && (horizontal > envelope_radius || p.z() > envelope_ceiling))
            left_envelope = toSeconds(m.header().stamp());
          if (trace)
            trace << "base " << toSeconds(m.header().stamp()) << " " << p.x() << " " << p.y() << " " << p.z() << "\n";
          max_height = std::max(max_height, p.z());
        });
    tether_sub = node.createSubscription<msg::TetherStatePubSubType>("/tether", q, [this](const msg::TetherState& m) {
      std::lock_guard<std::mutex> lock(mutex);
      max_tension = std::max(max_tension, m.tension());
      tension.push_back({toSeconds(m.header().stamp()), m.tension()});
      if (trace) trace << "tether " << toSeconds(m.header().stamp()) << " " << m.tension() << "\n";
    });
    inject = node.createClient<ironflight_msgs::srv::InjectFault_RequestPubSubType,
                               ironflight_msgs::srv::InjectFault_ResponsePubSubType>("/plant/inject_fault");
    component_fault = node.createPublisher<ironflight_msgs::msg::FaultInjectionPubSubType>(
        "/faults/inject", QosProfile{}.reliable().keepLast(10));
  }
  bool allDown() const { return allDown(jet_state); }
  static bool allDown(const std::array<std::uint8_t, 4>& states) {
    for (auto s : states)
      if (s != Tel::STATE_OFF && s != Tel::STATE_STOPPING && s != Tel::STATE_FAULT) return false;
    return true;
  }
  // The same, from the stamped history, at simulated time t.
  bool allDownAt(double t) const {
    const std::array<std::uint8_t, 4>* at = nullptr;
    for (const auto& [stamp, states] : telemetry)
      if (stamp <= t + 1e-9) at = &states;
    return at && allDown(*at);
  }
  bool landingAt(double t) const {
    std::uint8_t a = Status::ACTION_NONE, ph = 255;
    for (const auto& c : changes)
      if (c.t <= t + 1e-9) a = c.action;
    for (const auto& [stamp, p] : phases)
      if (stamp <= t + 1e-9) ph = p;
    return a == Status::ACTION_LAND &&
           (ph == Ref::PHASE_DESCENT || ph == Ref::PHASE_LANDING || ph == Ref::PHASE_LANDED);
  }
  bool allLit() const {
    for (auto s : jet_state)
      if (s != Tel::STATE_IDLE && s != Tel::STATE_RUNNING) return false;
    return true;
  }
  // The supervisor asked to land and the reference descends, lands or has landed.
  bool landing() const {
    return action == Status::ACTION_LAND &&
           (phase == Ref::PHASE_DESCENT || phase == Ref::PHASE_LANDING || phase == Ref::PHASE_LANDED);
  }
  // A warning is advisory (the robot flies on): not an action.
  const StatusChange* firstAction() const {
    for (const auto& c : changes)
      if (c.action != Status::ACTION_NONE && c.action != Status::ACTION_WARN) return &c;
    return nullptr;
  }
  // The supervisor's first action, or jet control's own shutdown of all four
  // jets before any (the dead-man, when the supervisor is gone): time, or -1.
  double firstResponse() const {
    const StatusChange* a = firstAction();
    if (a && (first_all_stop < 0 || a->t <= first_all_stop)) return a->t;
    return first_all_stop;
  }

  Node node;
  std::mutex mutex;
  std::ofstream trace;
  double crane_x = 0.0, crane_y = 0.0;
  double takeoff_start = -1.0;
  std::uint8_t phase = 255;
  std::vector<std::pair<double, std::uint8_t>> phases;
  std::uint8_t action = Status::ACTION_NONE;
  double last_status = -1.0;
  std::vector<StatusChange> changes;
  std::vector<std::pair<double, std::string>> fired;
  std::vector<std::pair<double, std::string>> warnings;  // the warn-level ones
  std::array<std::uint8_t, 4> jet_state{};
  double telemetry_stamp = -1.0;
  double first_all_stop = -1.0;
  double max_horizontal = 0.0, max_height = -1e9, max_tension = 0.0;
  // Stamped samples, to judge the run up to the simulated time its end was decided (decidedStopTime): the rig polls
  // on the wall clock, so how far past that time the run went before it stopped depends on the machine.
  std::vector<std::array<double, 3>> base;  // t, horizontal distance from the crane axis, height
  std::vector<std::pair<double, double>> tension;
  std::vector<std::pair<double, std::array<std::uint8_t, 4>>> telemetry;
  // The tether envelope (the supervisor's crane_distance and altitude_ceiling
  // thresholds) and when the ground-truth base first left it (-1: never).
  double envelope_radius = safety::SafetyParameters{}.crane_distance.threshold;
  double envelope_ceiling = safety::SafetyParameters{}.altitude_ceiling.threshold;
  double left_envelope = -1.0;
  std::shared_ptr<SubscriptionBase> ref_sub, status_sub, event_sub, telemetry_sub, command_sub, base_sub, tether_sub;
  std::shared_ptr<
      Client<ironflight_msgs::srv::InjectFault_RequestPubSubType, ironflight_msgs::srv::InjectFault_ResponsePubSubType>>
      inject;
  std::shared_ptr<Publisher<ironflight_msgs::msg::FaultInjectionPubSubType>> component_fault;
};

// A component of the stack with its own single-threaded executor.
struct Component {
  std::string name;
  std::unique_ptr<LifecycleNode> node;
  std::unique_ptr<Executor> exec;
  std::unique_ptr<ironflight::testing::SpinThread> spin;
  void stop() {
    spin.reset();
    exec.reset();
  }
};

// The lockstep participant that runs node faults at their tick, and beats for
// the operator as the launcher's lifecycle manager does (every 100 ms,
// simulated here, so the cells repeat) until operator_until_ns.
struct RigNode {
  explicit RigNode(Context& ctx) : node(ctx, "fault_rig", options()) {
    operator_heartbeat = node.createPublisher<ironflight_msgs::msg::HeartbeatPubSubType>(
        "/heartbeat", QosProfile::defaults().bestEffort());
    timer = node.createTimer(std::chrono::milliseconds(1), [this] {
      const std::int64_t now = node.clock().nowNs();
      if (now >= next_beat_ns && now < operator_until_ns.load()) {
        next_beat_ns = now + 100000000;
        ironflight_msgs::msg::Heartbeat h;
        h.header().stamp(toTimeMsg(now));
        h.node_name(safety::SafetyParameters{}.operator_nodes.front());
        h.sequence_number(++beats);
        operator_heartbeat->publish(h);
      }
      std::function<void()> action;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (!pending || node.clock().nowNs() < at_ns) return;
        action = std::move(pending);
        pending = nullptr;
      }
      done_at_ns = node.clock().nowNs();
      action();
      done = true;
    });
  }
  static NodeOptions options() {
    NodeOptions o;
    o.lockstep = true;
    return o;
  }
  void schedule(std::int64_t t_ns, std::function<void()> a) {
    std::lock_guard<std::mutex> lock(mutex);
    at_ns = t_ns;
    pending = std::move(a);
  }
  Node node;
  std::shared_ptr<Publisher<ironflight_msgs::msg::HeartbeatPubSubType>> operator_heartbeat;
  std::int64_t next_beat_ns = 0;
  std::uint64_t beats = 0;
  std::atomic<std::int64_t> operator_until_ns{std::numeric_limits<std::int64_t>::max()};
  std::shared_ptr<Timer> timer;
  std::mutex mutex;
  std::int64_t at_ns = 0;
  std::function<void()> pending;
  std::atomic<bool> done{false};
  std::atomic<std::int64_t> done_at_ns{-1};
};

double fcParameter(const LaunchConfig& config, const std::string& key, double fallback) {
  for (const auto& cc : config.components) {
    if (cc.type != "ironflight/FlightController") continue;
    const auto it = cc.parameters.find(key);
    if (it != cc.parameters.end()) return it->second.value.as<double>();
  }
  return fallback;
}

void setParameter(ComponentConfig& cc, const std::string& key, const YAML::Node& value) {
  cc.parameters[key] = ParameterSource{value, "", 0};
}

}  // namespace

std::string describe(const FaultSpec& f) {
  std::ostringstream o;
  switch (f.type) {
    case FaultType::Plant:
      o << f.target << ":" << f.kind;
      if (f.duration > 0) o << " for " << f.duration << " s";
      if (f.magnitude != 0) o << " (" << f.magnitude << ")";
      break;
    case FaultType::Stall: o << f.node << " stalled"; break;
    case FaultType::Crash: o << f.node << " destroyed"; break;
    case FaultType::Deactivate: o << f.node << " deactivated"; break;
    case FaultType::Component: o << f.node << ":" << f.kind; break;
    case FaultType::OperatorLost: o << "operator heartbeat lost"; break;
    case FaultType::Nominal: o << "no fault"; break;
    case FaultType::None: o << "not expressible: " << f.why_not; break;
  }
  return o.str();
}

namespace {

// Wall time since the scenario started.
struct WallClock {
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); }
};

// ---------------------------------------------------------------------------
// Setting up the stack: the launch config as the cell flies it, the nodes and
// their executors, the lifecycle sequence.

// The short mission has no square (square_side 0): a square cell flies one,
// 0.5 m on a side with 4 s legs (the flight controller's own square test,
// docs/flight_controller.md); the other cells fly the config as it is.
void addSquareIfMissing(const Scenario& s, LaunchConfig& config) {
  if (s.phase == Phase::Square && fcParameter(config, "square_side", 0.5) <= 0.0)
    for (auto& cc : config.components)
      if (cc.type == "ironflight/FlightController") {
        setParameter(cc, "square_side", YAML::Node(0.5));
        setParameter(cc, "square_leg_duration", YAML::Node(4.0));
      }
}

// Phase start relative to the take-off start (the first PHASE_TAKEOFF reference) [s],
// from the flight controller's durations; none if the mission has no square.
std::optional<double> phaseOffset(Phase phase, const LaunchConfig& config) {
  const double takeoff = fcParameter(config, "takeoff_duration", 25.0);
  const double climb = fcParameter(config, "climb_duration", 10.0);
  const double square_side = fcParameter(config, "square_side", 0.5);
  const double square = square_side > 0.0 ? 4.0 * fcParameter(config, "square_leg_duration", 8.0) : 0.0;
  switch (phase) {
    case Phase::Takeoff: return 0.0;
    case Phase::Square:
      if (square <= 0.0) return std::nullopt;
      return takeoff + climb;
    case Phase::Hover: return takeoff + climb + square;
  }
  return 0.0;
}

// The rig's changes to the launch config: the plant drops participants that
// leave (crash), waits for /fault_rig too, publishes the ground truth at
// 100 Hz (evaluation only; nothing in the stack reads it). False (the failure
// in r) for a config the rig cannot run the cell on.
bool adaptLaunchConfig(const Scenario& s, const RigOptions& options, LaunchConfig& config, Result& r) {
  bool have_plant = false;
  for (auto& cc : config.components) {
    if (cc.type != "ironflight/Plant") continue;
    have_plant = true;
    setParameter(cc, "lockstep_on_timeout", YAML::Node("drop"));
    setParameter(cc, "ground_truth_rate", YAML::Node(100.0));
    if (!options.lockstep_overlap) setParameter(cc, "lockstep_overlap", YAML::Node(false));
    if (options.seed >= 0) setParameter(cc, "seed", YAML::Node(options.seed));
    auto it = cc.parameters.find("lockstep_participants");
    YAML::Node list(YAML::NodeType::Sequence);
    if (it != cc.parameters.end())
      for (const auto& p : it->second.value) list.push_back(p.as<std::string>());
    list.push_back("/fault_rig");
    setParameter(cc, "lockstep_participants", list);
  }
  if (!have_plant) {
    r.failures.push_back("launch config has no ironflight/Plant");
    return false;
  }
  if (config.sequence.empty()) {
    r.failures.push_back("launch config has no lifecycle.sequence (mission-runner configs are not supported)");
    return false;
  }
  if (s.spec.type != FaultType::Plant && s.spec.type != FaultType::Nominal && s.spec.type != FaultType::OperatorLost) {
    bool found = false;
    for (const auto& cc : config.components) found = found || cc.name == s.spec.node;
    if (!found) {
      r.failures.push_back("no component '" + s.spec.node + "' in the launch config");
      return false;
    }
  }
  return true;
}

// The launch config's components, created (not yet configured) in its order.
std::vector<Component> createComponents(Context& ctx, const LaunchConfig& config) {
  std::vector<Component> components;
  components.reserve(config.components.size());
  for (const auto& cc : config.components) {
    NodeOptions o;
    o.name_space = cc.name_space;
    o.remappings = cc.remappings;
    o.parameter_overrides = cc.parameters;
    Component c;
    c.name = cc.name;
    c.node = ComponentRegistry::instance().create(cc.type, ctx, cc.node_name, o);
    components.push_back(std::move(c));
  }
  return components;
}

// The whole stack of one cell in this process: the components, each spinning
// on its own single-threaded executor, and the observer and the rig's node
// spinning on one more.
struct Stack {
  explicit Stack(const LaunchConfig& config)
      : ctx(ironflight::testing::isolatedOptions("fault_rig")),
        components(createComponents(ctx, config)),
        observer(ctx),
        rig(ctx),
        rig_exec(1) {
    for (const auto& c : components)
      if (auto* p = dynamic_cast<plant_node::PlantNode*>(c.node.get())) {
        plant = p;
        plant_name = c.name;
      }
    rig_exec.add(observer.node);
    rig_exec.add(rig.node);
    for (auto& c : components) {
      c.exec = std::make_unique<Executor>(1);
      c.exec->add(*c.node);
    }
    rig_spin = std::make_unique<ironflight::testing::SpinThread>(rig_exec);
    for (auto& c : components) c.spin = std::make_unique<ironflight::testing::SpinThread>(*c.exec);
  }

  // The component named `name` in the launch config, or null.
  Component* find(const std::string& name) {
    for (auto& c : components)
      if (c.name == name) return &c;
    return nullptr;
  }

  // The plant's simulated time [s].
  double simNow() const { return plant->simulatedTimeNs() * 1e-9; }

  // The launch config's sequence, except that the plant (the coordinator, whose
  // activation starts simulated time) is activated last, once the others are
  // active and their wall-clock heartbeats have been heard: every component
  // then starts at t = 0 instead of at a wall-time-dependent tick, and the
  // run repeats (jet control reads the supervisor's state from /heartbeat).
  // False (the failure in r) if a transition failed.
  bool bringUp(const LaunchConfig& config, Result& r) {
    bool plant_pending = false;
    const auto trigger = [&](Component& c, const std::string& transition) {
      const auto out = c.node->trigger(transition);
      if (out.result == CallbackResult::Success) return true;
      r.failures.push_back(transition + " " + c.name + " failed: " + c.node->lastError());
      return false;
    };
    for (const auto& step : config.sequence) {
      for (const auto& name : step.components) {
        Component* c = find(name);
        if (!c) continue;
        if (c->node.get() == plant && step.transition == "activate") {
          plant_pending = true;
          continue;
        }
        if (!trigger(*c, step.transition)) return false;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // 10 Hz heartbeats: a few of each
    return !(plant_pending && !trigger(*find(plant_name), "activate"));
  }

  // Stops the stack and takes its own figures into r: the supervisor's
  // closest approaches, the plant's lockstep losses (to the log), loop error
  // and end time, the wall time, the log so far.
  void finish(Result& r, std::ostringstream& log, const WallClock& wall) {
    // Freeze simulated time first (the plant's thread stops), then the rest.
    if (plant) plant->deactivate();
    for (auto it = components.rbegin(); it != components.rend(); ++it)
      if (it->node && it->node.get() != plant && it->node->currentState().id == LifecycleStateId::Active)
        it->node->deactivate();
    rig_spin.reset();
    for (auto& c : components) c.stop();
    for (auto& c : components)
      if (c.node)
        for (const auto& a : safety_supervisor::closestApproaches(*c.node))
          r.approaches.push_back({a.name, a.peak, a.peak_time, a.threshold});
    if (plant) {
      for (const auto& l : plant->lockstepLosses())
        log << "lockstep lost " << l.node << " at t=" << fixed(l.t_ns * 1e-9, 3) << " (" << toString(l.reason) << "); ";
      if (!plant->loopError().empty()) r.failures.push_back("plant loop stopped: " + plant->loopError());
      r.sim_end = plant->simulatedTimeNs() * 1e-9;
    }
    r.wall_seconds = wall.elapsed();
    r.log = log.str();
  }

  Context ctx;
  std::vector<Component> components;
  plant_node::PlantNode* plant = nullptr;
  std::string plant_name;
  Observer observer;
  RigNode rig;
  Executor rig_exec;
  std::unique_ptr<ironflight::testing::SpinThread> rig_spin;
};

// ---------------------------------------------------------------------------
// Running the phases and injecting the fault.

// Schedules the cell's fault at fault_time (simulated): a plant fault request
// (answered before it starts), a component fault on /faults/inject, the
// operator's heartbeat stopping, or a node fault the rig runs at that tick.
// False (the failure in r) if the plant did not accept it in time.
bool injectFault(const Scenario& s, double fault_time, Stack& stack, std::ostringstream& log, Result& r) {
  const auto fault_ns = static_cast<std::int64_t>(std::llround(fault_time * 1e9));
  if (s.spec.type == FaultType::Plant) {
    ironflight_msgs::srv::InjectFault_Request req;
    req.fault().target(s.spec.target);
    req.fault().kind(s.spec.kind);
    req.fault().start_time(toTimeMsg(fault_ns));
    builtin_interfaces::msg::Duration d;
    const auto dur_ns = static_cast<std::int64_t>(std::llround(s.spec.duration * 1e9));
    d.sec(static_cast<std::int32_t>(dur_ns / 1000000000));
    d.nanosec(static_cast<std::uint32_t>(dur_ns % 1000000000));
    req.fault().duration(d);
    req.fault().magnitude(s.spec.magnitude);
    const auto reply = stack.observer.inject->call(req, std::chrono::seconds(10));
    const double at = stack.simNow();
    if (!reply) {
      r.failures.push_back("no reply from /plant/inject_fault");
      return false;
    }
    log << "inject at t=" << fixed(at, 3) << ": " << (reply->accepted() ? "accepted " : "REFUSED ") << reply->message()
        << "; ";
    if (!reply->accepted()) {
      r.failures.push_back("plant refused the fault: " + reply->message());
      return false;
    }
    if (at >= fault_time) {
      r.failures.push_back("fault scheduled too late (t=" + fixed(at, 3) + " >= start " + fixed(fault_time, 3) + ")");
      return false;
    }
  } else if (s.spec.type == FaultType::Component) {
    // On the wire, as an operator or a mission would send it; the component
    // applies it from start_time on.
    ironflight_msgs::msg::FaultInjection f;
    f.target("/" + s.spec.node);
    f.kind(s.spec.kind);
    f.start_time(toTimeMsg(fault_ns));
    f.magnitude(s.spec.magnitude);
    stack.observer.component_fault->publish(f);
    log << "published /faults/inject for /" << s.spec.node << " (" << s.spec.kind
        << ") at t=" << fixed(stack.simNow(), 3) << "; ";
  } else if (s.spec.type == FaultType::OperatorLost) {
    stack.rig.operator_until_ns = fault_ns;  // the last beat is the one before the fault
    log << "operator heartbeat stops at t=" << fixed(fault_time, 3) << "; ";
  } else if (s.spec.type != FaultType::Nominal) {
    Component* victim = stack.find(s.spec.node);
    if (s.spec.type == FaultType::Stall) {
      victim->node->stallDuring(fault_ns);
    } else if (s.spec.type == FaultType::Crash) {
      stack.rig.schedule(fault_ns, [victim] {
        victim->stop();
        victim->node.reset();
      });
    } else if (s.spec.type == FaultType::Deactivate) {
      stack.rig.schedule(fault_ns, [victim, &log] {
        const auto out = victim->node->deactivate();
        if (out.result != CallbackResult::Success) log << "deactivate failed: " << victim->node->lastError() << "; ";
      });
    }
  }
  return true;
}

// Why the run stops now that the fault is scheduled ("": it goes on): as soon
// as the end state is decided. The observer is locked.
std::string stopReason(const Scenario& s, const Observer& observer, double now, double fault_time) {
  const double response = observer.firstResponse();
  if (response >= 0 && response < fault_time) return now > response + 0.2 ? "action before the fault" : "";
  if (now >= fault_time + s.observe) return "end of the observation window";
  if (response >= 0 && now >= response + 0.5) {
    if (observer.allDown() || (s.end == EndState::Safe && observer.landing()) || now >= response + 2.5)
      return "end state decided";
  }
  return "";
}

// Flies the cell on the running stack: waits for the take-off, injects the
// fault at its phase's start plus the offset, and stops when stopReason says
// so, at the wall timeout or when the plant's loop stops. Returns the fault
// time [s] (-1: never scheduled); failures go to r.
double runPhases(const Scenario& s, double phase_offset, const RigOptions& options, const WallClock& wall, Stack& stack,
                 std::ostringstream& log, Result& r) {
  Observer& observer = stack.observer;
  bool scheduled = false;
  double fault_time = -1.0;
  std::string stop_reason;
  while (true) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const double now = stack.simNow();
    if (wall.elapsed() > options.wall_timeout) {
      r.failures.push_back("wall timeout (" + fixed(options.wall_timeout, 0) + " s) at t=" + fixed(now, 2));
      break;
    }
    if (!stack.plant->loopError().empty()) break;
    std::unique_lock<std::mutex> lock(observer.mutex);
    if (observer.takeoff_start < 0) {
      if (now > 60.0) {
        r.failures.push_back("no take-off (PHASE_TAKEOFF) by t=60 s");
        break;
      }
      continue;
    }
    if (!scheduled) {
      r.phase_start = observer.takeoff_start + phase_offset;
      fault_time = r.phase_start + s.offset;
      r.fault_time = fault_time;
      lock.unlock();
      scheduled = true;
      if (!injectFault(s, fault_time, stack, log, r)) break;
      continue;
    }
    stop_reason = stopReason(s, observer, now, fault_time);
    if (!stop_reason.empty()) break;
  }
  if (stack.rig.done_at_ns >= 0) log << "node fault done at t=" << fixed(stack.rig.done_at_ns * 1e-9, 3) << "; ";
  if (!stop_reason.empty()) log << "stopped: " << stop_reason << "; ";
  return fault_time;
}

// ---------------------------------------------------------------------------
// Scoring: the observations of the stopped run against the cell's
// expectations. The observer is locked.

// The simulated time at which stopReason's condition first held, from the stamped history (the poll saw it later, by
// a machine-dependent margin); infinity when it never did (the run stopped otherwise).
double decidedStopTime(const Scenario& s, const Observer& observer, double fault_time) {
  const double never = std::numeric_limits<double>::infinity();
  if (fault_time < 0) return never;
  const double response = observer.firstResponse();
  if (response >= 0 && response < fault_time) return response + 0.2;
  const double window_end = fault_time + s.observe;
  if (response < 0) return window_end;
  std::vector<double> candidates = {response + 0.5};
  for (const auto& [t, states] : observer.telemetry) candidates.push_back(t);
  for (const auto& c : observer.changes) candidates.push_back(c.t);
  for (const auto& [t, p] : observer.phases) candidates.push_back(t);
  std::sort(candidates.begin(), candidates.end());
  for (double t : candidates) {
    if (t < response + 0.5 - 1e-9) continue;
    if (t >= response + 2.5 || t >= window_end) break;
    if (observer.allDownAt(t) || (s.end == EndState::Safe && observer.landingAt(t))) return t;
  }
  return std::min(response + 2.5, window_end);
}

// What the observer saw of the flight up to stop_t: envelope, height, tension, the rules that fired.
void recordObservations(const Observer& observer, double stop_t, Result& r) {
  r.left_envelope = -1.0;
  r.max_horizontal = 0.0;
  r.max_height = -1e9;
  r.max_tension = 0.0;
  for (const auto& [t, horizontal, z] : observer.base) {
    if (t > stop_t + 1e-9) break;
    r.max_horizontal = std::max(r.max_horizontal, horizontal);
    r.max_height = std::max(r.max_height, z);
    if (r.left_envelope < 0 && (horizontal > observer.envelope_radius || z > observer.envelope_ceiling))
      r.left_envelope = t;
  }
  for (const auto& [t, f] : observer.tension)
    if (t <= stop_t + 1e-9) r.max_tension = std::max(r.max_tension, f);
  for (const auto& f : observer.fired) r.fired.push_back(f.second + "@" + fixed(f.first, 3));
  for (const auto& w : observer.warnings) r.warnings.push_back(w.second + "@" + fixed(w.first, 3));
}

// The first response into r (latency, rules, action); returns its rules (none: empty).
std::vector<std::string> recordResponse(const Observer& observer, double fault_time, Result& r) {
  const StatusChange* action = observer.firstAction();
  const double response = observer.firstResponse();
  std::vector<std::string> response_rules;
  if (response >= 0) {
    r.latency = response - fault_time;
    if (action && action->t == response) {
      response_rules = action->rules;
      r.response_action = actionName(action->action);
    } else {
      // Jet control shut all four jets down and the supervisor did not ask:
      // its dead-man (supervisor heartbeat lost) or its own interlocks.
      const bool supervisor_silent = observer.last_status < response - 0.2;
      response_rules = {supervisor_silent ? "dead_man" : "jet_control_shutdown"};
      r.response_action = "jets_shutdown (jet control)";
    }
    r.response = joined(response_rules, "+");
  }
  return response_rules;
}

// The end state seen: "jets off", "landing", "flying", or the jet states and the supervisor's action.
std::string observedEndState(const Observer& observer, double response) {
  if (observer.allDown()) return "jets off";
  if (observer.landing()) return "landing";
  if ((observer.action == Status::ACTION_NONE || observer.action == Status::ACTION_WARN) && response < 0 &&
      observer.allLit())
    return "flying";
  std::ostringstream o;
  o << "jets";
  for (auto st : observer.jet_state) o << " " << static_cast<int>(st);
  o << ", action " << actionName(observer.action);
  return o.str();
}

// The first response against the expected rules and latency (none for a benign cell, none before the fault).
void checkResponse(const Scenario& s, const Observer& observer, double fault_time,
                   const std::vector<std::string>& response_rules, Result& r) {
  const StatusChange* action = observer.firstAction();
  const double response = observer.firstResponse();
  if (response >= 0 && response < fault_time) {
    r.failures.push_back("false alarm before the fault: " + r.response + " at t=" + fixed(response, 3) +
                         (action ? " (" + action->message + ")" : ""));
  } else if (s.expected_rules.empty()) {
    if (response >= 0)
      r.failures.push_back("benign fault, but " + r.response + " fired after " + fixed(r.latency, 3) + " s");
  } else if (response < 0) {
    r.failures.push_back("nothing fired (expected " + joined(s.expected_rules, " or ") + ")");
  } else {
    bool match = false;
    for (const auto& f : response_rules)
      for (const auto& e : s.expected_rules) match = match || ruleMatches(f, e);
    if (!match) r.failures.push_back("fired " + r.response + ", expected " + joined(s.expected_rules, " or "));
    if (r.latency > s.max_latency + 1e-9)
      r.failures.push_back("latency " + fixed(r.latency, 3) + " s > " + fixed(s.max_latency, 3) + " s");
  }
}

// Warnings: the expected ones after the fault, no others.
void checkWarnings(const Scenario& s, const Observer& observer, double fault_time, Result& r) {
  const double response = observer.firstResponse();
  for (const auto& e : s.expected_warnings) {
    bool seen = false;
    for (const auto& w : observer.warnings) seen = seen || (w.first >= fault_time && ruleMatches(w.second, e));
    if (!seen) r.failures.push_back("expected warning " + e + " did not fire");
  }
  for (const auto& w : observer.warnings) {
    bool expected = false;
    for (const auto& e : s.expected_warnings) expected = expected || ruleMatches(w.second, e);
    if (w.first < fault_time)
      r.failures.push_back("false alarm before the fault: warning " + w.second + " at t=" + fixed(w.first, 3));
    else if (!expected && (response < 0 || w.first < response))  // after the response: beside the point
      r.failures.push_back("unexpected warning " + w.second + " at t=" + fixed(w.first, 3));
  }
}

// The tether envelope: never left, or for a fault beyond authority, left with
// the tether rules acting on the crossing in time.
void checkEnvelope(const Scenario& s, double response, std::ostringstream& log, Result& r) {
  const double ceiling = safety::SafetyParameters{}.altitude_ceiling.threshold;
  const double crane_radius = safety::SafetyParameters{}.crane_distance.threshold;
  if (!s.beyond_authority) {
    if (r.max_height > ceiling) r.failures.push_back("base above the ceiling: " + fixed(r.max_height, 2) + " m");
    if (r.max_horizontal > crane_radius)
      r.failures.push_back("base " + fixed(r.max_horizontal, 2) + " m from the crane axis");
  } else if (r.left_envelope >= 0) {
    // Beyond control authority: nothing keeps the robot inside (the rope holds
    // it); the tether rules must act on the crossing within their debounce
    // plus kEnvelopeReactionLag.
    const safety::SafetyParameters sp;
    const double allowed = std::max(sp.crane_distance.debounce, sp.altitude_ceiling.debounce) + kEnvelopeReactionLag;
    log << "left the envelope at t=" << fixed(r.left_envelope, 3) << " (" << fixed(r.max_horizontal, 2)
        << " m from the axis, " << fixed(r.max_height, 2) << " m high); ";
    if (response < 0 || response > r.left_envelope + allowed + 1e-9)
      r.failures.push_back("left the envelope at t=" + fixed(r.left_envelope, 3) + " (" + fixed(r.max_horizontal, 2) +
                           " m from the axis), " +
                           (response < 0 ? std::string("no response")
                                         : "response " + fixed(response - r.left_envelope, 3) + " s later") +
                           " (allowed " + fixed(allowed, 2) + " s)");
    r.log = log.str();
  }
}

// Judges the stopped run (the observer is quiet now: every node is stopped): the verdict into r.
void score(const Scenario& s, Observer& observer, double fault_time, std::ostringstream& log, Result& r) {
  std::lock_guard<std::mutex> lock(observer.mutex);
  recordObservations(observer, decidedStopTime(s, observer, fault_time), r);
  if (fault_time < 0) {
    if (r.failures.empty()) r.failures.push_back("fault never scheduled");
    return;
  }
  const std::vector<std::string> response_rules = recordResponse(observer, fault_time, r);
  const double response = observer.firstResponse();
  r.end_state = observedEndState(observer, response);
  checkResponse(s, observer, fault_time, response_rules, r);
  checkWarnings(s, observer, fault_time, r);
  const bool end_ok = s.end == EndState::JetsOff ? r.end_state == "jets off"
                      : s.end == EndState::Safe  ? (r.end_state == "jets off" || r.end_state == "landing")
                                                 : r.end_state == "flying";
  if (!end_ok) r.failures.push_back(std::string("end state '") + r.end_state + "', expected " + toString(s.end));
  checkEnvelope(s, response, log, r);
  r.pass = r.failures.empty();
}

}  // namespace

Result runScenario(const Scenario& s, const RigOptions& options) {
  Result r;
  r.name = s.name;
  if (s.spec.type == FaultType::None) {
    r.not_run = s.spec.why_not;
    return r;
  }
  const WallClock wall;
  closed_loop::registerFlightComponents();

  const std::string path = options.launch_config.empty() || options.launch_config[0] == '/'
                               ? options.launch_config
                               : sourceDir() + "/" + options.launch_config;
  LaunchConfig config = loadLaunchConfig(path);
  addSquareIfMissing(s, config);
  const std::optional<double> phase_offset = phaseOffset(s.phase, config);
  if (!phase_offset) {
    r.not_run = "n/a (mission has no square: square_side 0)";
    return r;
  }
  if (!adaptLaunchConfig(s, options, config, r)) return r;

  std::ostringstream log;
  Stack stack(config);
  if (!stack.bringUp(config, r)) {
    stack.finish(r, log, wall);
    return r;
  }
  r.ran = true;
  const double fault_time = runPhases(s, *phase_offset, options, wall, stack, log, r);
  stack.finish(r, log, wall);
  score(s, stack.observer, fault_time, log, r);
  return r;
}

// ---------------------------------------------------------------------------
// Isolation: the scenario in a forked child; the result comes back over a pipe
// as "key=value" lines (values escaped).

namespace {

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '\\') o += "\\\\";
    else if (c == '\n') o += "\\n";
    else o += c;
  }
  return o;
}
std::string unescape(const std::string& s) {
  std::string o;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\\' && i + 1 < s.size()) {
      ++i;
      o += s[i] == 'n' ? '\n' : s[i];
    } else {
      o += s[i];
    }
  }
  return o;
}

std::string serialize(const Result& r) {
  std::ostringstream o;
  o << std::setprecision(17);
  o << "ran=" << r.ran << "\nnot_run=" << escape(r.not_run) << "\npass=" << r.pass << "\n";
  for (const auto& f : r.failures) o << "failure=" << escape(f) << "\n";
  for (const auto& f : r.fired) o << "fired=" << escape(f) << "\n";
  for (const auto& w : r.warnings) o << "warning=" << escape(w) << "\n";
  for (const auto& a : r.approaches)
    o << "approach=" << escape(a.rule) << "\t" << a.peak << "\t" << a.peak_time << "\t" << a.threshold << "\n";
  o << "phase_start=" << r.phase_start << "\nfault_time=" << r.fault_time << "\nresponse=" << escape(r.response)
    << "\nresponse_action=" << escape(r.response_action) << "\nlatency=" << r.latency
    << "\nend_state=" << escape(r.end_state) << "\nmax_horizontal=" << r.max_horizontal
    << "\nleft_envelope=" << r.left_envelope << "\nmax_height=" << r.max_height << "\nmax_tension=" << r.max_tension
    << "\nsim_end=" << r.sim_end << "\nlog=" << escape(r.log) << "\nend=1\n";
  return o.str();
}

bool deserialize(const std::string& text, Result& r) {
  std::istringstream in(text);
  std::string line;
  bool complete = false;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string k = line.substr(0, eq), v = unescape(line.substr(eq + 1));
    if (k == "ran") r.ran = v == "1";
    else if (k == "not_run") r.not_run = v;
    else if (k == "pass") r.pass = v == "1";
    else if (k == "failure") r.failures.push_back(v);
    else if (k == "fired") r.fired.push_back(v);
    else if (k == "warning") r.warnings.push_back(v);
    else if (k == "approach") {
      std::istringstream f(v);
      Result::Approach a;
      std::string peak, peak_time, threshold;
      std::getline(f, a.rule, '\t');
      std::getline(f, peak, '\t');
      std::getline(f, peak_time, '\t');
      std::getline(f, threshold, '\t');
      a.peak = std::stod(peak);
      a.peak_time = std::stod(peak_time);
      a.threshold = std::stod(threshold);
      r.approaches.push_back(a);
    } else if (k == "phase_start") r.phase_start = std::stod(v);
    else if (k == "fault_time") r.fault_time = std::stod(v);
    else if (k == "response") r.response = v;
    else if (k == "response_action") r.response_action = v;
    else if (k == "latency") r.latency = std::stod(v);
    else if (k == "end_state") r.end_state = v;
    else if (k == "max_horizontal") r.max_horizontal = std::stod(v);
    else if (k == "max_height") r.max_height = std::stod(v);
    else if (k == "left_envelope") r.left_envelope = std::stod(v);
    else if (k == "max_tension") r.max_tension = std::stod(v);
    else if (k == "sim_end") r.sim_end = std::stod(v);
    else if (k == "log") r.log = v;
    else if (k == "end") complete = true;
  }
  return complete;
}

}  // namespace

namespace {

// A scenario running in a forked child; its result arrives on `fd`.
struct Child {
  std::size_t index = 0;
  pid_t pid = -1;
  int fd = -1;
  std::chrono::steady_clock::time_point start;
  std::string text;
};

Child fork_scenario(const Scenario& s, const RigOptions& o, std::size_t index) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  std::cout.flush();
  std::cerr.flush();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    ::close(fds[0]);
    if (!o.verbose) {  // the components' output goes nowhere
      const int fd = ::open("/dev/null", O_WRONLY);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
        ::close(fd);
      }
    }
    Result r;
    try {
      r = runScenario(s, o);
    } catch (const std::exception& e) {
      r.name = s.name;
      r.failures.push_back(std::string("exception: ") + e.what());
    }
    const std::string text = serialize(r);
    std::size_t off = 0;
    while (off < text.size()) {
      const ssize_t n = ::write(fds[1], text.data() + off, text.size() - off);
      if (n <= 0) break;
      off += static_cast<std::size_t>(n);
    }
    ::close(fds[1]);
    std::cout.flush();
    _exit(0);  // no static destructors in a process with DDS threads
  }
  ::close(fds[1]);
  Child c;
  c.index = index;
  c.pid = pid;
  c.fd = fds[0];
  c.start = std::chrono::steady_clock::now();
  return c;
}

Result reap(Child& c, const Scenario& s, bool killed, double limit) {
  ::close(c.fd);
  int status = 0;
  ::waitpid(c.pid, &status, 0);
  Result r;
  r.name = s.name;
  const bool complete = deserialize(c.text, r);
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - c.start).count();
  if (killed) {
    r.pass = false;
    r.failures.push_back("hung: killed after " + fixed(limit, 0) + " s of wall time");
  } else if (WIFSIGNALED(status)) {
    r.pass = false;
    r.failures.push_back(std::string("process crash: signal ") + std::to_string(WTERMSIG(status)) + " (" +
                         strsignal(WTERMSIG(status)) + ")");
  } else if (!complete) {
    r.pass = false;
    r.failures.push_back("process ended without a result (exit " + std::to_string(WEXITSTATUS(status)) + ")");
  }
  return r;
}

}  // namespace

std::vector<Result> runScenariosIsolated(const std::vector<Scenario>& cells, const RigOptions& options, int jobs,
                                         const std::function<void(const Scenario&, const Result&)>& done) {
  RigOptions o = options;
  if (jobs > 1) o.lockstep_overlap = false;
  std::vector<Result> results(cells.size());
  std::vector<bool> ready(cells.size(), false);
  std::size_t next = 0, reported = 0;
  const auto report = [&] {
    while (reported < cells.size() && ready[reported]) {
      if (done) done(cells[reported], results[reported]);
      ++reported;
    }
  };
  std::vector<Child> running;
  const double limit = o.wall_timeout + 60.0;
  while (reported < cells.size()) {
    while (next < cells.size() && static_cast<int>(running.size()) < std::max(1, jobs)) {
      const Scenario& s = cells[next];
      if (s.spec.type == FaultType::None) {  // nothing to run: no DDS in this process
        results[next] = runScenario(s, o);
        ready[next] = true;
      } else {
        running.push_back(fork_scenario(s, o, next));
      }
      ++next;
    }
    report();
    if (running.empty()) continue;
    std::vector<pollfd> p;
    for (const auto& c : running) p.push_back({c.fd, POLLIN, 0});
    ::poll(p.data(), p.size(), 500);
    for (std::size_t k = running.size(); k-- > 0;) {
      Child& c = running[k];
      bool finished = false, killed = false;
      if (p[k].revents & (POLLIN | POLLHUP | POLLERR)) {
        std::array<char, 4096> buf{};
        const ssize_t n = ::read(c.fd, buf.data(), buf.size());
        if (n > 0) c.text.append(buf.data(), static_cast<std::size_t>(n));
        else finished = true;
      }
      if (!finished && std::chrono::duration<double>(std::chrono::steady_clock::now() - c.start).count() > limit) {
        ::kill(c.pid, SIGKILL);
        finished = killed = true;
      }
      if (!finished) continue;
      results[c.index] = reap(c, cells[c.index], killed, limit);
      ready[c.index] = true;
      running.erase(running.begin() + static_cast<std::ptrdiff_t>(k));
    }
    report();
  }
  return results;
}

Result runScenarioIsolated(const Scenario& s, const RigOptions& o) { return runScenariosIsolated({s}, o, 1).front(); }

// ---------------------------------------------------------------------------

std::string tableHeader() {
  return "| fault | phase | expected | fired rule | latency [s] | end state | pass |\n"
         "|---|---|---|---|---|---|---|";
}

std::string tableRow(const Result& r, const Scenario& s) {
  std::ostringstream o;
  std::string expected = s.expected_rules.empty() ? "none" : joined(s.expected_rules, " / ");
  if (s.spec.type != FaultType::None && !s.expected_rules.empty()) expected += " <= " + fixed(s.max_latency, 2) + " s";
  if (!s.expected_warnings.empty()) expected += "; warns " + joined(s.expected_warnings, ", ");
  o << "| " << s.fault << " | " << toString(s.phase) << " | " << expected << " | ";
  if (!r.ran) {
    o << "- | - | - | " << (r.not_run.empty() ? "FAIL: " + joined(r.failures, "; ") : r.not_run) << " |";
    return o.str();
  }
  std::vector<std::string> warned;  // rule names, once each
  for (const auto& w : r.warnings) {
    const std::string rule = w.substr(0, w.rfind('@'));
    if (std::find(warned.begin(), warned.end(), rule) == warned.end()) warned.push_back(rule);
  }
  o << (r.response.empty() ? "none" : r.response + " (" + r.response_action + ")")
    << (warned.empty() ? "" : "; warned " + joined(warned, ", ")) << " | "
    << (r.latency >= 0 || r.response.size() ? fixed(r.latency, 3) : "-") << " | " << r.end_state << " | "
    << (r.pass ? "pass" : "FAIL: " + joined(r.failures, "; ")) << " |";
  return o.str();
}

}  // namespace ironflight::fault_injection
