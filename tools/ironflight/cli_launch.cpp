// ironflight launch FILE — runs a launch config: instantiates its components
// (all in this process, or one child process per `processes:` entry, inside
// a network namespace where one is named), then drives the lifecycle
// sequence with the lifecycle manager over the lifecycle_msgs services.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstring>
#include <iostream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli.hpp"
#include "cli_record.hpp"
#include "components.hpp"
#include "ironflight/framework/component_plugin.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/data_path.hpp"
#include "ironflight/framework/launch_config.hpp"
#include "ironflight/framework/lifecycle_manager.hpp"
#include "ironflight/mission/jet_shutdown.hpp"
#include "ironflight/mission/mission_runner.hpp"

namespace ironflight::cli {

using namespace framework;

namespace {
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0}, g_signal_count{0};
void onSignal(int s) {
  g_signal = s;
  ++g_signal_count;
  g_stop = true;
}

const char* kDescription =
    "Runs the components of a launch config (schema: docs/launch.md) and its lifecycle\n"
    "sequence. Processes named in the config run as child processes. A relative FILE not\n"
    "found from here is looked up in an installed tree's share/ironflight (launch_configs/...).\n"
    "The config's plugins: (out-of-tree component types, docs/writing_a_component.md) are\n"
    "loaded first, in every process.";
const char* kFooter =
    "A mission: section runs unless --manual; a lockstep plant then also waits for the mission\n"
    "runner's decisions (/_mission_runner, every 10 ms simulated): a mission repeats tick for tick.\n"
    "Ctrl-C or SIGTERM during a mission aborts it in order: the supervisor shuts the jets down,\n"
    "simulated time runs until every turbine is off (a second Ctrl-C stops waiting), the\n"
    "recording is closed and the summary says ABORTED. Without a mission the launcher sends the\n"
    "same emergency stop and waits (at most 30 s) for the turbines off before bringing the graph down.\n"
    "Exit code: 0 when every transition succeeded and the run ended normally; 128 + the signal\n"
    "for an aborted mission.";

ContextOptions contextOptions(const LaunchConfig& c, const ProcessConfig* p) {
  ContextOptions o = ContextOptions::fromEnvironment();
  if (c.domain_id >= 0) o.domain_id = c.domain_id;
  o.distro = parseRosDistro(c.distro);
  o.interfaces = p && !p->interfaces.empty() ? p->interfaces : c.interfaces;
  o.peers = p && !p->peers.empty() ? p->peers : c.peers;
  o.shared_memory = c.shared_memory;
  o.participant_name = c.name + (p ? "/" + p->name : "");
  if (c.security.present) {  // the config's security section; ROS_SECURITY_ENCLAVE_OVERRIDE still wins, as in rcl
    o.security.enabled = true;
    o.security.keystore = c.security.keystore;
    o.security.strategy = c.security.strategy;
  }
  o.enclave = p ? p->enclave : c.security.enclave;
  return o;
}

std::string fqName(const ComponentConfig& cc) { return fullyQualifiedNodeName(cc.name_space, cc.node_name); }

std::vector<std::unique_ptr<LifecycleNode>> instantiate(Context& ctx, const LaunchConfig& c, const ProcessConfig& p) {
  std::vector<std::unique_ptr<LifecycleNode>> nodes;
  for (const auto& name : p.components) {
    const ComponentConfig& cc = c.component(name);
    NodeOptions o;
    o.name_space = cc.name_space;
    o.remappings = cc.remappings;
    o.parameter_overrides = cc.parameters;
    try {
      nodes.push_back(ComponentRegistry::instance().create(cc.type, ctx, cc.node_name, o));
    } catch (const std::exception& e) {
      throw LaunchError(c.file + ":" + std::to_string(cc.line) + ": component '" + cc.name + "': " + e.what());
    }
  }
  return nodes;
}

// The executors of a launch's nodes. In wall-clock mode every node gets a
// single-threaded executor and thread of its own, as the fault rig runs them:
// a busy node (the MPC, a UKF) then never holds up another's /clock or timers
// (a shared two-thread executor started the flight controller's cycles up to
// 4 ms late). In lockstep the result does not depend on threads and one shared
// two-thread executor is faster (default mission: real-time factor 1.40
// against 1.16-1.22 with a thread per node): all nodes share it.
class NodeSpinners {
 public:
  explicit NodeSpinners(bool thread_per_node) : thread_per_node_(thread_per_node) {}
  // Adds a node; with a shared executor start() runs them all.
  void add(Node& node) {
    if (!thread_per_node_) {
      if (executors_.empty()) executors_.push_back({std::make_unique<Executor>(2), nullptr});
      executors_.front().first->add(node);
      shared_nodes_.push_back(&node);
      return;
    }
    auto e = std::make_unique<Executor>(1);
    e->add(node);
    Executor* raw = e.get();
    threads_.emplace_back([raw] { raw->spin(); });
    executors_.push_back({std::move(e), &node});
  }
  void start() {
    if (thread_per_node_ || executors_.empty() || !threads_.empty()) return;
    Executor* raw = executors_.front().first.get();
    threads_.emplace_back([raw] { raw->spin(); });
  }
  // Stops every executor and removes its node (the nodes stay alive).
  void stop() {
    for (auto& [e, node] : executors_) e->cancel();
    for (auto& t : threads_) t.join();
    for (auto& [e, node] : executors_)
      if (node) e->remove(*node);
    for (Node* n : shared_nodes_) executors_.front().first->remove(*n);
    threads_.clear();
    executors_.clear();
    shared_nodes_.clear();
  }
  ~NodeSpinners() { stop(); }

 private:
  bool thread_per_node_;
  std::vector<Node*> shared_nodes_;
  std::vector<std::pair<std::unique_ptr<Executor>, Node*>> executors_;
  std::vector<std::thread> threads_;
};

// The launch's child processes: reaps one that exits on its own (a crash),
// says so at once and remembers it for the mission summary.
class ChildWatch {
 public:
  void add(const std::string& name, pid_t pid) {
    std::lock_guard<std::mutex> lock(mutex_);
    children_.push_back({name, pid});
  }
  // Reaps the children that exited; true when one did.
  bool poll() {
    bool any = false;
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [name, pid] : children_) {
      int status = 0;
      if (pid <= 0 || waitpid(pid, &status, WNOHANG) != pid) continue;
      std::ostringstream what;
      what << "process '" << name << "' (pid " << pid << ") ";
      if (WIFSIGNALED(status))
        what << "killed by signal " << WTERMSIG(status) << " (" << strsignal(WTERMSIG(status)) << ")";
      else what << "exited with code " << WEXITSTATUS(status);
      std::cerr << "[launch] " << what.str() << ": it is gone, the others go on" << std::endl;
      lost_.push_back(what.str());
      lost_names_.push_back(name);
      pid = -1;
      any = true;
    }
    return any;
  }
  std::vector<std::string> lost() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return lost_;
  }
  std::vector<std::string> lostNames() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return lost_names_;
  }
  // SIGTERM to the ones left, then waits for them.
  void stopAll() {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [name, pid] : children_)
      if (pid > 0) kill(pid, SIGTERM);
    for (auto& [name, pid] : children_) {
      int status = 0;
      if (pid > 0) waitpid(pid, &status, 0);
      pid = -1;
    }
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::pair<std::string, pid_t>> children_;
  std::vector<std::string> lost_;
  std::vector<std::string> lost_names_;  // process names, for the bring-down
};

// Whether the nodes run in a lockstep loop (any of them acknowledges ticks; the
// plant, the coordinator, does not count itself): wall-clock mode otherwise.
bool inLockstep(const std::vector<std::unique_ptr<LifecycleNode>>& nodes) {
  for (const auto& n : nodes)
    if (n->lockstep()) return true;
  return false;
}

// Container mode: one process of a multi-process launch.
int runContainer(const LaunchConfig& c, const std::string& process_name) {
  const ProcessConfig* p = nullptr;
  for (const auto& pc : c.processes)
    if (pc.name == process_name) p = &pc;
  if (!p) throw LaunchError(c.file + ": no process named '" + process_name + "'");
  Context ctx(contextOptions(c, p));
  auto nodes = instantiate(ctx, c, *p);
  NodeSpinners spinners(!inLockstep(nodes));
  for (auto& n : nodes) spinners.add(*n);
  spinners.start();
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  spinners.stop();
  for (auto& n : nodes) {
    const auto s = n->currentState().id;
    if (s == LifecycleStateId::Active) n->deactivate();
    if (n->currentState().id != LifecycleStateId::Finalized) n->shutdown();
  }
  return 0;
}

pid_t spawn(const std::string& file, const ProcessConfig& p, bool manual) {
  char self[4096];
  const ssize_t len = readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (len <= 0) throw std::runtime_error("cannot find this program's path");
  self[len] = '\0';
  std::vector<std::string> args;
  if (!p.network_namespace.empty()) args = {"ip", "netns", "exec", p.network_namespace};
  args.insert(args.end(), {self, "launch", file, "--process", p.name});
  if (manual) args.push_back("--manual");  // the process's plant then waits for no mission runner
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    std::vector<char*> cargs;
    for (auto& a : args) cargs.push_back(a.data());
    cargs.push_back(nullptr);
    execvp(cargs[0], cargs.data());
    std::cerr << "ironflight launch: cannot start " << args[0] << ": " << std::strerror(errno) << "\n";
    _exit(127);
  }
  return pid;
}
}  // namespace

int launchCommand(const std::vector<std::string>& argv_in) {
  std::vector<std::string> argv = argv_in;
  // --record's DIR is optional and may be followed by the launch config: takeRecordFlag tells them apart (CLI11
  // would take the config for DIR); the option stays declared below for --help and completion.
  const auto record_flag = takeRecordFlag(argv);
  auto app = makeApp("launch", kDescription);
  app->footer(kFooter);
  std::string file, summary_flag, process;
  bool manual_flag = false, list_components = false, include_internal = false;
  app->add_flag("--list-components", list_components,
                "print the registered component types (with FILE: and its plugins') and exit");
  app->add_option("FILE", file, "launch config (YAML)");
  app->add_flag("--manual", manual_flag,
                "bring the graph up but leave every transition to the operator ('ironflight lifecycle set NODE "
                "configure', or ros2 lifecycle set)");
  auto* duration_option =
      app->add_option("--duration", "stop after S seconds (overrides run.duration; 0 = until Ctrl-C)")
          ->type_name("S")
          ->check(nonNegative());
  app->add_option("--record",
                  "record the whole run into a rosbag2 bag (default: run.record.path, else "
                  "recordings/<name>_<stamp>; docs/recording.md)")
      ->expected(0, 1)
      ->type_name("[DIR]");
  app->add_flag("--include-internal", include_internal,
                "with recording: also record the lockstep's /lockstep/ack traffic");
  app->add_option("--summary", summary_flag,
                  "with a mission: section, write the mission summary YAML there (default: next to the bag when "
                  "recording; docs/mission.md)")
      ->type_name("FILE");
  app->add_option("--process", process, "run one process of the config (how the launcher starts its children)")
      ->group("");
  if (!parse(*app, argv)) return 0;
  registerAllComponents();
  if (list_components) {
    if (!file.empty()) loadLaunchPlugins(loadLaunchConfig(resolveDataPath(file)));
    for (const auto& [type, desc] : ComponentRegistry::instance().types()) std::cout << type << "\t" << desc << "\n";
    return 0;
  }
  if (file.empty()) throw UsageError("FILE is required");
  LaunchConfig c = loadLaunchConfig(resolveDataPath(file));
  loadLaunchPlugins(c);  // child processes re-read the config, so they load the same plugins
  for (const auto& cc : c.components)
    if (!ComponentRegistry::instance().has(cc.type))
      throw LaunchError(c.file + ":" + std::to_string(cc.line) + ": unknown component type '" + cc.type +
                        "' (see 'ironflight launch --list-components')");
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  const mission::MissionConfig mission_config = mission::missionFromLaunchConfig(c);
  const bool manual = manual_flag || c.lifecycle_mode == "manual";
  // Every process alike: a plant in lockstep waits for the runner's decisions.
  if (mission_config.present && !manual) mission::joinMissionRunnerToLockstep(c);
  if (!process.empty()) return runContainer(c, process);

  const double duration = duration_option->count() ? duration_option->as<double>() : c.duration_s;
  const bool in_process = c.processes.size() == 1 && c.processes[0].network_namespace.empty();

  // The launcher's own context hosts the lifecycle manager (and, for a
  // single-process launch, the components themselves).
  Context ctx(contextOptions(c, in_process ? &c.processes[0] : nullptr));
  std::vector<std::unique_ptr<LifecycleNode>> local;
  ChildWatch children;
  if (in_process) {
    local = instantiate(ctx, c, c.processes[0]);
  } else {
    for (const auto& p : c.processes) {
      const pid_t pid = spawn(c.file, p, manual);
      children.add(p.name, pid);
      std::cout << "[launch] started process '" << p.name << "' (pid " << pid << ")"
                << (p.network_namespace.empty() ? "" : " in network namespace " + p.network_namespace) << std::endl;
    }
  }
  auto recorder = startLaunchRecording(c, record_flag, include_internal, contextOptions(c, nullptr));
  Node manager_node(ctx, "_lifecycle_manager", framework::toolNodeOptions());
  NodeSpinners spinners(!local.empty() && !inLockstep(local));
  for (auto& n : local) spinners.add(*n);
  spinners.add(manager_node);
  spinners.start();
  LifecycleManager manager(manager_node, std::chrono::milliseconds(static_cast<int>(c.transition_timeout_s * 1000)));

  std::vector<std::string> all_nodes;
  for (const auto& cc : c.components) all_nodes.push_back(fqName(cc));
  int rc = 0;
  auto stopAll = [&] {
    std::cout << "[launch] shutting down" << std::endl;
    // The nodes of a process that died are gone: no transition can reach them.
    std::vector<std::string> reachable;
    const auto gone = children.lostNames();
    for (const auto& p : c.processes) {
      if (std::find(gone.begin(), gone.end(), p.name) != gone.end()) continue;
      for (const auto& comp : p.components) reachable.push_back(fqName(c.component(comp)));
    }
    std::vector<std::string> down;
    for (const auto& n : all_nodes)
      if (std::find(reachable.begin(), reachable.end(), n) != reachable.end()) down.push_back(n);
    const auto r = manager.bringDown(down);
    if (!r.ok) std::cerr << "[launch] " << r.node << ": " << r.transition << " failed: " << r.message << std::endl;
    spinners.stop();
    children.stopAll();
    local.clear();
    finishLaunchRecording(recorder);
  };

  if (mission_config.present && !manual) {
    // The mission runner replaces lifecycle.sequence and ends the run (docs/mission.md).
    mission::MissionRunOptions mo;
    mo.stop_requested = [] { return g_stop.load(); };
    mo.force_stop_requested = [] { return g_signal_count.load() > 1; };
    mo.wall_limit_s = duration;
    mo.summary_path = summary_flag;
    mission::MissionRunner runner(ctx, c, mission_config, manager);
    // A crashed process is said at once; the mission goes on (what its loss
    // causes is for the supervisor and the mission's steps) and its summary lists it.
    std::atomic<bool> mission_done{false};
    std::thread watch([&] {
      while (!mission_done) {
        children.poll();
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    });
    mission::MissionSummary summary = runner.run(mo);
    mission_done = true;
    watch.join();
    children.poll();
    summary.lost_processes = children.lost();
    const std::string bag_path = recorder ? recorder->path() : "";
    stopAll();
    const int mission_rc = mission::finishMission(summary, mo, bag_path);
    // Aborted by a signal: the shell's convention, 128 + the signal.
    return summary.aborted && g_signal.load() ? 128 + g_signal.load() : mission_rc;
  }
  if (manual) {
    std::cout << "[launch] " << c.name << ": manual mode, " << all_nodes.size()
              << " nodes waiting for the operator:" << std::endl;
    for (const auto& n : all_nodes) std::cout << "  ironflight lifecycle set " << n << " configure" << std::endl;
  } else {
    for (const auto& step : c.sequence) {
      for (const auto& comp : step.components) {
        const std::string fq = fqName(c.component(comp));
        if (recorder && step.transition == "activate")
          recorder->waitUntilSubscribed(std::chrono::seconds(2), std::chrono::milliseconds(50));
        auto r = manager.transition(fq, step.transition);
        std::cout << "[launch] " << step.transition << " " << fq << ": " << (r.ok ? "ok" : "FAILED: " + r.message)
                  << std::endl;
        if (!r.ok) {
          rc = 1;
          g_stop = true;
          break;
        }
      }
      if (rc) break;
    }
  }
  const auto start = std::chrono::steady_clock::now();
  while (!g_stop) {
    if (duration > 0 && std::chrono::steady_clock::now() - start > std::chrono::duration<double>(duration)) break;
    if (children.poll()) {
      rc = 1;
      g_stop = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (g_signal.load() && !manual) {
    // Interrupted mid-run: nothing may be left burning (docs/mission.md, "Interrupted missions").
    std::cout << "[launch] interrupted: shutting the jets down before bringing the graph down" << std::endl;
    const auto r =
        mission::shutDownJets(manager_node, std::chrono::seconds(30), [] { return g_signal_count.load() > 1; });
    std::cout << "[launch] " << r.message << std::endl;
  }
  stopAll();
  return rc;
}

}  // namespace ironflight::cli
