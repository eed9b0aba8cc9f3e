// DDS-Security end to end (issue 23): real participants on loopback, each with
// its own enclave of one temporary keystore made by libs/security from a
// least-privilege policy. Every check is on what arrives (a node's received
// count, its lifecycle state, a discovered graph), never on what was sent.
//
//   /safety_supervisor  node safety_supervisor: subscribes /safety/command, publishes /safety/status
//   /plant              lifecycle node plant: subscribes /faults/inject, serves its lifecycle services
//   /operator           publishes /safety/command and /faults/inject, calls /plant/change_state, get_state
//   /observer           subscribes /safety/status and /heartbeat only
//   (no keys)           an unsecured participant doing what the operator does
#include <gtest/gtest.h>
#include <unistd.h>

#include <ironflight_msgs/msg/FaultInjectionPubSubTypes.h>
#include <ironflight_msgs/msg/HeartbeatPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyCommandPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyStatusPubSubTypes.h>
#include <lifecycle_msgs/srv/ChangeStatePubSubTypes.h>
#include <lifecycle_msgs/srv/GetStatePubSubTypes.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "ironflight/framework/lifecycle_node.hpp"
#include "ironflight/security/keystore.hpp"
#include "ironflight/security/policy.hpp"
#include "ironflight/testing/dds_test_support.hpp"

using namespace ironflight::framework;
using namespace std::chrono_literals;
using ironflight::testing::eventually;
using ironflight::testing::inGraph;
using ironflight::testing::isolatedOptions;
using ironflight::testing::SpinThread;
namespace fs = std::filesystem;
namespace sec = ironflight::security;
namespace msg = ironflight_msgs::msg;
namespace lm = lifecycle_msgs;
namespace SC = msg::SafetyCommand_Constants;

namespace {

using ChangeStateClient = Client<lm::srv::ChangeState_RequestPubSubType, lm::srv::ChangeState_ResponsePubSubType>;
using GetStateClient = Client<lm::srv::GetState_RequestPubSubType, lm::srv::GetState_ResponsePubSubType>;

// How long a refused path is watched: well beyond a secured delivery on a loaded 2-core machine (the tests first
// show one arrives, typically within a second of discovery).
constexpr auto kRefusalWindow = 3s;

// What every node serves besides its own endpoints: the six parameter services, /parameter_events and /rosout.
void allowParameterServices(sec::Profile& profile) {
  for (const char* s : {"~/describe_parameters", "~/get_parameter_types", "~/get_parameters", "~/list_parameters",
                        "~/set_parameters", "~/set_parameters_atomically"})
    profile.allow.reply.push_back(s);
  profile.allow.publish.push_back("/parameter_events");
  profile.allow.publish.push_back("/rosout");
}

// The least-privilege policy of the graph: each enclave allows exactly its node's endpoints.
sec::Policy graphPolicy() {
  sec::Policy p;
  {
    sec::Profile& s = p.enclave("/safety_supervisor").profile("/", "safety_supervisor");
    s.allow.subscribe = {"/safety/command"};
    s.allow.publish = {"/safety/status"};
  }
  {
    sec::Profile& s = p.enclave("/plant").profile("/", "plant");
    s.allow.subscribe = {"/faults/inject"};
    s.allow.publish = {"/heartbeat", "~/transition_event"};
    s.allow.reply = {"~/change_state", "~/get_state", "~/get_available_states", "~/get_available_transitions",
                     "~/get_transition_graph"};
  }
  {
    sec::Profile& s = p.enclave("/operator").profile("/", "operator");
    s.allow.publish = {"/safety/command", "/faults/inject"};
    s.allow.request = {"/plant/change_state", "/plant/get_state"};
  }
  {
    sec::Profile& s = p.enclave("/observer").profile("/", "observer");
    s.allow.subscribe = {"/safety/status", "/heartbeat"};
  }
  for (auto& e : p.enclaves)
    for (auto& profile : e.profiles) allowParameterServices(profile);
  return p;
}

msg::SafetyCommand command(std::uint8_t c, const std::string& reason) {
  msg::SafetyCommand m;
  m.command(c);
  m.reason(reason);
  return m;
}

msg::FaultInjection fault(const std::string& target) {
  msg::FaultInjection m;
  m.target(target);
  m.kind("flameout");
  return m;
}

lm::srv::ChangeState_Request transition(std::uint8_t id) {
  lm::srv::ChangeState_Request r;
  r.transition().id(id);
  return r;
}

bool hasTopic(const Context& ctx, const std::string& name) {
  for (const auto& t : ctx.topics())
    if (t.name == name) return true;
  return false;
}

// Stands in for the safety supervisor (same topics and types): counts the commands it receives, arms on ARM and
// disarms on DISARM, and publishes its state on /safety/status every 50 ms of wall time.
struct Supervisor {
  Context ctx;
  Node node;
  std::atomic<int> commands{0};
  std::atomic<bool> armed{false};
  std::shared_ptr<Subscription<msg::SafetyCommandPubSubType>> sub;
  std::shared_ptr<Publisher<msg::SafetyStatusPubSubType>> status;
  std::shared_ptr<Timer> timer;

  explicit Supervisor(const ContextOptions& o) : ctx(o), node(ctx, "safety_supervisor") {
    sub = node.createSubscription<msg::SafetyCommandPubSubType>(
        "/safety/command", QosProfile::defaults(),
        [this](const msg::SafetyCommand& m) {
          ++commands;
          if (m.command() == SC::ARM) armed = true;
          if (m.command() == SC::DISARM) armed = false;
        },
        CallbackThread::Middleware);
    status = node.createPublisher<msg::SafetyStatusPubSubType>("/safety/status", QosProfile::defaults());
    timer = node.createWallTimer(50ms, [this] {
      msg::SafetyStatus s;
      s.armed(armed.load());
      s.message("commands=" + std::to_string(commands.load()));
      status->publish(s);
    });
  }
};

// Stands in for the plant's fault port (/faults/inject, same type) on a lifecycle node (the change_state target).
struct Plant {
  Context ctx;
  LifecycleNode node;
  std::atomic<int> faults{0};
  std::shared_ptr<Subscription<msg::FaultInjectionPubSubType>> sub;

  explicit Plant(const ContextOptions& o) : ctx(o), node(ctx, "plant") {
    sub = node.createSubscription<msg::FaultInjectionPubSubType>(
        "/faults/inject", QosProfile::defaults(), [this](const msg::FaultInjection&) { ++faults; },
        CallbackThread::Middleware);
  }
  LifecycleStateId state() const { return node.currentState().id; }
};

// What an operator does (and, without keys, an intruder tries): command, inject, change the plant's state.
struct Commander {
  Context ctx;
  Node node;
  std::shared_ptr<Publisher<msg::SafetyCommandPubSubType>> cmd;
  std::shared_ptr<Publisher<msg::FaultInjectionPubSubType>> inject;
  std::shared_ptr<ChangeStateClient> change;
  std::shared_ptr<GetStateClient> get;

  Commander(const ContextOptions& o, const std::string& name) : ctx(o), node(ctx, name) {
    cmd = node.createPublisher<msg::SafetyCommandPubSubType>("/safety/command", QosProfile::defaults());
    inject = node.createPublisher<msg::FaultInjectionPubSubType>("/faults/inject", QosProfile::defaults());
    change = node.createClient<lm::srv::ChangeState_RequestPubSubType, lm::srv::ChangeState_ResponsePubSubType>(
        "/plant/change_state");
    get = node.createClient<lm::srv::GetState_RequestPubSubType, lm::srv::GetState_ResponsePubSubType>(
        "/plant/get_state");
  }
};

// The message of the SecurityError that constructing a Context with `o` throws ("" if it starts).
std::string refusal(const ContextOptions& o) {
  try {
    Context ctx(o);
  } catch (const SecurityError& e) {
    return e.what();
  }
  return "";
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class SecureGraph : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "ironflight_secure_graph_XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    keystore_ = dir_ / "keystore";
    sec::createKeystore(keystore_);
    const sec::Policy policy = graphPolicy();
    for (const auto& e : policy.enclaves) sec::createEnclave(keystore_, e.path, policy);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // Enforce, this keystore, enclave `enclave`.
  ContextOptions secured(const std::string& enclave, SecurityStrategy strategy = SecurityStrategy::Enforce) const {
    ContextOptions o = isolatedOptions(enclave.substr(1));
    o.enclave = enclave;
    o.security.enabled = true;
    o.security.strategy = strategy;
    o.security.keystore = keystore_.string();
    return o;
  }

  fs::path dir_;
  fs::path keystore_;
};

TEST_F(SecureGraph, ParticipantWithoutKeysSeesNothingAndChangesNothing) {
  Supervisor supervisor(secured("/safety_supervisor"));
  Plant plant(secured("/plant"));
  Commander op(secured("/operator"), "operator");
  ASSERT_TRUE(supervisor.ctx.security().secured);
  ASSERT_TRUE(plant.ctx.security().secured);
  ASSERT_TRUE(op.ctx.security().secured);
  Executor exec;
  exec.add(supervisor.node);
  exec.add(plant.node);
  SpinThread spin(exec);

  // Between secured participants everything arrives: the graph, the command, the fault, the transition.
  ASSERT_TRUE(eventually([&] { return inGraph(op.ctx, "/safety_supervisor") && inGraph(op.ctx, "/plant"); }, 30s));
  ASSERT_TRUE(
      eventually([&] { return op.cmd->matchedSubscriptions() > 0 && op.inject->matchedSubscriptions() > 0; }, 30s));
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(op.cmd->publish(command(SC::ARM, "operator")));
  ASSERT_TRUE(op.inject->publish(fault("jet/1")));
  ASSERT_TRUE(eventually([&] { return supervisor.commands == 1 && plant.faults == 1; }, 10s));
  const auto secured_delivery = std::chrono::steady_clock::now() - t0;
  EXPECT_TRUE(supervisor.armed);
  ASSERT_TRUE(op.change->waitForService(30s));
  const auto configured = op.change->call(transition(1), 10s);  // configure
  ASSERT_TRUE(configured.has_value());
  EXPECT_TRUE(configured->success());
  EXPECT_EQ(plant.state(), LifecycleStateId::Inactive);
  std::printf("secured delivery of a command and a fault: %.1f ms\n",
              std::chrono::duration<double, std::milli>(secured_delivery).count());

  // The participant without keys, on the same domain and loopback. Its own listener shows its commands are sent.
  ContextOptions plain = isolatedOptions("intruder");
  Commander intruder(plain, "intruder");
  ASSERT_FALSE(intruder.ctx.security().secured);
  std::atomic<int> own{0};
  auto own_sub = intruder.node.createSubscription<msg::SafetyCommandPubSubType>(
      "/safety/command", QosProfile::defaults(), [&](const msg::SafetyCommand&) { ++own; }, CallbackThread::Middleware);
  ASSERT_TRUE(eventually([&] { return intruder.cmd->matchedSubscriptions() > 0; }, 10s));  // its own listener

  // Over the window it keeps disarming and injecting; any arrival, or any sight of the secured graph, is a breach.
  int sent = 0;
  const bool breached = eventually(
      [&] {
        if (sent++ % 10 == 0) {
          intruder.cmd->publish(command(SC::DISARM, "intruder"));
          intruder.inject->publish(fault("jet/2"));
        }
        return supervisor.commands != 1 || !supervisor.armed || plant.faults != 1 ||
               inGraph(intruder.ctx, "/safety_supervisor") || inGraph(intruder.ctx, "/plant") ||
               inGraph(intruder.ctx, "/operator") || hasTopic(intruder.ctx, "/safety/status") ||
               hasTopic(intruder.ctx, "/heartbeat") || hasTopic(intruder.ctx, "/plant/transition_event");
      },
      kRefusalWindow);
  EXPECT_FALSE(breached);
  EXPECT_GT(own.load(), 0);  // it did send
  EXPECT_EQ(supervisor.commands, 1);
  EXPECT_TRUE(supervisor.armed);
  EXPECT_EQ(plant.faults, 1);
  // Only its own endpoints on those topics: nobody secured matches it.
  EXPECT_EQ(intruder.cmd->matchedSubscriptions(), 1);
  EXPECT_EQ(intruder.inject->matchedSubscriptions(), 0);
  for (const auto& n : intruder.ctx.nodes()) EXPECT_EQ(n.fullyQualified(), "/intruder");

  // Its activate request finds no server and changes nothing.
  EXPECT_FALSE(intruder.change->waitForService(std::chrono::duration_cast<std::chrono::nanoseconds>(kRefusalWindow)));
  EXPECT_FALSE(intruder.change->call(transition(3), 2s).has_value());
  EXPECT_EQ(plant.state(), LifecycleStateId::Inactive);
  EXPECT_EQ(supervisor.commands, 1);
  EXPECT_EQ(plant.faults, 1);
}

TEST_F(SecureGraph, ObserverReadsTelemetryButItsCommandWriterIsRefused) {
  Supervisor supervisor(secured("/safety_supervisor"));
  Plant plant(secured("/plant"));
  Context obs_ctx(secured("/observer"));
  ASSERT_TRUE(obs_ctx.security().secured);
  Node observer(obs_ctx, "observer");
  Executor exec;
  exec.add(supervisor.node);
  exec.add(plant.node);
  SpinThread spin(exec);

  std::atomic<int> statuses{0}, beats{0};
  auto status_sub = observer.createSubscription<msg::SafetyStatusPubSubType>(
      "/safety/status", QosProfile::defaults(), [&](const msg::SafetyStatus&) { ++statuses; },
      CallbackThread::Middleware);
  auto beat_sub = observer.createSubscription<msg::HeartbeatPubSubType>(
      "/heartbeat", QosProfile::defaults().bestEffort(),
      [&](const msg::Heartbeat& h) {
        if (h.node_name() == "/plant") ++beats;
      },
      CallbackThread::Middleware);
  // Telemetry arrives.
  EXPECT_TRUE(eventually([&] { return statuses > 3 && beats > 3; }, 30s))
      << "statuses " << statuses << ", heartbeats " << beats;

  // Fast DDS's access control refuses the DataWriter (and a service client) outside the allow rule.
  EXPECT_THROW(observer.createPublisher<msg::SafetyCommandPubSubType>("/safety/command", QosProfile::defaults()),
               std::runtime_error);
  EXPECT_THROW((observer.createClient<lm::srv::ChangeState_RequestPubSubType, lm::srv::ChangeState_ResponsePubSubType>(
                   "/plant/change_state")),
               std::runtime_error);
  // Nothing of the observer ever reaches the supervisor or the plant.
  EXPECT_FALSE(eventually([&] { return supervisor.commands != 0; }, kRefusalWindow));
  EXPECT_FALSE(supervisor.armed);
  EXPECT_EQ(plant.state(), LifecycleStateId::Unconfigured);
  EXPECT_GT(statuses, 3);  // still reading
}

TEST_F(SecureGraph, OperatorCommandAndLifecycleChangeGoThrough) {
  Supervisor supervisor(secured("/safety_supervisor"));
  Plant plant(secured("/plant"));
  Commander op(secured("/operator"), "operator");
  Context obs_ctx(secured("/observer"));
  Node observer(obs_ctx, "observer");
  Executor exec;
  exec.add(supervisor.node);
  exec.add(plant.node);
  SpinThread spin(exec);
  std::atomic<bool> seen_armed{false};
  auto status_sub = observer.createSubscription<msg::SafetyStatusPubSubType>(
      "/safety/status", QosProfile::defaults(),
      [&](const msg::SafetyStatus& s) {
        if (s.armed()) seen_armed = true;
      },
      CallbackThread::Middleware);

  ASSERT_TRUE(eventually([&] { return op.cmd->matchedSubscriptions() > 0; }, 30s));
  ASSERT_TRUE(op.cmd->publish(command(SC::ARM, "operator")));
  EXPECT_TRUE(eventually([&] { return supervisor.armed.load(); }, 10s));
  EXPECT_EQ(supervisor.commands, 1);
  EXPECT_TRUE(eventually([&] { return seen_armed.load(); }, 10s));  // and the observer reads it back

  ASSERT_TRUE(op.change->waitForService(30s));
  ASSERT_TRUE(op.get->waitForService(30s));
  const auto configured = op.change->call(transition(1), 10s);
  ASSERT_TRUE(configured.has_value());
  EXPECT_TRUE(configured->success());
  const auto activated = op.change->call(transition(3), 10s);
  ASSERT_TRUE(activated.has_value());
  EXPECT_TRUE(activated->success());
  EXPECT_EQ(plant.state(), LifecycleStateId::Active);
  const auto state = op.get->call(lm::srv::GetState_Request{}, 10s);
  ASSERT_TRUE(state.has_value());
  EXPECT_EQ(state->current_state().id(), 3);

  ASSERT_TRUE(op.cmd->publish(command(SC::DISARM, "operator")));
  EXPECT_TRUE(eventually([&] { return !supervisor.armed.load(); }, 10s));
  EXPECT_EQ(supervisor.commands, 2);
}

TEST_F(SecureGraph, EachRefusalNamesTheFileAndTheReason) {
  const fs::path other = dir_ / "other";
  sec::createKeystore(other);
  const sec::Policy policy = graphPolicy();
  auto make = [&](const std::string& name, const sec::EnclaveOptions& eo) {
    sec::Policy p = policy;
    p.enclaves[0].path = name;  // the supervisor's profile under another enclave name
    sec::createEnclave(keystore_, name, p, eo);
    return sec::enclaveDir(keystore_, name);
  };

  // A certificate from another CA.
  sec::EnclaveOptions foreign;
  foreign.identity_ca_keystore = other;
  const fs::path f = make("/foreign", foreign);
  EXPECT_EQ(refusal(secured("/foreign")), (f / "cert.pem").string() + ": not issued by " +
                                              (f / "identity_ca.cert.pem").string() +
                                              " (certificate signature failure)");

  // An expired certificate, refused under Permissive too (a file that is there must verify).
  sec::EnclaveOptions expired;
  expired.not_before = std::chrono::system_clock::from_time_t(1262304000);  // 2010-01-01
  expired.not_after = std::chrono::system_clock::from_time_t(1577836800);   // 2020-01-01
  const fs::path x = make("/expired", expired);
  const std::string expired_why =
      (x / "cert.pem").string() + ": certificate has expired (not after 2020-01-01 00:00:00 UTC)";
  EXPECT_EQ(refusal(secured("/expired")), expired_why);
  EXPECT_EQ(refusal(secured("/expired", SecurityStrategy::Permissive)), expired_why);

  // A tampered permissions file: the signed document's default turned to ALLOW.
  const fs::path t = make("/tampered", {});
  std::string p7s = slurp(t / "permissions.p7s");
  const auto at = p7s.find("<default>DENY</default>");
  ASSERT_NE(at, std::string::npos);
  p7s.replace(at, 23, "<default>ALLOW</default>");
  fs::remove(t / "permissions.p7s");
  std::ofstream(t / "permissions.p7s", std::ios::binary) << p7s;
  const std::string tampered = refusal(secured("/tampered"));
  EXPECT_EQ(tampered.rfind((t / "permissions.p7s").string() + ": signature does not verify against " +
                               (t / "permissions_ca.cert.pem").string(),
                           0),
            0u)
      << tampered;

  // A missing key: Enforce refuses, naming it.
  const fs::path k = make("/keyless", {});
  fs::remove(k / "key.pem");
  EXPECT_EQ(refusal(secured("/keyless")),
            "security (Enforce): " + (k / "key.pem").string() + ": missing (enclave '/keyless')");

  // The untouched enclave still starts secured.
  Context good(secured("/safety_supervisor"));
  EXPECT_TRUE(good.security().secured);
}

TEST_F(SecureGraph, EnforceWithoutKeystoreFailsPermissiveRunsUnsecuredSayingWhy) {
  ContextOptions o = isolatedOptions("nokeys");
  o.security.enabled = true;
  o.security.strategy = SecurityStrategy::Enforce;
  EXPECT_EQ(refusal(o), "security (Enforce): ROS_SECURITY_KEYSTORE is not set (no keystore)");

  o.security.strategy = SecurityStrategy::Permissive;
  Context ctx(o);
  EXPECT_FALSE(ctx.security().secured);
  EXPECT_EQ(ctx.security().warning,
            "security (Permissive): ROS_SECURITY_KEYSTORE is not set (no keystore); running without security");
}

}  // namespace
