// Hostile input against live nodes: the whole flight stack runs in a launcher
// child process (tests/hostile_input/config/stack_under_attack.yaml: lockstep,
// turbines lit, the flight controller active) while this process, another
// participant on the same domain (loopback), publishes on every topic a
// component subscribes to, one phase after the other, each bounded in count:
//   1. malformed CDR (truncated and garbage payloads of the topic's type);
//   2. enumerations out of their IDL range;
//   3. oversized sequences;
//   4. stale (older than the last accepted) and far-future stamps;
//   5. a flood at 100x the nominal rate (NaN setpoints, 1 kHz for 1 s);
//   6. NaN and inf in the fields of commands and estimates the controllers use.
// After phases 1-6 every component is still active and beating, each has
// counted what it refused (Heartbeat.rejected_inputs), and the supervisor has
// acted on none of it. Then 7: NaN on /imu, the supervisor's own raw input:
// its non_finite_input rule must shut the jets down, and the mission (which
// waits for exactly that) ends with the turbines off.
#include <gtest/gtest.h>
#include <geometry_msgs/msg/WrenchStampedPubSubTypes.h>
#include <ironflight_msgs/msg/ControllerStatusPubSubTypes.h>
#include <ironflight_msgs/msg/EstimatorHealthPubSubTypes.h>
#include <ironflight_msgs/msg/FlightReferencePubSubTypes.h>
#include <ironflight_msgs/msg/HeartbeatPubSubTypes.h>
#include <ironflight_msgs/msg/JetCommandPubSubTypes.h>
#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyCommandPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyEventPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyStatusPubSubTypes.h>
#include <ironflight_msgs/msg/TetherStatePubSubTypes.h>
#include <ironflight_msgs/msg/ThrustEstimatePubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <rosgraph_msgs/msg/ClockPubSubTypes.h>
#include <sensor_msgs/msg/ImuPubSubTypes.h>
#include <sensor_msgs/msg/JointStatePubSubTypes.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "ironflight/framework/generic.hpp"
#include "ironflight/framework/msg_conversions.hpp"
#include "ironflight/testing/dds_test_support.hpp"

using namespace ironflight::framework;
namespace msg = ironflight_msgs::msg;
using namespace std::chrono_literals;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const std::vector<std::string> kComponents = {"/plant",       "/base_estimator",    "/thrust_estimator",
                                              "/jet_control", "/safety_supervisor", "/flight_controller"};

// The launcher as a child process, its output collected by a thread.
class Launcher {
 public:
  explicit Launcher(const std::string& config) {
    const char* dir = std::getenv("IRONFLIGHT_BIN_DIR");
    const std::string program = std::string(dir ? dir : "build/bin") + "/ironflight";
    int fds[2];
    if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
    pid_ = fork();
    if (pid_ == 0) {
      dup2(fds[1], 1);
      dup2(fds[1], 2);
      close(fds[0]);
      execl(program.c_str(), program.c_str(), "launch", config.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fds[1]);
    reader_ = std::thread([this, fd = fds[0]] {
      FILE* in = fdopen(fd, "r");
      std::array<char, 4096> line{};
      while (fgets(line.data(), line.size(), in)) {
        std::lock_guard<std::mutex> lock(mutex_);
        out_ += line.data();
      }
      fclose(in);
    });
  }
  // Waits for the exit (at most `timeout`, then kills); the exit code, -1 when killed.
  int wait(std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    while (waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
        reader_.join();
        return -1;
      }
      std::this_thread::sleep_for(50ms);
    }
    reader_.join();
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string output() {
    std::lock_guard<std::mutex> lock(mutex_);
    return out_;
  }
  ~Launcher() {
    if (reader_.joinable()) wait(5s);
  }

 private:
  pid_t pid_ = -1;
  std::thread reader_;
  std::mutex mutex_;
  std::string out_;
};

// What this participant hears of the stack.
struct Observer {
  std::mutex mutex;
  std::map<std::string, msg::Heartbeat> heartbeats;  // latest per node
  std::vector<msg::SafetyEvent> events;
  double clock = 0.0;
  bool heard_fc_active() {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = heartbeats.find("/flight_controller");
    return it != heartbeats.end() && it->second.lifecycle_state_id() == 3;
  }
  double now() {
    std::lock_guard<std::mutex> lock(mutex);
    return clock;
  }
};

template <class PubSubT>
std::string ddsTypeName() {
  PubSubT t;
  return t.getName();
}

template <class PubSubT>
SerializedMessage serialize(typename PubSubT::type& m) {
  PubSubT t;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(t.getSerializedSizeProvider(&m)());
  if (!t.serialize(&m, &payload)) throw std::runtime_error("serialize failed");
  return {{payload.data, payload.data + payload.length}, 0};
}

}  // namespace

TEST(HostileInput, EveryComponentStaysUpCountsWhatItRefusedAndTheSupervisorActsOnlyWhereTheFlightIsAffected) {
  const int domain = ironflight::testing::isolatedDomainId();
  setenv("ROS_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  Launcher launcher("tests/hostile_input/config/stack_under_attack.yaml");

  Context ctx(ironflight::testing::isolatedOptions("hostile"));
  Node node(ctx, "hostile");
  Observer seen;
  auto hb_sub = node.createSubscription<msg::HeartbeatPubSubType>("/heartbeat", QosProfile::defaults().bestEffort(),
                                                                  [&](const msg::Heartbeat& h) {
                                                                    std::lock_guard<std::mutex> lock(seen.mutex);
                                                                    seen.heartbeats[h.node_name()] = h;
                                                                  });
  auto ev_sub = node.createSubscription<msg::SafetyEventPubSubType>(
      "/safety/events", QosProfile{}.reliable().keepLast(100), [&](const msg::SafetyEvent& e) {
        std::lock_guard<std::mutex> lock(seen.mutex);
        seen.events.push_back(e);
      });
  auto clock_sub = node.createSubscription<rosgraph_msgs::msg::ClockPubSubType>(
      "/clock", QosProfile::clock(), [&](const rosgraph_msgs::msg::Clock& c) {
        std::lock_guard<std::mutex> lock(seen.mutex);
        seen.clock = std::max(seen.clock, toSeconds(c.clock()));
      });
  Executor exec;
  exec.add(node);
  ironflight::testing::SpinThread spin(exec);

  ASSERT_TRUE(ironflight::testing::eventually([&] { return seen.heard_fc_active(); }, 120s))
      << "the flight controller never became active\n"
      << launcher.output();
  std::this_thread::sleep_for(1s);  // the controller past its first cycles

  const auto qos = QosProfile{}.reliable().keepLast(100);
  auto jp = [&](auto& pub) { return pub->matchedSubscriptions() > 0; };
  // Typed publishers for the phases that send well-formed but hostile samples.
  auto setpoint = node.createPublisher<msg::JetCommandPubSubType>("/jets/setpoint", qos);
  auto command = node.createPublisher<msg::JetCommandPubSubType>("/jets/command", qos);
  auto telemetry = node.createPublisher<msg::JetTelemetryPubSubType>("/jets/telemetry", qos);
  auto status = node.createPublisher<msg::SafetyStatusPubSubType>("/safety/status", qos);
  auto safety_command = node.createPublisher<msg::SafetyCommandPubSubType>("/safety/command", qos);
  auto health = node.createPublisher<msg::EstimatorHealthPubSubType>("/estimation/base/health", qos);
  auto heartbeat = node.createPublisher<msg::HeartbeatPubSubType>("/heartbeat", qos);
  auto joints = node.createPublisher<sensor_msgs::msg::JointStatePubSubType>("/joint_states", qos);
  auto joint_refs = node.createPublisher<sensor_msgs::msg::JointStatePubSubType>("/joint_references", qos);
  auto base = node.createPublisher<nav_msgs::msg::OdometryPubSubType>("/estimation/base", qos);
  auto camera = node.createPublisher<nav_msgs::msg::OdometryPubSubType>("/camera/odom", qos);
  auto thrust = node.createPublisher<msg::ThrustEstimatePubSubType>("/estimation/thrust", qos);
  auto imu = node.createPublisher<sensor_msgs::msg::ImuPubSubType>("/imu", qos);
  auto ft = node.createPublisher<geometry_msgs::msg::WrenchStampedPubSubType>("/ft/l_arm_jet_turbine", qos);
  ASSERT_TRUE(ironflight::testing::eventually(
      [&] {
        return jp(setpoint) && jp(command) && jp(telemetry) && jp(status) && jp(safety_command) && jp(health) &&
               jp(heartbeat) && jp(joints) && jp(joint_refs) && jp(base) && jp(camera) && jp(thrust) && jp(imu) &&
               jp(ft);
      },
      10s))
      << "a hostile publisher found no reader";

  // ---- 1. malformed CDR on every subscribed topic (a participant of its own: one type per name).
  {
    Context raw_ctx(ironflight::testing::isolatedOptions("hostile_raw"));
    Node raw(raw_ctx, "hostile_raw");
    const std::vector<std::pair<std::string, std::string>> topics = {
        {"/jets/setpoint", ddsTypeName<msg::JetCommandPubSubType>()},
        {"/jets/command", ddsTypeName<msg::JetCommandPubSubType>()},
        {"/jets/telemetry", ddsTypeName<msg::JetTelemetryPubSubType>()},
        {"/safety/status", ddsTypeName<msg::SafetyStatusPubSubType>()},
        {"/safety/command", ddsTypeName<msg::SafetyCommandPubSubType>()},
        {"/estimation/base/health", ddsTypeName<msg::EstimatorHealthPubSubType>()},
        {"/joint_states", ddsTypeName<sensor_msgs::msg::JointStatePubSubType>()},
        {"/joint_references", ddsTypeName<sensor_msgs::msg::JointStatePubSubType>()},
        {"/estimation/base", ddsTypeName<nav_msgs::msg::OdometryPubSubType>()},
        {"/camera/odom", ddsTypeName<nav_msgs::msg::OdometryPubSubType>()},
        {"/estimation/thrust", ddsTypeName<msg::ThrustEstimatePubSubType>()},
        {"/flight/reference", ddsTypeName<msg::FlightReferencePubSubType>()},
        {"/controller/status", ddsTypeName<msg::ControllerStatusPubSubType>()},
        {"/tether", ddsTypeName<msg::TetherStatePubSubType>()},
        {"/imu", ddsTypeName<sensor_msgs::msg::ImuPubSubType>()},
        {"/ft/l_arm_jet_turbine", ddsTypeName<geometry_msgs::msg::WrenchStampedPubSubType>()},
    };
    std::vector<std::unique_ptr<GenericPublisher>> pubs;
    for (const auto& [topic, type] : topics) pubs.push_back(std::make_unique<GenericPublisher>(raw, topic, type, qos));
    ASSERT_TRUE(ironflight::testing::eventually(
        [&] {
          for (const auto& p : pubs)
            if (p->matchedSubscriptions() == 0) return false;
          return true;
        },
        10s));
    std::mt19937 rng(7);
    for (int k = 0; k < 5; ++k) {
      for (auto& p : pubs) {
        SerializedMessage truncated{{0x00, 0x01, 0x00, 0x00, 0x10, 0x00}, 0};  // a header and two bytes
        SerializedMessage garbage{{0x00, 0x01, 0x00, 0x00}, 0};
        for (int b = 0; b < 64; ++b) garbage.data.push_back(static_cast<std::uint8_t>(0xf0 | (rng() & 0x0f)));
        p->publish(truncated);
        p->publish(garbage);
      }
    }
    std::this_thread::sleep_for(500ms);  // delivered before the participant goes
  }
  const double t = seen.now();
  // ---- 2. enumerations out of range
  for (int k = 0; k < 5; ++k) {
    msg::JetTelemetry tel;
    tel.header().stamp(toTimeMsg(seen.now()));
    tel.state({77, 77, 77, 77});
    telemetry->publish(tel);
    msg::SafetyStatus st;
    st.header().stamp(toTimeMsg(seen.now()));
    st.action(99);
    status->publish(st);
    msg::SafetyCommand sc;
    sc.command(200);
    safety_command->publish(sc);
    msg::EstimatorHealth eh;
    eh.header().stamp(toTimeMsg(seen.now()));
    eh.status(50);
    health->publish(eh);
    msg::Heartbeat hb;
    hb.node_name("/safety_supervisor");
    hb.lifecycle_state_id(200);
    heartbeat->publish(hb);
    msg::JetCommand jc;
    jc.header().stamp(toTimeMsg(seen.now()));
    jc.turbine_command({9, 9, 9, 9});
    command->publish(jc);
  }
  // ---- 3. oversized sequences
  {
    sensor_msgs::msg::JointState big;
    big.header().stamp(toTimeMsg(seen.now()));
    big.name(std::vector<std::string>(20000, "l_elbow"));
    big.position(std::vector<double>(20000, 0.0));
    for (int k = 0; k < 3; ++k) {
      joints->publish(big);
      joint_refs->publish(big);
    }
  }
  // ---- 4. stale and far-future stamps
  {
    nav_msgs::msg::Odometry o;
    o.pose().pose().orientation().w(1.0);
    for (double stamp : {0.001, t + 1000.0}) {
      o.header().stamp(toTimeMsg(stamp));
      base->publish(o);
      camera->publish(o);
      msg::JetCommand sp;
      sp.header().stamp(toTimeMsg(stamp));
      setpoint->publish(sp);
      geometry_msgs::msg::WrenchStamped w;
      w.header().stamp(toTimeMsg(stamp));
      ft->publish(w);
      sensor_msgs::msg::Imu i;
      i.header().stamp(toTimeMsg(stamp));
      i.orientation().w(1.0);
      imu->publish(i);
    }
  }
  // ---- 5. a flood: NaN setpoints at 100x the 10 Hz of the flight controller, for 1 s
  {
    msg::JetCommand sp;
    sp.throttle({kNaN, kNaN, kNaN, kNaN});
    const auto start = std::chrono::steady_clock::now();
    for (int k = 0; k < 1000; ++k) {
      sp.header().stamp(toTimeMsg(seen.now()));
      setpoint->publish(sp);
      std::this_thread::sleep_until(start + std::chrono::milliseconds(k + 1));
    }
  }
  // ---- 6. NaN and inf where the controllers read them
  {
    msg::JetCommand jc;
    jc.throttle({kNaN, std::numeric_limits<double>::infinity(), 10.0, 10.0});
    sensor_msgs::msg::JointState js;
    js.name({"l_elbow"});
    js.position({kNaN});
    for (int k = 0; k < 5; ++k) {
      jc.header().stamp(toTimeMsg(seen.now()));
      command->publish(jc);  // plant, thrust estimator, flight controller
      js.header().stamp(toTimeMsg(seen.now()));
      joint_refs->publish(js);  // plant
      joints->publish(js);      // flight controller, thrust estimator
    }
    // NaN estimates (/estimation/base, /estimation/thrust) go to the supervisor too,
    // which must act on them: they are sent in phase 7, with the IMU's.
  }
  std::this_thread::sleep_for(1500ms);  // heartbeats (10 Hz) carry the counts

  {
    std::lock_guard<std::mutex> lock(seen.mutex);
    for (const auto& e : seen.events)
      ADD_FAILURE() << "the supervisor acted on refused input: " << e.rule() << " (value " << e.value() << ")";
    for (const auto& name : kComponents) {
      auto it = seen.heartbeats.find(name);
      ASSERT_NE(it, seen.heartbeats.end()) << name << " never beat";
      EXPECT_EQ(it->second.lifecycle_state_id(), 3) << name << " is no longer active";
      EXPECT_GT(it->second.rejected_inputs(), 0u) << name << " counted nothing it refused";
      std::cout << "[ figure ] " << name << " rejected_inputs " << it->second.rejected_inputs() << std::endl;
    }
  }
  const std::uint64_t before = [&] {
    std::lock_guard<std::mutex> lock(seen.mutex);
    return seen.heartbeats["/flight_controller"].sequence_number();
  }();
  std::this_thread::sleep_for(500ms);
  {
    std::lock_guard<std::mutex> lock(seen.mutex);
    EXPECT_GT(seen.heartbeats["/flight_controller"].sequence_number(), before)
        << "the flight controller stopped beating";
  }

  // ---- 7. NaN on /imu and in the estimates: the supervisor's inputs; the flight is affected
  {
    sensor_msgs::msg::Imu i;
    i.orientation().w(kNaN);
    i.angular_velocity().x(kNaN);
    nav_msgs::msg::Odometry o;
    o.pose().pose().position().x(kNaN);
    o.pose().pose().orientation().w(1.0);
    msg::ThrustEstimate th;
    th.thrust({kNaN, kNaN, kNaN, kNaN});
    for (int k = 0; k < 5; ++k) {
      i.header().stamp(toTimeMsg(seen.now() + 0.002));
      imu->publish(i);
      o.header().stamp(toTimeMsg(seen.now() + 0.002));
      base->publish(o);
      th.header().stamp(toTimeMsg(seen.now() + 0.002));
      thrust->publish(th);
      std::this_thread::sleep_for(10ms);
    }
  }
  const int rc = launcher.wait(180s);
  const std::string out = launcher.output();
  std::cout << out.substr(
                   out.find("[mission] ===== summary") == std::string::npos ? 0 : out.find("[mission] ===== summary"))
            << std::flush;
  EXPECT_EQ(rc, 0) << "the mission did not end as expected:\n" << out;
  EXPECT_NE(out.find("expected action seen: non_finite_input JETS_SHUTDOWN"), std::string::npos);
  // Each kind of hostile input was refused by name somewhere (the nodes log the
  // first refusal of each topic and then each power of ten).
  for (const char* why :
       {"malformed CDR", "non-finite throttle", "turbine state 77 is not a defined value",
        "action 99 is not a defined value", "unknown safety command", "estimator status 50 is not a defined value",
        "lifecycle_state_id 200", "turbine_command 9 is not a defined value", "joint names has 20000 elements",
        "ahead of the node clock", "older than the last accepted", "non-finite base estimate",
        "non-finite joint position", "non-finite joint reference", "non-finite thrust"})
    EXPECT_NE(out.find(why), std::string::npos) << "no node logged a refusal for: " << why;
  bool shutdown = false;
  {
    std::lock_guard<std::mutex> lock(seen.mutex);
    for (const auto& e : seen.events)
      shutdown = shutdown ||
                 (e.rule() == "non_finite_input" && e.action() == msg::SafetyStatus_Constants::ACTION_JETS_SHUTDOWN);
  }
  EXPECT_TRUE(shutdown) << "no non_finite_input JETS_SHUTDOWN on /safety/events";
}
