#include "ironflight/mission/mission_runner.hpp"

#include <geometry_msgs/msg/PoseStampedPubSubTypes.h>
#include <ironflight_msgs/msg/ControllerStatusPubSubTypes.h>
#include <ironflight_msgs/msg/FaultInjectionPubSubTypes.h>
#include <ironflight_msgs/msg/FlightReferencePubSubTypes.h>
#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyCommandPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyEventPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyStatusPubSubTypes.h>
#include <ironflight_msgs/srv/InjectFaultPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <rosgraph_msgs/msg/ClockPubSubTypes.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "ironflight/framework/msg_conversions.hpp"
#include "ironflight/framework/names.hpp"
#include "ironflight/framework/parameters.hpp"
#include "runner_lockstep.hpp"

namespace ironflight::mission {

using namespace framework;
namespace msg = ironflight_msgs::msg;
using SteadyClock = std::chrono::steady_clock;

namespace {
double secondsSince(SteadyClock::time_point t) { return std::chrono::duration<double>(SteadyClock::now() - t).count(); }
Eigen::Quaterniond quat(const geometry_msgs::msg::Quaternion& q) { return {q.w(), q.x(), q.y(), q.z()}; }
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
std::string num(double v) {  // 30 -> "30", 2.5 -> "2.5" (std::to_string prints 30.000000)
  std::ostringstream s;
  s << v;
  return s.str();
}

// The component whose lockstep loop the runner takes part in, and the other
// participants of that loop; none when no component lists the runner.
struct RunnerLoop {
  std::string coordinator;  // component name
  std::vector<std::string> others;
};
std::optional<RunnerLoop> runnerLoop(const LaunchConfig& launch) {
  for (const auto& cc : launch.components) {
    auto it = cc.parameters.find("lockstep_participants");
    if (it == cc.parameters.end()) continue;
    const auto list = convertParameter<std::vector<std::string>>("lockstep_participants", it->second);
    if (std::find(list.begin(), list.end(), kMissionRunnerNode) == list.end()) continue;
    RunnerLoop loop{cc.name, {}};
    for (const auto& p : list)
      if (p != kMissionRunnerNode) loop.others.push_back(p);
    return loop;
  }
  return std::nullopt;
}
}  // namespace

void joinMissionRunnerToLockstep(LaunchConfig& launch) {
  for (auto& cc : launch.components) {
    auto ls = cc.parameters.find("lockstep");
    auto it = cc.parameters.find("lockstep_participants");
    if (ls == cc.parameters.end() || it == cc.parameters.end()) continue;
    if (!convertParameter<bool>("lockstep", ls->second)) continue;
    auto list = convertParameter<std::vector<std::string>>("lockstep_participants", it->second);
    if (std::find(list.begin(), list.end(), kMissionRunnerNode) != list.end()) continue;
    list.push_back(kMissionRunnerNode);
    YAML::Node value(YAML::NodeType::Sequence);
    for (const auto& p : list) value.push_back(p);
    it->second.value = value;  // file and line stay those of the list it extends
  }
}

struct MissionRunner::Impl {
  Impl(Context& ctx, const LaunchConfig& l, MissionConfig m, LifecycleManager& mgr)
      : launch(l),
        mission(std::move(m)),
        manager(mgr),
        loop(runnerLoop(l)),
        node(ctx, kMissionRunnerNode.substr(1), toolNodeOptions()) {
    monitor.setTipOverThreshold(mission.tip_over_deg);
    const auto fast = QosProfile{}.bestEffort().keepLast(100);
    const auto reliable = QosProfile{}.reliable().keepLast(100);
    const auto mw = CallbackThread::Middleware;
    if (loop) {  // the clock comes with each decision tick (nextTick)
      lockstep = std::make_unique<RunnerLockstep>(node, loop->others, kMissionDecisionPeriodNs);
    } else {
      subs.push_back(node.createSubscription<rosgraph_msgs::msg::ClockPubSubType>(
          "/clock", fast, [this](const rosgraph_msgs::msg::Clock& c) { monitor.setClock(toSeconds(c.clock())); }, mw));
    }
    subs.push_back(node.createSubscription<msg::FlightReferencePubSubType>(
        "/flight/reference", reliable,
        [this](const msg::FlightReference& r) {
          const auto& p = r.com_position();
          monitor.addReference(toSeconds(r.header().stamp()), {p.x(), p.y(), p.z()}, quat(r.base_orientation()),
                               r.alpha(), r.phase());
        },
        mw));
    subs.push_back(node.createSubscription<msg::ControllerStatusPubSubType>(
        "/controller/status", reliable,
        [this](const msg::ControllerStatus& s) {
          monitor.setControllerStatus(toSeconds(s.header().stamp()), s.status(), s.orientation_error());
          monitor.addControllerTiming(toSeconds(s.header().stamp()),
                                      {s.deadline_misses(), s.cycle_lateness(), s.command_latency(),
                                       s.command_latency_median(), s.command_latency_p99()});
        },
        mw));
    subs.push_back(node.createSubscription<msg::SafetyStatusPubSubType>(
        "/safety/status", reliable,
        [this](const msg::SafetyStatus& s) {
          monitor.setSafetyStatus(toSeconds(s.header().stamp()), s.armed(), s.action(), s.fired_rules());
        },
        mw));
    subs.push_back(node.createSubscription<msg::SafetyEventPubSubType>(
        "/safety/events", reliable,
        [this](const msg::SafetyEvent& e) {
          SafetyEventRecord r;
          r.t = toSeconds(e.header().stamp());
          r.rule = e.rule();
          r.action = e.action();
          r.kind = e.header().frame_id();
          r.value = e.value();
          r.threshold = e.threshold();
          monitor.addSafetyEvent(r);
        },
        mw));
    subs.push_back(node.createSubscription<msg::JetTelemetryPubSubType>(
        "/jets/telemetry", reliable,
        [this](const msg::JetTelemetry& t) {
          std::array<std::uint8_t, 4> s{};
          for (std::size_t i = 0; i < 4; ++i) s[i] = t.state()[i];
          monitor.setJetStates(toSeconds(t.header().stamp()), s);
        },
        mw));
    subs.push_back(node.createSubscription<geometry_msgs::msg::PoseStampedPubSubType>(
        "/ground_truth/com", fast,
        [this](const geometry_msgs::msg::PoseStamped& p) {
          const auto& x = p.pose().position();
          monitor.addGroundTruthCom(toSeconds(p.header().stamp()), {x.x(), x.y(), x.z()});
        },
        mw));
    subs.push_back(node.createSubscription<nav_msgs::msg::OdometryPubSubType>(
        "/ground_truth/base", fast,
        [this](const nav_msgs::msg::Odometry& o) {
          const auto& x = o.pose().pose().position();
          monitor.addGroundTruthBase(toSeconds(o.header().stamp()), quat(o.pose().pose().orientation()),
                                     {x.x(), x.y(), x.z()});
        },
        mw));
    subs.push_back(node.createSubscription<nav_msgs::msg::OdometryPubSubType>(
        "/estimation/base", fast,
        [this](const nav_msgs::msg::Odometry& o) {
          const auto& x = o.pose().pose().position();
          monitor.addEstimatedBase(toSeconds(o.header().stamp()), {x.x(), x.y(), x.z()},
                                   quat(o.pose().pose().orientation()));
        },
        mw));
    command_pub =
        node.createPublisher<msg::SafetyCommandPubSubType>("/safety/command", QosProfile{}.reliable().keepLast(10));
  }

  // Polls until `done` holds; fails on stop, abort, simulated timeout (when
  // timeout_s > 0) or a stalled clock. Prints progress meanwhile.
  // Returns "" on success, else the reason.
  std::string waitUntil(const std::function<bool()>& done, double timeout_s, bool timeout_is_success,
                        const std::string& what) {
    std::optional<double> start_sim = monitor.now();
    std::optional<double> last_sim = start_sim;
    wait_started = std::nullopt;
    auto last_sim_change = SteadyClock::now();
    bool fresh = true;  // the state may have changed since the last look
    while (true) {
      if (auto r = stopReason()) return *r;
      if (fresh) {
        if (done && done()) return "";
        const auto now = monitor.now();
        if (now && (!last_sim || *now != *last_sim)) {
          last_sim = now;
          last_sim_change = SteadyClock::now();
        }
        if (now && !start_sim) start_sim = now;  // simulated time started during the wait
        if (start_sim) wait_started = start_sim;
        if (start_sim && now && *now - *start_sim >= timeout_s) {
          if (timeout_is_success) return "";
          return "timeout: " + what + " not reached after " + num(timeout_s) + " s simulated";
        }
      }
      if (secondsSince(last_sim_change) > mission.clock_stall_timeout_s)
        return "simulated time did not advance for " + num(mission.clock_stall_timeout_s) + " s wall during " + what;
      maybeProgress();
      fresh = nextTick();
    }
  }

  // In a lockstep loop: lets the held decision tick go and holds the next one
  // (false: none within 10 ms wall). Observing: sleeps 10 ms.
  bool nextTick() {
    if (!lockstep) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      return true;
    }
    const auto t = lockstep->advance(std::chrono::milliseconds(10));
    if (!t) return false;
    monitor.setClock(static_cast<double>(*t) * 1e-9);
    for (const auto& name : lockstep->late())
      if (reported_late.insert(name).second)
        *options->out << "[mission] lockstep: " << name << " did not acknowledge a decision tick within "
                      << RunnerLockstep::kOthersTimeout.count() << " ms; deciding without it" << std::endl;
    return true;
  }

  // Before an action (transition, command, fault) once simulated time runs in
  // the runner's lockstep loop: holds a decision tick of its own, so the
  // action falls between two ticks of every component, at the same tick in
  // every run. "" or why not.
  std::string holdFreshTick(const std::string& what) {
    if (!lockstep || !coordinator_active.value_or(lockstep->sawTicks())) return "";  // time stands still
    const auto t0 = SteadyClock::now();
    while (!nextTick()) {
      if (auto r = stopReason()) return *r;
      if (secondsSince(t0) > mission.clock_stall_timeout_s)
        return "simulated time did not advance for " + num(mission.clock_stall_timeout_s) + " s wall before " + what;
      maybeProgress();
    }
    return "";
  }

  std::optional<std::string> stopReason() {
    if (shutting_down) {
      if (options->force_stop_requested && options->force_stop_requested()) return std::string("interrupted twice");
    } else if (options->stop_requested && options->stop_requested()) {
      interrupted = true;
      return std::string("interrupted");
    }
    if (options->wall_limit_s > 0 && secondsSince(wall_start) > options->wall_limit_s)
      return "run duration " + num(options->wall_limit_s) + " s (wall) exceeded";
    if (abort_active)
      if (auto a = monitor.abortReason(mission.abort_on)) return "abort: " + *a;
    return std::nullopt;
  }

  void maybeProgress() {
    if (mission.progress_period_s <= 0) return;
    if (secondsSince(last_progress) < mission.progress_period_s) return;
    last_progress = SteadyClock::now();
    *options->out << monitor.progressLine() << std::endl;
  }

  std::string runTransition(const MissionStep& step) {
    for (const auto& comp : step.components) {
      const ComponentConfig& cc = launch.component(comp);
      const std::string fq = fullyQualifiedNodeName(cc.name_space, cc.node_name);
      if (const auto why = holdFreshTick(step.transition + " of " + fq); !why.empty()) return why;
      const auto r = manager.transition(fq, step.transition);
      if (r.ok && loop && comp == loop->coordinator && step.transition != "configure")
        coordinator_active = step.transition == "activate";
      *options->out << "[mission] " << step.transition << " " << fq << ": " << (r.ok ? "ok" : "FAILED: " + r.message)
                    << std::endl;
      if (!r.ok) return step.transition + " of " + fq + " failed: " + r.message;
      if (auto s = stopReason()) return *s;
    }
    return "";
  }

  // Sends a command to the supervisor between two ticks of every component.
  // "" or why not.
  std::string sendSafetyCommand(SafetyCommandKind kind, const std::string& reason) {
    // A reliable volatile sample sent before the supervisor's reader matched would be lost.
    const auto t0 = SteadyClock::now();
    while (command_pub->matchedSubscriptions() == 0) {
      if (secondsSince(t0) > 10.0) return "no subscriber on /safety/command (is the safety supervisor running?)";
      if (auto s = stopReason()) return *s;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (const auto why = holdFreshTick("safety_command " + toString(kind)); !why.empty()) return why;
    msg::SafetyCommand c;
    switch (kind) {
      case SafetyCommandKind::Arm: c.command(msg::SafetyCommand_Constants::ARM); break;
      case SafetyCommandKind::Disarm: c.command(msg::SafetyCommand_Constants::DISARM); break;
      case SafetyCommandKind::EmergencyStop: c.command(msg::SafetyCommand_Constants::EMERGENCY_STOP); break;
      case SafetyCommandKind::Reset: c.command(msg::SafetyCommand_Constants::RESET); break;
    }
    c.reason(reason);
    if (auto now = monitor.now()) c.header().stamp(toTimeMsg(*now));
    command_pub->publish(c);
    if (kind == SafetyCommandKind::Disarm || kind == SafetyCommandKind::EmergencyStop)
      abort_active = false;  // the jets are shut down on purpose from here on
    return "";
  }

  std::string runSafetyCommand(const MissionStep& step) {
    if (const auto why = sendSafetyCommand(
            step.command, "mission " + launch.name + " (" + launch.file + ":" + std::to_string(step.line) + ")");
        !why.empty())
      return why;
    *options->out << "[mission] safety_command " << toString(step.command) << " sent" << std::endl;
    if (step.command != SafetyCommandKind::Arm && step.command != SafetyCommandKind::Disarm) return "";
    const WaitCondition confirm =
        step.command == SafetyCommandKind::Arm ? WaitCondition::Armed : WaitCondition::Disarmed;
    return waitUntil([&] { return monitor.holds(confirm); }, step.timeout_s, false,
                     "/safety/status " + toString(confirm) + " after " + toString(step.command));
  }

  // A fault request for the component node `step.fault_target` ("/flight_controller")
  // on /faults/inject (the components' fault path, docs/plant_node.md): published
  // once the node is in the graph and every reader of the topic is matched.
  std::string runComponentFault(const MissionStep& step) {
    if (!component_fault_pub)
      component_fault_pub =
          node.createPublisher<msg::FaultInjectionPubSubType>("/faults/inject", QosProfile{}.reliable().keepLast(10));
    const auto t0 = SteadyClock::now();
    const std::string dds_topic = ddsTopicName("/faults/inject");
    for (;;) {
      bool present = false;
      for (const auto& n : node.context().nodes()) present = present || n.fullyQualified() == step.fault_target;
      const int readers = node.context().endpointCount(dds_topic, true);
      if (present && readers > 0 && component_fault_pub->matchedSubscriptions() >= readers) break;
      if (secondsSince(t0) > 10.0)
        return "no node " + step.fault_target + " listening on /faults/inject within 10 s (is it running?)";
      if (auto s = stopReason()) return *s;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (const auto why = holdFreshTick("fault " + step.fault_target); !why.empty()) return why;
    const double now = monitor.now().value_or(0.0);
    const double start = now + step.fault_delay_s;
    component_fault_pub->publish(faultMessage(step, now, start));
    *options->out << "[mission] fault " << step.fault_target << " " << step.fault_kind << " from t=" << num(start)
                  << " s: published on /faults/inject (the component logs whether it accepted it)" << std::endl;
    last_fault_start = start;
    abort_active = false;
    return "";
  }

  static msg::FaultInjection faultMessage(const MissionStep& step, double now, double start) {
    msg::FaultInjection f;
    f.header().stamp(toTimeMsg(now));
    f.target(step.fault_target);
    f.kind(step.fault_kind);
    f.start_time(toTimeMsg(start));
    const auto d_ns = static_cast<std::int64_t>(std::llround(step.fault_duration_s * 1e9));
    f.duration().sec(static_cast<std::int32_t>(d_ns / 1000000000));
    f.duration().nanosec(static_cast<std::uint32_t>(d_ns % 1000000000));
    f.magnitude(step.fault_magnitude);
    return f;
  }

  // Requests a plant fault over its inject_fault service, starting
  // fault_delay_s after the latest simulated time seen here (a start already
  // past takes effect at the plant's next tick). A target naming a node
  // ("/flight_controller") is that component's fault: runComponentFault.
  std::string runFault(const MissionStep& step) {
    if (!step.fault_target.empty() && step.fault_target[0] == '/') return runComponentFault(step);
    using Srv = ironflight_msgs::srv::InjectFault_RequestPubSubType;
    using SrvReply = ironflight_msgs::srv::InjectFault_ResponsePubSubType;
    auto& client = fault_clients[step.fault_service];
    if (!client) client = node.createClient<Srv, SrvReply>(step.fault_service);
    auto* c = static_cast<Client<Srv, SrvReply>*>(client.get());
    const auto t0 = SteadyClock::now();
    while (!c->serviceIsReady()) {
      if (secondsSince(t0) > 10.0) return "no server on " + step.fault_service + " (is the plant running?)";
      if (auto s = stopReason()) return *s;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (const auto why = holdFreshTick("fault " + step.fault_target); !why.empty()) return why;
    const double now = monitor.now().value_or(0.0);
    const double start = now + step.fault_delay_s;
    ironflight_msgs::srv::InjectFault_Request req;
    req.fault(faultMessage(step, now, start));
    const auto reply = c->call(req, std::chrono::seconds(5));
    if (!reply) return "no reply from " + step.fault_service + " within 5 s";
    *options->out << "[mission] fault " << step.fault_target << " " << step.fault_kind << " from t=" << num(start)
                  << " s: " << (reply->accepted() ? "accepted" : "REFUSED") << " (" << reply->message() << ")"
                  << std::endl;
    if (!reply->accepted()) return "the plant refused the fault: " + reply->message();
    last_fault_start = start;
    abort_active = false;  // the fault is deliberate: what it causes is for the expect step to judge
    return "";
  }

  // Waits for the supervisor's expected action, counted from the previous
  // step: the fault's start after a fault step, else the simulated time the
  // previous step began (e.g. a deactivate transition). From here on the
  // abort conditions are not checked: the action is the point.
  std::string runExpect(const MissionStep& step, std::string* note) {
    abort_active = false;
    const std::uint8_t min_action =
        step.expect_action == ExpectedAction::Land ? codes::kActionLand : codes::kActionJetsShutdown;
    const double since = previous_was_fault && last_fault_start ? *last_fault_start : previous_step_start.value_or(0.0);
    const std::optional<double> fault_start = previous_was_fault ? last_fault_start : std::nullopt;
    std::optional<SafetyEventRecord> hit;
    const std::string why = waitUntil(
        [&] {
          hit = monitor.firedSince(since, min_action, step.expect_rules);
          return hit.has_value();
        },
        step.timeout_s, false, step.describe());
    if (!why.empty()) {
      std::vector<SafetyEventRecord> others;
      monitor.firedSince(since, min_action, step.expect_rules, &others);
      std::string fired;
      for (const auto& e : others)
        fired += (fired.empty() ? "" : ", ") + e.rule + " " + actionName(e.action) + " at t=" + num(e.t) + " s";
      return why + "; fired instead: " + (fired.empty() ? "nothing" : fired);
    }
    std::ostringstream m;
    m << hit->rule << " " << actionName(hit->action) << " at t=" << hit->t << " s";
    if (fault_start) m << ", " << (hit->t - *fault_start) << " s after the fault";
    else m << ", " << (hit->t - since) << " s after the previous step began";
    *note = m.str();
    *options->out << "[mission] expected action seen: " << *note << std::endl;
    return "";
  }

  MissionSummary run(const MissionRunOptions& o) {
    options = &o;
    wall_start = SteadyClock::now();
    last_progress = wall_start;
    std::vector<StepRecord> records;
    std::string failure;
    *options->out << "[mission] " << launch.name << ": " << mission.steps.size() << " steps" << std::endl;
    for (const auto& step : mission.steps) {
      StepRecord rec;
      rec.step = step.describe();
      rec.line = step.line;
      rec.sim_start_s = monitor.now().value_or(kNaN);
      *options->out << "[mission] step " << (records.size() + 1) << "/" << mission.steps.size() << ": " << rec.step
                    << "  (" << launch.file << ":" << step.line << ")" << std::endl;
      std::string why, note;
      const std::optional<double> step_start = monitor.now();
      switch (step.kind) {
        case StepKind::Fault: why = runFault(step); break;
        case StepKind::Expect: why = runExpect(step, &note); break;
        case StepKind::Transition: why = runTransition(step); break;
        case StepKind::SafetyCommand: why = runSafetyCommand(step); break;
        case StepKind::Wait:
          if (step.condition == WaitCondition::Time) why = waitUntil(nullptr, step.timeout_s, true, rec.step);
          else
            why = waitUntil([&] { return monitor.holds(step.condition); }, step.timeout_s, false,
                            "wait " + toString(step.condition));
          break;
      }
      if ((step.kind == StepKind::Wait || step.kind == StepKind::Expect) && wait_started)
        rec.sim_start_s = *wait_started;
      rec.sim_end_s = monitor.now().value_or(kNaN);
      rec.ok = why.empty();
      rec.message = why.empty() ? note : why;
      records.push_back(rec);
      previous_step_start = step_start;
      previous_was_fault = step.kind == StepKind::Fault;
      if (!why.empty()) {
        failure = why + " (step " + std::to_string(records.size()) + " '" + rec.step + "', " + launch.file + ":" +
                  std::to_string(step.line) + ")";
        *options->out << (interrupted ? "[mission] " : "[mission] FAILED: ") << failure << std::endl;
        break;
      }
      *options->out << "[mission] step " << records.size() << " done" << std::endl;
    }
    if (interrupted) failure = "interrupted: " + shutDownJets();
    // The figures end with the last step; what is still in flight up to then
    // arrives before the samples past it (at most 2 s wall).
    const std::optional<double> end = monitor.now();
    if (end) monitor.endScoringAt(*end);
    if (lockstep) lockstep->open();  // bringing the graph down is not part of the mission
    if (end) {
      const auto t0 = SteadyClock::now();
      while (!monitor.heardPast(*end) && secondsSince(t0) < 2.0)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    *options->out << monitor.progressLine() << std::endl;
    MissionSummary summary = makeSummary(launch.name, launch.file, failure.empty(), failure, secondsSince(wall_start),
                                         monitor.statistics(), records, "");
    summary.aborted = interrupted;
    return summary;
  }

  // An interrupted flight ends in order: the supervisor shuts the jets down
  // (as an operator's e-stop) and simulated time goes on, the runner still
  // deciding in the lockstep, until every turbine is off. What happened, for
  // the summary.
  std::string shutDownJets() {
    shutting_down = true;
    const auto lit = [&] { return !monitor.holds(WaitCondition::JetsStopped); };
    if (!monitor.hasJetTelemetry()) return "no turbine telemetry: nothing to shut down";
    if (command_pub->matchedSubscriptions() == 0) return "no safety supervisor to shut the jets down";
    if (!lit()) return "the turbines were already off";
    if (const auto why = sendSafetyCommand(SafetyCommandKind::EmergencyStop, "mission " + launch.name + " interrupted");
        !why.empty())
      return "jets not shut down: " + why;
    *options->out << "[mission] interrupted: emergency stop sent, waiting for the turbines to stop" << std::endl;
    const std::string why = waitUntil([&] { return !lit(); }, options->shutdown_timeout_s, false, "turbines off");
    if (!why.empty()) return "jets shut down by the supervisor, but " + why;
    std::ostringstream m;
    m << "jets shut down by the supervisor, turbines off at t=" << monitor.now().value_or(kNaN) << " s";
    *options->out << "[mission] " << m.str() << std::endl;
    return m.str();
  }

  const LaunchConfig& launch;
  MissionConfig mission;
  LifecycleManager& manager;
  MissionMonitor monitor;
  const std::optional<RunnerLoop> loop;  // the lockstep loop the runner takes part in, if any
  Node node;
  std::unique_ptr<RunnerLockstep> lockstep;  // with `loop`
  std::optional<bool> coordinator_active;    // set by the mission's transitions of the loop's plant
  std::set<std::string> reported_late;
  std::vector<std::shared_ptr<SubscriptionBase>> subs;
  std::shared_ptr<Publisher<msg::SafetyCommandPubSubType>> command_pub;
  const MissionRunOptions* options = nullptr;
  bool interrupted = false;    // stop_requested ended the steps: the flight is aborted
  bool shutting_down = false;  // an interrupted flight is being brought to jets off
  SteadyClock::time_point wall_start, last_progress;
  bool abort_active = true;
  std::map<std::string, std::shared_ptr<ClientBase>> fault_clients;  // by service name
  std::shared_ptr<Publisher<msg::FaultInjectionPubSubType>> component_fault_pub;
  std::optional<double> last_fault_start;     // simulated start of the last requested fault
  std::optional<double> previous_step_start;  // simulated time the previous step began
  bool previous_was_fault = false;
  std::optional<double> wait_started;  // simulated time the last wait started counting from
};

MissionRunner::MissionRunner(Context& context, const LaunchConfig& launch, MissionConfig mission,
                             LifecycleManager& manager)
    : impl_(std::make_unique<Impl>(context, launch, std::move(mission), manager)) {}
MissionRunner::~MissionRunner() = default;
MissionSummary MissionRunner::run(const MissionRunOptions& options) { return impl_->run(options); }
MissionMonitor& MissionRunner::monitor() { return impl_->monitor; }

std::string summaryPathFor(const std::string& summary_flag, const std::string& bag_path) {
  if (!summary_flag.empty()) return summary_flag;
  if (!bag_path.empty()) {
    std::string b = bag_path;
    while (b.size() > 1 && b.back() == '/') b.pop_back();
    return b + ".mission.yaml";
  }
  return "";
}

int finishMission(MissionSummary& summary, const MissionRunOptions& options, const std::string& bag_path) {
  summary.bag_path = bag_path;
  *options.out << formatSummary(summary);
  const std::string path = summaryPathFor(options.summary_path, bag_path);
  if (!path.empty()) {
    try {
      writeSummaryYaml(summary, path);
      *options.out << "[mission] summary written to " << path << std::endl;
    } catch (const std::exception& e) {
      *options.out << "[mission] " << e.what() << std::endl;
      return 1;
    }
  }
  *options.out << std::flush;
  return summary.ok ? 0 : 1;
}

std::string takeSummaryFlag(std::vector<std::string>& argv) {
  std::string out;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    if (argv[i].rfind("--summary=", 0) == 0) {
      out = argv[i].substr(10);
      argv.erase(argv.begin() + static_cast<long>(i));
      --i;
    } else if (argv[i] == "--summary") {
      if (i + 1 >= argv.size() || argv[i + 1].rfind("-", 0) == 0) throw std::invalid_argument("--summary needs a FILE");
      out = argv[i + 1];
      argv.erase(argv.begin() + static_cast<long>(i), argv.begin() + static_cast<long>(i) + 2);
      --i;
    }
  }
  return out;
}

}  // namespace ironflight::mission
