// The node runtime over real Fast DDS participants (loopback only).
#include <gtest/gtest.h>

#include <builtin_interfaces/msg/TimePubSubTypes.h>
#include <ironflight_msgs/msg/HeartbeatPubSubTypes.h>
#include <lifecycle_msgs/msg/TransitionEventPubSubTypes.h>
#include <lifecycle_msgs/srv/ChangeStatePubSubTypes.h>
#include <lifecycle_msgs/srv/GetAvailableTransitionsPubSubTypes.h>
#include <lifecycle_msgs/srv/GetStatePubSubTypes.h>
#include <rosgraph_msgs/msg/ClockPubSubTypes.h>
#include <std_msgs/msg/HeaderPubSubTypes.h>

#include <atomic>
#include <mutex>

#include "ironflight/framework/lifecycle_manager.hpp"
#include "ironflight/framework/lifecycle_node.hpp"
#include "ironflight/framework/node.hpp"
#include "test_support.hpp"

using namespace ironflight::framework;
using namespace std::chrono_literals;
using ironflight::framework::testing::eventually;
using ironflight::framework::testing::isolatedOptions;
using ironflight::framework::testing::SpinThread;

namespace lm = lifecycle_msgs;

TEST(Runtime, PublishSubscribeBetweenTwoNodesOfOneProcess) {
  Context ctx(isolatedOptions());
  Node talker(ctx, "talker");
  Node listener(ctx, "listener", NodeOptions{"/robot", {}, {}, false});
  std::atomic<int> received{0};
  std::string frame;
  std::mutex m;
  auto sub = listener.createSubscription<std_msgs::msg::HeaderPubSubType>("/chatter", QosProfile::defaults(),
                                                                          [&](const std_msgs::msg::Header& h) {
                                                                            std::lock_guard<std::mutex> lock(m);
                                                                            frame = h.frame_id();
                                                                            ++received;
                                                                          });
  auto pub = talker.createPublisher<std_msgs::msg::HeaderPubSubType>("chatter");
  EXPECT_EQ(pub->topicName(), "/chatter");
  Executor exec;
  exec.add(listener);
  ASSERT_TRUE(eventually([&] { return pub->matchedSubscriptions() == 1; }));
  std_msgs::msg::Header h;
  h.frame_id("base_link");
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(pub->publish(h));
  EXPECT_TRUE(exec.spinUntil([&] { return received == 5; }, 5s));
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(frame, "base_link");
}

TEST(Runtime, RemappingAndNamespacesResolveTopics) {
  Context ctx(isolatedOptions());
  NodeOptions o;
  o.name_space = "/robot";
  o.remappings = {"imu:=/sensors/imu_raw"};
  Node node(ctx, "estimator", o);
  auto pub = node.createPublisher<std_msgs::msg::HeaderPubSubType>("imu");
  EXPECT_EQ(pub->topicName(), "/sensors/imu_raw");
  auto priv = node.createPublisher<std_msgs::msg::HeaderPubSubType>("~/status");
  EXPECT_EQ(priv->topicName(), "/robot/estimator/status");
  EXPECT_THROW(node.createPublisher<std_msgs::msg::HeaderPubSubType>("bad topic"), NameError);
  EXPECT_THROW(Node(ctx, "bad-name"), NameError);
  EXPECT_THROW(Node(ctx, "estimator", o), std::invalid_argument);  // duplicate in this process
}

TEST(Runtime, GraphIsSharedThroughRosDiscoveryInfo) {
  Context a(isolatedOptions("a"));
  Context b(isolatedOptions("b"));
  Node n1(a, "plant");
  Node n2(a, "supervisor", NodeOptions{"/safety", {}, {}, false});
  auto has = [&](const std::string& fq) {
    for (const auto& n : b.nodes())
      if (n.fullyQualified() == fq) return true;
    return false;
  };
  EXPECT_TRUE(eventually([&] { return has("/plant") && has("/safety/supervisor"); }));
  {
    Node n3(a, "late");
    EXPECT_TRUE(eventually([&] { return has("/late"); }));
  }
  EXPECT_TRUE(eventually([&] { return !has("/late"); }));
}

TEST(Runtime, DefaultParticipantAnnouncesOnlyLoopbackOrSharedMemory) {
  Context a(isolatedOptions("announcer"));
  Context b(isolatedOptions("observer"));
  ParticipantInfo seen;
  ASSERT_TRUE(eventually([&] {
    for (const auto& p : b.discoveredParticipants())
      if (p.name == "announcer") {
        seen = p;
        return true;
      }
    return false;
  }));
  EXPECT_EQ(seen.user_data, "enclave=/;");
  ASSERT_FALSE(seen.locators.empty());
  for (const auto& l : seen.locators) {
    EXPECT_FALSE(l.multicast) << l.text;
    EXPECT_TRUE(l.loopback || l.shared_memory) << l.text;
  }
}

TEST(Runtime, ServiceRequestReplyCorrelation) {
  Context server_ctx(isolatedOptions("server"));
  Context client_ctx(isolatedOptions("client"));
  Node server(server_ctx, "server");
  Node client_node(client_ctx, "client");
  auto srv = server.createService<lm::srv::ChangeState_RequestPubSubType, lm::srv::ChangeState_ResponsePubSubType>(
      "/toggle", [](const lm::srv::ChangeState_Request& req, lm::srv::ChangeState_Response& resp) {
        resp.success(req.transition().id() % 2 == 1);  // odd ids succeed
      });
  auto client =
      client_node.createClient<lm::srv::ChangeState_RequestPubSubType, lm::srv::ChangeState_ResponsePubSubType>(
          "/toggle");
  Executor exec;
  exec.add(server);
  SpinThread spinner(exec);
  ASSERT_TRUE(client->waitForService(10s));
  for (int id = 1; id <= 6; ++id) {
    lm::srv::ChangeState_Request req;
    req.transition().id(static_cast<std::uint8_t>(id));
    auto resp = client->call(req, 5s);
    ASSERT_TRUE(resp.has_value()) << "no reply for id " << id;
    EXPECT_EQ(resp->success(), id % 2 == 1) << id;
  }
  // Concurrent requests (as many as the service QoS depth of 10) are matched
  // to their own replies.
  std::vector<std::shared_future<lm::srv::ChangeState_Response>> futures;
  for (int id = 1; id <= 10; ++id) {
    lm::srv::ChangeState_Request req;
    req.transition().id(static_cast<std::uint8_t>(id));
    futures.push_back(client->asyncSend(req));
  }
  for (int id = 1; id <= 10; ++id) {
    ASSERT_EQ(futures[id - 1].wait_for(5s), std::future_status::ready);
    EXPECT_EQ(futures[id - 1].get().success(), id % 2 == 1);
  }
}

namespace {
class CountingNode : public LifecycleNode {
 public:
  using LifecycleNode::LifecycleNode;
  bool fail_activate = false;
  std::shared_ptr<Publisher<std_msgs::msg::HeaderPubSubType>> out;

 protected:
  CallbackResult on_configure(LifecycleStateId) override {
    out = createPublisher<std_msgs::msg::HeaderPubSubType>("~/out");
    return CallbackResult::Success;
  }
  CallbackResult on_activate(LifecycleStateId) override {
    if (fail_activate) {
      setError("activation refused by test");
      return CallbackResult::Failure;
    }
    return CallbackResult::Success;
  }
};
}  // namespace

TEST(Runtime, LifecycleServicesEventsAndManagedPublishers) {
  Context node_ctx(isolatedOptions("managed"));
  Context tool_ctx(isolatedOptions("tool"));
  CountingNode managed(node_ctx, "managed");
  Node tool(tool_ctx, "tool");
  Executor exec;
  exec.add(managed);
  SpinThread spinner(exec);

  std::mutex m;
  std::vector<lm::msg::TransitionEvent> events;
  auto ev_sub = tool.createSubscription<lm::msg::TransitionEventPubSubType>(
      "/managed/transition_event", QosProfile::defaults(), [&](const lm::msg::TransitionEvent& e) {
        std::lock_guard<std::mutex> lock(m);
        events.push_back(e);
      });
  Executor tool_exec;
  tool_exec.add(tool);

  auto change = tool.createClient<lm::srv::ChangeState_RequestPubSubType, lm::srv::ChangeState_ResponsePubSubType>(
      "/managed/change_state");
  auto get = tool.createClient<lm::srv::GetState_RequestPubSubType, lm::srv::GetState_ResponsePubSubType>(
      "/managed/get_state");
  auto avail =
      tool.createClient<lm::srv::GetAvailableTransitions_RequestPubSubType,
                        lm::srv::GetAvailableTransitions_ResponsePubSubType>("/managed/get_available_transitions");
  ASSERT_TRUE(change->waitForService(10s));
  ASSERT_TRUE(get->waitForService(10s));
  ASSERT_TRUE(avail->waitForService(10s));

  auto state = [&] { return get->call(lm::srv::GetState_Request{}, 5s)->current_state().id(); };
  EXPECT_EQ(state(), 1);
  auto request = [&](int id, const std::string& label) {
    lm::srv::ChangeState_Request req;
    req.transition().id(static_cast<std::uint8_t>(id));
    req.transition().label(label);
    return change->call(req, 5s)->success();
  };
  auto transitions = avail->call(lm::srv::GetAvailableTransitions_Request{}, 5s);
  ASSERT_TRUE(transitions.has_value());
  ASSERT_EQ(transitions->available_transitions().size(), 2u);
  EXPECT_EQ(transitions->available_transitions()[0].transition().label(), "configure");

  EXPECT_TRUE(request(1, ""));  // configure by id
  EXPECT_EQ(state(), 2);
  ASSERT_TRUE(managed.out);
  EXPECT_FALSE(managed.out->publish(std_msgs::msg::Header{}));  // inactive: dropped
  managed.fail_activate = true;
  EXPECT_FALSE(request(3, ""));  // activation fails -> stays inactive
  EXPECT_EQ(state(), 2);
  EXPECT_EQ(managed.lastError(), "activation refused by test");
  managed.fail_activate = false;
  EXPECT_TRUE(request(0, "activate"));  // by label
  EXPECT_EQ(state(), 3);
  EXPECT_TRUE(managed.out->publish(std_msgs::msg::Header{}));
  EXPECT_FALSE(request(1, ""));  // configure is not available when active
  EXPECT_FALSE(request(0, "no_such_transition"));
  EXPECT_EQ(state(), 3);

  // configure (2 events), failed activate (2), activate (2)
  EXPECT_TRUE(tool_exec.spinUntil(
      [&] {
        std::lock_guard<std::mutex> lock(m);
        return events.size() >= 6;
      },
      5s));
  {
    std::lock_guard<std::mutex> lock(m);
    ASSERT_GE(events.size(), 6u);
    EXPECT_EQ(events[0].start_state().id(), 1);
    EXPECT_EQ(events[0].goal_state().id(), 10);
    EXPECT_EQ(events[1].goal_state().id(), 2);
    EXPECT_EQ(events[5].goal_state().id(), 3);
  }
}

TEST(Runtime, SimulatedTimeDrivesTimers) {
  Context ctx(isolatedOptions());
  NodeOptions o;
  o.use_sim_time = true;
  Node sim_node(ctx, "sim_node", o);
  Node clock_node(ctx, "clock_source");
  auto clock_pub = clock_node.createPublisher<rosgraph_msgs::msg::ClockPubSubType>("/clock", QosProfile::clock());
  std::vector<std::int64_t> fired;
  auto timer = sim_node.createTimer(10ms, [&] { fired.push_back(sim_node.clock().nowNs()); });
  std::vector<std::int64_t> aligned;
  auto aligned_timer = sim_node.createTimer(
      10ms, [&] { aligned.push_back(sim_node.clock().nowNs()); }, TimerPhase::AlignedToPeriod);
  Executor exec;
  exec.add(sim_node);
  ASSERT_TRUE(eventually([&] { return clock_pub->matchedSubscriptions() == 1; }));
  exec.spinSome();
  EXPECT_TRUE(fired.empty());      // no /clock yet: simulated time is zero
  for (int k = 1; k <= 10; ++k) {  // 10 ticks of 5 ms
    rosgraph_msgs::msg::Clock c;
    c.clock().sec(0);
    c.clock().nanosec(static_cast<std::uint32_t>(k * 5000000));
    clock_pub->publish(c);
    const std::int64_t expected = k * 5000000LL;
    ASSERT_TRUE(exec.spinUntil([&] { return sim_node.clock().nowNs() == expected; }, 5s));
    exec.spinSome();
  }
  // Armed at 5 ms, then every 10 ms of simulated time: 15, 25, 35, 45.
  ASSERT_EQ(fired.size(), 4u);
  EXPECT_EQ(fired.front(), 15000000);
  EXPECT_EQ(fired.back(), 45000000);
  // Aligned: armed at 5 ms, then at the multiples of 10 ms: 10, 20, 30, 40, 50.
  ASSERT_EQ(aligned.size(), 5u);
  EXPECT_EQ(aligned.front(), 10000000);
  EXPECT_EQ(aligned.back(), 50000000);
}

// The supervisor's operator_heartbeat rule counts simulated seconds: faster than real time, the manager's wall-clock
// beats alone would come too far apart in simulated time, so it also beats every 100 ms of simulated time.
TEST(Runtime, LifecycleManagerBeatsForTheOperatorOnSimulatedTimeToo) {
  Context ctx(isolatedOptions());
  NodeOptions o;
  o.use_sim_time = true;
  Node manager_node(ctx, "manager", o);
  LifecycleManager manager(manager_node, std::chrono::milliseconds(1000));
  Node clock_node(ctx, "clock_source");
  auto clock_pub = clock_node.createPublisher<rosgraph_msgs::msg::ClockPubSubType>("/clock", QosProfile::clock());
  Node watcher(ctx, "watcher");
  std::mutex m;
  std::vector<std::int64_t> stamps;
  auto sub = watcher.createSubscription<ironflight_msgs::msg::HeartbeatPubSubType>(
      "/heartbeat", QosProfile::defaults().bestEffort(), [&](const ironflight_msgs::msg::Heartbeat& h) {
        if (h.node_name() != "/manager") return;
        std::lock_guard<std::mutex> lock(m);
        stamps.push_back(std::int64_t{h.header().stamp().sec()} * 1000000000 + h.header().stamp().nanosec());
      });
  Executor exec;
  exec.add(manager_node);
  exec.add(watcher);
  ASSERT_TRUE(eventually([&] { return clock_pub->matchedSubscriptions() == 1; }));
  // One simulated second in 10 ms steps, as fast as the node follows (a few wall beats at most).
  for (int k = 1; k <= 100; ++k) {
    rosgraph_msgs::msg::Clock c;
    c.clock().sec(k / 100);
    c.clock().nanosec(static_cast<std::uint32_t>((k % 100) * 10000000));
    clock_pub->publish(c);
    const std::int64_t expected = k * 10000000LL;
    ASSERT_TRUE(exec.spinUntil([&] { return manager_node.clock().nowNs() == expected; }, 5s));
    exec.spinSome();
  }
  exec.spinSome();
  std::lock_guard<std::mutex> lock(m);
  for (int bucket = 1; bucket < 10; ++bucket) {
    const auto in_bucket = std::count_if(stamps.begin(), stamps.end(), [&](std::int64_t t) {
      return t >= bucket * 100000000LL && t < (bucket + 1) * 100000000LL;
    });
    EXPECT_GE(in_bucket, 1) << "no operator heartbeat in simulated [" << bucket * 100 << ", " << (bucket + 1) * 100
                            << ") ms";
  }
}

TEST(Runtime, MultiThreadedExecutorRunsEntitiesInParallelButEachOneSerially) {
  Context ctx(isolatedOptions());
  Node pub_node(ctx, "pubs");
  Node sub_node(ctx, "subs");
  std::atomic<int> in_flight{0}, max_in_flight{0}, done{0};
  std::atomic<int> in_a{0}, in_b{0}, max_a{0}, max_b{0};
  auto body = [&](std::atomic<int>& mine, std::atomic<int>& mine_max) {
    const int now = ++in_flight;
    max_in_flight = std::max(max_in_flight.load(), now);
    const int m = ++mine;
    mine_max = std::max(mine_max.load(), m);
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
    --mine;
    --in_flight;
    ++done;
  };
  auto sa = sub_node.createSubscription<std_msgs::msg::HeaderPubSubType>(
      "/a", QosProfile::defaults(), [&](const std_msgs::msg::Header&) { body(in_a, max_a); });
  auto sb = sub_node.createSubscription<std_msgs::msg::HeaderPubSubType>(
      "/b", QosProfile::defaults(), [&](const std_msgs::msg::Header&) { body(in_b, max_b); });
  auto pa = pub_node.createPublisher<std_msgs::msg::HeaderPubSubType>("/a");
  auto pb = pub_node.createPublisher<std_msgs::msg::HeaderPubSubType>("/b");
  ASSERT_TRUE(eventually([&] { return pa->matchedSubscriptions() == 1 && pb->matchedSubscriptions() == 1; }));
  Executor exec(2);
  exec.add(sub_node);
  {
    SpinThread spin(exec);
    for (int i = 0; i < 4; ++i) {
      pa->publish(std_msgs::msg::Header{});
      pb->publish(std_msgs::msg::Header{});
    }
    EXPECT_TRUE(eventually([&] { return done == 8; }));
  }
  EXPECT_EQ(max_a, 1);  // one entity's callbacks never overlap
  EXPECT_EQ(max_b, 1);
  EXPECT_EQ(max_in_flight, 2);  // two entities did run at once
}

TEST(Runtime, MiddlewareThreadCallbacksNeedNoExecutor) {
  Context ctx(isolatedOptions());
  Node pub_node(ctx, "direct_pub");
  Node sub_node(ctx, "direct_sub");
  std::atomic<int> received{0};
  std::atomic<bool> on_caller_thread{false};
  const auto test_thread = std::this_thread::get_id();
  auto sub = sub_node.createSubscription<std_msgs::msg::HeaderPubSubType>(
      "/direct", QosProfile::defaults(),
      [&](const std_msgs::msg::Header&) {
        if (std::this_thread::get_id() == test_thread) on_caller_thread = true;
        ++received;
      },
      CallbackThread::Middleware);
  auto pub = pub_node.createPublisher<std_msgs::msg::HeaderPubSubType>("/direct");
  ASSERT_TRUE(eventually([&] { return pub->matchedSubscriptions() == 1; }));
  for (int i = 0; i < 3; ++i) pub->publish(std_msgs::msg::Header{});
  // No executor spins sub_node: the callbacks run in Fast DDS's thread
  // (or, within one participant, in the publishing thread).
  EXPECT_TRUE(eventually([&] { return received == 3; }));
  (void)on_caller_thread;
}
