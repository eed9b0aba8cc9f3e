// A lifecycle node in another process, then on another "host", driven
// through its ROS 2 lifecycle services with framework Clients.
//
// AcrossProcesses: interop_lifecycle_peer is a child process on loopback;
//   this test process calls /peer/change_state and /peer/get_state.
// AcrossNetworkNamespaces: two network namespaces joined by a veth pair
//   (10.231.0.1/30 <-> 10.231.0.2/30), shared memory off, the peer in one and
//   interop_lifecycle_driver in the other; needs root (skipped otherwise).
#include <gtest/gtest.h>
#include <std_msgs/msg/HeaderPubSubTypes.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>

#include "child_process.hpp"
#include "lifecycle_remote.hpp"
#include "ironflight/testing/dds_test_support.hpp"

using namespace ironflight::framework;
using namespace ironflight::interop;
using namespace std::chrono_literals;
using ironflight::testing::eventually;
using ironflight::testing::isolatedDomainId;
using ironflight::testing::isolatedOptions;
using ironflight::testing::SpinThread;

namespace {

std::optional<std::uint8_t> st(std::uint8_t s) { return s; }

}  // namespace

TEST(LifecycleAcrossProcesses, ConfigureActivateDeactivateCleanupShutdown) {
  const int domain = isolatedDomainId();
  ChildProcess peer({INTEROP_LIFECYCLE_PEER, "--domain", std::to_string(domain), "--name", "peer"});
  ASSERT_TRUE(peer.waitForLine("ready", 10s).has_value()) << peer.transcript();

  Context ctx(isolatedOptions("lifecycle_test"));
  Node node(ctx, "lifecycle_test_driver");
  std::mutex m;
  int chatter = 0;
  std::int32_t last_sec = -1;
  auto sub = node.createSubscription<std_msgs::msg::HeaderPubSubType>("/peer/chatter", QosProfile::defaults(),
                                                                      [&](const std_msgs::msg::Header& h) {
                                                                        std::lock_guard<std::mutex> lock(m);
                                                                        if (h.frame_id() == "peer_chatter") {
                                                                          ++chatter;
                                                                          last_sec = h.stamp().sec();
                                                                        }
                                                                      });
  auto count = [&] {
    std::lock_guard<std::mutex> lock(m);
    return chatter;
  };
  LifecycleRemote remote(node, "/peer");
  Executor exec;
  exec.add(node);
  SpinThread spinner(exec);
  ASSERT_TRUE(remote.waitForServices(20s)) << "no /peer/change_state + /peer/get_state";

  EXPECT_EQ(remote.state(), st(state::kUnconfigured));
  EXPECT_EQ(remote.change(transition::kConfigure), std::optional<bool>(true));
  EXPECT_EQ(remote.state(), st(state::kInactive));
  // The chatter publisher exists now but is managed: nothing while inactive.
  ASSERT_TRUE(eventually([&] { return sub->matchedPublishers() > 0; }, 10s));
  std::this_thread::sleep_for(400ms);
  EXPECT_EQ(count(), 0) << "an inactive node published";

  EXPECT_EQ(remote.change(transition::kActivate), std::optional<bool>(true));
  EXPECT_EQ(remote.state(), st(state::kActive));
  EXPECT_TRUE(eventually([&] { return count() >= 3; }, 10s)) << "no chatter from the active node";
  {
    std::lock_guard<std::mutex> lock(m);
    EXPECT_GE(last_sec, 2);  // the peer's counter, in order
  }
  // A transition that is not valid from active is refused, state unchanged.
  EXPECT_EQ(remote.change(transition::kConfigure), std::optional<bool>(false));
  EXPECT_EQ(remote.state(), st(state::kActive));

  EXPECT_EQ(remote.change(transition::kDeactivate), std::optional<bool>(true));
  EXPECT_EQ(remote.state(), st(state::kInactive));
  std::this_thread::sleep_for(200ms);  // samples already on the way
  const int after_deactivate = count();
  std::this_thread::sleep_for(400ms);
  EXPECT_EQ(count(), after_deactivate) << "a deactivated node kept publishing";

  EXPECT_EQ(remote.change(transition::kCleanup), std::optional<bool>(true));
  EXPECT_EQ(remote.state(), st(state::kUnconfigured));
  EXPECT_EQ(remote.change(transition::kUnconfiguredShutdown), std::optional<bool>(true));
  EXPECT_EQ(remote.state(), st(state::kFinalized));

  peer.stop();
  EXPECT_EQ(peer.wait(1s), std::optional<int>(0));
  const auto last = peer.waitForLine("stopping", 2s);  // its last line, still in the pipe
  EXPECT_EQ(last, std::optional<std::string>("stopping in state 4")) << peer.transcript();
}

// The same walk with the ironflight CLI (`ironflight lifecycle set/get`, the
// ros2 lifecycle equivalent) as the driving process. The CLI is another
// block's program: the test runs it from IRONFLIGHT_BIN_DIR when it is built.
TEST(LifecycleAcrossProcesses, IronflightCliSetAndGet) {
  const char* bin_dir = std::getenv("IRONFLIGHT_BIN_DIR");
  const std::string cli = std::string(bin_dir ? bin_dir : "build/bin") + "/ironflight";
  if (access(cli.c_str(), X_OK) != 0) GTEST_SKIP() << cli << " is not built";
  const std::string domain = std::to_string(isolatedDomainId());
  ChildProcess peer({INTEROP_LIFECYCLE_PEER, "--domain", domain, "--name", "peer"});
  ASSERT_TRUE(peer.waitForLine("ready", 10s).has_value()) << peer.transcript();
  // Runs the CLI in the peer's domain; its exit status and first stdout line.
  auto run = [&](const std::vector<std::string>& args) {
    std::vector<std::string> argv = {cli, "lifecycle"};
    argv.insert(argv.end(), args.begin(), args.end());
    argv.push_back("--timeout");
    argv.push_back("15");
    ChildProcess p(argv, {"ROS_DOMAIN_ID=" + domain});
    const auto line = p.readLine(30s);
    const auto status = p.wait(30s);
    return std::make_pair(status.value_or(-1), line.value_or(""));
  };
  using Result = std::pair<int, std::string>;
  EXPECT_EQ(run({"get", "/peer"}), Result(0, "unconfigured [1]"));
  EXPECT_EQ(run({"set", "/peer", "configure"}), Result(0, "Transitioning successful"));
  EXPECT_EQ(run({"get", "/peer"}), Result(0, "inactive [2]"));
  EXPECT_EQ(run({"set", "/peer", "3"}), Result(0, "Transitioning successful"));  // activate, by id
  EXPECT_EQ(run({"get", "/peer"}), Result(0, "active [3]"));
  EXPECT_EQ(run({"set", "/peer", "configure"}).first, 1);  // not available from active
  EXPECT_EQ(run({"set", "/peer", "deactivate"}), Result(0, "Transitioning successful"));
  EXPECT_EQ(run({"set", "/peer", "cleanup"}), Result(0, "Transitioning successful"));
  EXPECT_EQ(run({"set", "/peer", "shutdown"}), Result(0, "Transitioning successful"));
  EXPECT_EQ(run({"get", "/peer"}), Result(0, "finalized [4]"));
}

// Two network namespaces joined by a veth pair: two "hosts" of our own.
class LifecycleAcrossNetworkNamespaces : public ::testing::Test {
 protected:
  static constexpr const char* kAddress1 = "10.231.0.1";
  static constexpr const char* kAddress2 = "10.231.0.2";

  void SetUp() override {
    const std::string id = std::to_string(getpid());
    ns1_ = "ifl-a-" + id;
    ns2_ = "ifl-b-" + id;
    veth1_ = "iflva" + id.substr(0, 9);  // interface names: at most 15 characters
    veth2_ = "iflvb" + id.substr(0, 9);
    removeNamespaces();  // leftovers of an earlier run with this pid
    if (sh("ip netns add " + ns1_) != 0) {
      GTEST_SKIP() << "cannot create network namespaces here (needs root and CAP_SYS_ADMIN; "
                      "`ip netns add` failed), so the across-hosts test does not run";
    }
    created_ = true;
    const std::vector<std::string> steps = {
        "ip netns add " + ns2_,
        "ip link add " + veth1_ + " type veth peer name " + veth2_,
        "ip link set " + veth1_ + " netns " + ns1_,
        "ip link set " + veth2_ + " netns " + ns2_,
        "ip -n " + ns1_ + " addr add " + kAddress1 + "/30 dev " + veth1_,
        "ip -n " + ns2_ + " addr add " + kAddress2 + "/30 dev " + veth2_,
        "ip -n " + ns1_ + " link set lo up",
        "ip -n " + ns2_ + " link set lo up",
        "ip -n " + ns1_ + " link set " + veth1_ + " up",
        "ip -n " + ns2_ + " link set " + veth2_ + " up",
    };
    for (const auto& s : steps) ASSERT_EQ(sh(s), 0) << "failed: " << s;
  }

  void TearDown() override {
    if (created_) removeNamespaces();
  }

  void removeNamespaces() {
    // Deleting a namespace deletes the veth end inside it, and so the pair.
    sh("ip netns del " + ns1_ + " 2>/dev/null");
    sh("ip netns del " + ns2_ + " 2>/dev/null");
    sh("ip link del " + veth1_ + " 2>/dev/null");
  }

  static int sh(const std::string& cmd) {
    const int r = std::system(cmd.c_str());
    return WIFEXITED(r) ? WEXITSTATUS(r) : -1;
  }

  // Bytes the veth end in ns1 has sent and received.
  std::uint64_t vethBytes() const {
    std::uint64_t total = 0;
    for (const char* dir : {"rx_bytes", "tx_bytes"}) {
      const std::string cmd = "ip netns exec " + ns1_ + " cat /sys/class/net/" + veth1_ + "/statistics/" + dir;
      FILE* p = popen(cmd.c_str(), "r");
      if (!p) continue;
      unsigned long long v = 0;
      if (std::fscanf(p, "%llu", &v) == 1) total += v;
      pclose(p);
    }
    return total;
  }

  std::string ns1_, ns2_, veth1_, veth2_;
  bool created_ = false;
};

TEST_F(LifecycleAcrossNetworkNamespaces, TopicAndLifecycleServicesCrossTheVeth) {
  const std::string domain = std::to_string(isolatedDomainId());
  const std::uint64_t bytes_before = vethBytes();
  ChildProcess peer({"ip", "netns", "exec", ns1_, INTEROP_LIFECYCLE_PEER, "--domain", domain, "--interface", kAddress1,
                     "--peer", kAddress2, "--no-shm"});
  ASSERT_TRUE(peer.waitForLine("ready", 10s).has_value()) << peer.transcript();
  ChildProcess driver({"ip", "netns", "exec", ns2_, INTEROP_LIFECYCLE_DRIVER, "--domain", domain, "--interface",
                       kAddress2, "--peer", kAddress1, "--no-shm", "--target", "/peer"});
  ASSERT_TRUE(driver.waitForLine("done", 60s).has_value()) << "driver did not finish:\n" << driver.transcript();
  EXPECT_EQ(driver.wait(10s), std::optional<int>(0));

  std::map<std::string, std::string> seen;
  std::istringstream lines(driver.transcript());
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    for (std::string w; words >> w;) {
      const auto eq = w.find('=');
      if (eq != std::string::npos) seen[w.substr(0, eq)] = w.substr(eq + 1);
    }
  }
  const std::string t = driver.transcript();
  EXPECT_EQ(seen["services_ready"], "1") << t;
  EXPECT_EQ(seen["initial_state"], "1") << t;
  EXPECT_EQ(seen["configure_success"], "1") << t;
  EXPECT_EQ(seen["configure_state"], "2") << t;
  EXPECT_EQ(seen["activate_success"], "1") << t;
  EXPECT_EQ(seen["activate_state"], "3") << t;
  EXPECT_EQ(seen["chatter_received"], "1") << t;
  EXPECT_EQ(seen["chatter_frame_id"], "peer_chatter") << t;
  EXPECT_EQ(seen["pong_received"], "1") << t;
  EXPECT_EQ(seen["pong_frame_id"], "pong:ping_from_driver") << t;
  EXPECT_EQ(seen["pong_sec"], "31415") << t;
  EXPECT_EQ(seen["deactivate_success"], "1") << t;
  EXPECT_EQ(seen["deactivate_state"], "2") << t;
  EXPECT_EQ(seen["cleanup_success"], "1") << t;
  EXPECT_EQ(seen["cleanup_state"], "1") << t;
  EXPECT_EQ(seen["shutdown_success"], "1") << t;
  EXPECT_EQ(seen["shutdown_state"], "4") << t;

  peer.stop();
  EXPECT_EQ(peer.wait(1s), std::optional<int>(0));
  const auto last = peer.waitForLine("stopping", 2s);  // its last line, still in the pipe
  EXPECT_EQ(last, std::optional<std::string>("stopping in state 4")) << peer.transcript();
  // The two processes share no loopback and no shared memory: everything
  // went over the veth (discovery, services, topic: far more than 10 kB).
  const std::uint64_t bytes = vethBytes() - bytes_before;
  std::cout << "veth bytes (rx + tx in " << ns1_ << "): " << bytes << std::endl;
  EXPECT_GT(bytes, 10000u) << "veth carried only " << bytes << " bytes";
}
