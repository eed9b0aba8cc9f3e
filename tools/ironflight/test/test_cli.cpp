// The ironflight CLI against a launch in another process (manual mode): the
// operator's path to driving lifecycles, as 'ros2 lifecycle' would.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "ironflight/testing/dds_test_support.hpp"

namespace {

std::string bin() { return std::string(std::getenv("IRONFLIGHT_BIN_DIR")) + "/ironflight"; }

using ironflight::testing::ShellRun;
ShellRun run(const std::string& args) { return ironflight::testing::runIronflight(args); }

class CliAgainstManualLaunch : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("ROS_DOMAIN_ID", std::to_string(ironflight::testing::isolatedDomainId()).c_str(), 1);
    launcher_ = fork();
    if (launcher_ == 0) {
      const std::string b = bin();
      execl(b.c_str(), b.c_str(), "launch", "launch_configs/demo.yaml", "--manual", "--duration", "120",
            static_cast<char*>(nullptr));
      _exit(127);
    }
    // Wait until both lifecycle nodes are visible.
    for (int i = 0; i < 50; ++i) {
      const ShellRun r = run("lifecycle nodes --wait 1");
      if (r.out.find("/demo/listener") != std::string::npos && r.out.find("/demo/talker") != std::string::npos) return;
    }
    FAIL() << "the launched nodes never appeared";
  }
  void TearDown() override {
    kill(launcher_, SIGINT);
    int status = 0;
    waitpid(launcher_, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "launcher status " << status;
  }
  pid_t launcher_ = -1;
};

}  // namespace

TEST_F(CliAgainstManualLaunch, LifecycleVerbsDriveNodesInAnotherProcess) {
  EXPECT_EQ(run("lifecycle get /demo/talker").out, "unconfigured [1]\n");
  const ShellRun list = run("lifecycle list /demo/talker");
  EXPECT_EQ(list.out,
            "- configure [1]\n\tStart: unconfigured\n\tGoal: configuring\n"
            "- shutdown [5]\n\tStart: unconfigured\n\tGoal: shuttingdown\n");
  EXPECT_EQ(run("lifecycle set /demo/talker configure").out, "Transitioning successful\n");
  EXPECT_EQ(run("lifecycle set /demo/listener 1").out, "Transitioning successful\n");  // by id
  EXPECT_EQ(run("lifecycle get /demo/talker").out, "inactive [2]\n");
  EXPECT_EQ(run("lifecycle set demo/talker activate").rc, 0);
  EXPECT_EQ(run("lifecycle set /demo/listener activate").rc, 0);
  EXPECT_EQ(run("lifecycle get /demo/talker").out, "active [3]\n");

  const ShellRun bad = run("lifecycle set /demo/talker fly");
  EXPECT_EQ(bad.rc, 1);
  EXPECT_NE(bad.out.find("Unknown transition requested, available ones are:\n- deactivate [4]\n- shutdown [7]"),
            std::string::npos)
      << bad.out;
  const ShellRun missing = run("lifecycle get /nobody --timeout 1");
  EXPECT_EQ(missing.rc, 1);
  EXPECT_NE(missing.out.find("'/nobody/get_state' is not available"), std::string::npos) << missing.out;
  EXPECT_EQ(run("lifecycle set").rc, 2);  // usage error

  // The graph and the data, seen from a third process.
  const ShellRun nodes = run("node list");
  EXPECT_NE(nodes.out.find("/demo/talker\n"), std::string::npos) << nodes.out;
  EXPECT_EQ(nodes.out.find("_lifecycle_manager"), std::string::npos) << "hidden nodes are hidden";
  const ShellRun topics = run("topic list -t");
  EXPECT_NE(topics.out.find("/demo/chatter [std_msgs/msg/Header]"), std::string::npos) << topics.out;
  EXPECT_NE(topics.out.find("/demo/talker/transition_event [lifecycle_msgs/msg/TransitionEvent]"), std::string::npos)
      << topics.out;
  const ShellRun echo = run("topic echo /demo/chatter --once");
  EXPECT_EQ(echo.rc, 0);
  EXPECT_NE(echo.out.find("frame_id: hello "), std::string::npos) << echo.out;
  EXPECT_NE(echo.out.find("---"), std::string::npos);
  const ShellRun hz = run("topic hz /demo/chatter --duration 2.5");
  EXPECT_EQ(hz.rc, 0);
  const auto pos = hz.out.rfind("average rate: ");
  ASSERT_NE(pos, std::string::npos) << hz.out;
  const double rate = std::stod(hz.out.substr(pos + 14));
  EXPECT_GT(rate, 10.0);  // the demo talker publishes at 20 Hz
  EXPECT_LT(rate, 30.0);
}

// ironflight param, as ros2 param, against a node of another process: its
// parameters appear once configured; a set is checked, refused while active.
TEST_F(CliAgainstManualLaunch, ParamVerbsListGetSetAndDumpANodeOfAnotherProcess) {
  EXPECT_EQ(run("param list /demo/talker").out, "/demo/talker:\n");  // declared on configure
  ASSERT_EQ(run("lifecycle set /demo/talker configure").rc, 0);
  EXPECT_EQ(run("param list /demo/talker").out, "/demo/talker:\n  rate_hz\n");
  EXPECT_EQ(run("param get /demo/talker rate_hz").out, "Double value is: 20.0\n");  // demo.yaml's value
  const ShellRun set = run("param set /demo/talker rate_hz 12.5");
  EXPECT_EQ(set.rc, 0);
  EXPECT_EQ(set.out, "Set parameter successful\n");
  EXPECT_EQ(run("param get demo/talker rate_hz").out, "Double value is: 12.5\n");
  const ShellRun integer = run("param set /demo/talker rate_hz 30");
  EXPECT_EQ(integer.rc, 1);
  EXPECT_EQ(integer.out,
            "Setting parameter failed: Wrong parameter type, parameter {rate_hz} is of type {double}, setting it to "
            "{integer} is not allowed.\n");
  EXPECT_EQ(run("param set /demo/talker rate_hz 5000.0").out,
            "Setting parameter failed: Parameter {rate_hz} doesn't comply with floating point range.\n");
  const ShellRun unknown = run("param get /demo/talker nope");
  EXPECT_EQ(unknown.rc, 1);
  EXPECT_EQ(unknown.out, "Parameter not set.\n");
  EXPECT_EQ(run("param dump /demo/talker").out, "/demo/talker:\n  ros__parameters:\n    rate_hz: 12.5\n");
  ASSERT_EQ(run("lifecycle set /demo/talker activate").rc, 0);
  EXPECT_EQ(run("param set /demo/talker rate_hz 15.0").out,
            "Setting parameter failed: read on configure: deactivate and clean up, or set it before configure\n");
  const ShellRun missing = run("param list /nobody --timeout 1");
  EXPECT_EQ(missing.rc, 1);
  EXPECT_NE(missing.out.find("'/nobody/list_parameters' is not available"), std::string::npos) << missing.out;
}

// ironflight topic pub / topic info -v / service list / service call, as their ros2 counterparts, against the
// launched nodes and each other.
TEST_F(CliAgainstManualLaunch, TopicPubInfoAndServiceVerbs) {
  ASSERT_EQ(run("lifecycle set /demo/talker configure").rc, 0);
  ASSERT_EQ(run("lifecycle set /demo/listener configure").rc, 0);

  // What pub publishes, echo prints; pub prints what ros2 topic pub prints.
  ShellRun echoed{};
  std::thread echo([&] { echoed = run("topic echo /cli_test/chatter --count 1 --timeout 20"); });
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const ShellRun pub = run("topic pub -r 5 -t 10 /cli_test/chatter std_msgs/msg/String \"{data: hello from pub}\"");
  echo.join();
  EXPECT_EQ(pub.rc, 0) << pub.out;
  EXPECT_EQ(
      pub.out.rfind("publisher: beginning loop\npublishing #1: std_msgs.msg.String(data='hello from pub')\n\n", 0), 0u)
      << pub.out;
  EXPECT_NE(pub.out.find("publishing #10: "), std::string::npos) << pub.out;
  EXPECT_EQ(echoed.rc, 0) << echoed.out;
  EXPECT_EQ(echoed.out, "data: hello from pub\n---\n");

  // info -v: the talker's reliable, volatile writer and the listener's reader; a transient-local, best-effort pub.
  const ShellRun info = run("topic info -v /demo/chatter");
  EXPECT_EQ(info.rc, 0) << info.out;
  EXPECT_EQ(
      info.out.rfind("Type: std_msgs/msg/Header\n\nPublisher count: 1\n\nNode name: talker\nNode namespace: /demo\n"
                     "Topic type: std_msgs/msg/Header\nEndpoint type: PUBLISHER\nGID: ",
                     0),
      0u)
      << info.out;
  EXPECT_NE(info.out.find("QoS profile:\n  Reliability: RELIABLE\n  History (Depth): UNKNOWN\n  Durability: VOLATILE\n"
                          "  Lifespan: Infinite\n  Deadline: Infinite\n  Liveliness: AUTOMATIC\n"
                          "  Liveliness lease duration: Infinite\n\nSubscription count: 1\n\nNode name: listener\n"),
            std::string::npos)
      << info.out;
  EXPECT_NE(info.out.find("Endpoint type: SUBSCRIPTION\n"), std::string::npos) << info.out;
  EXPECT_EQ(run("topic info /demo/chatter").out,
            "Type: std_msgs/msg/Header\nPublisher count: 1\nSubscription count: 1\n");
  ShellRun latched{};
  std::thread latch([&] {
    latched =
        run("topic pub -n cli_latch --qos-reliability best_effort --qos-durability transient_local -r 2 -t 8 "
            "/cli_test/latched std_msgs/msg/String \"{data: kept}\"");
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const ShellRun latched_info = run("topic info -v /cli_test/latched");
  latch.join();
  EXPECT_EQ(latched.rc, 0) << latched.out;
  EXPECT_NE(latched_info.out.find("Node name: cli_latch\nNode namespace: /\n"), std::string::npos) << latched_info.out;
  EXPECT_NE(
      latched_info.out.find("  Reliability: BEST_EFFORT\n  History (Depth): UNKNOWN\n  Durability: TRANSIENT_LOCAL\n"),
      std::string::npos)
      << latched_info.out;
  const ShellRun unknown_topic = run("topic info /no/such/topic --wait 1.5");
  EXPECT_EQ(unknown_topic.rc, 1);
  EXPECT_NE(unknown_topic.out.find("Unknown topic '/no/such/topic'"), std::string::npos) << unknown_topic.out;

  // service list: each node's lifecycle and parameter services.
  const ShellRun services = run("service list -t");
  EXPECT_EQ(services.rc, 0) << services.out;
  for (const char* line : {"/demo/talker/get_state [lifecycle_msgs/srv/GetState]\n",
                           "/demo/talker/change_state [lifecycle_msgs/srv/ChangeState]\n",
                           "/demo/talker/list_parameters [rcl_interfaces/srv/ListParameters]\n",
                           "/demo/listener/set_parameters [rcl_interfaces/srv/SetParameters]\n"})
    EXPECT_NE(services.out.find(line), std::string::npos) << line << services.out;
  EXPECT_NE(run("service list").out.find("\n/demo/talker/get_state\n"), std::string::npos);

  // service call: the state, then a transition with request values.
  const ShellRun state = run("service call /demo/talker/get_state lifecycle_msgs/srv/GetState");
  EXPECT_EQ(state.rc, 0) << state.out;
  EXPECT_NE(state.out.find("requester: making request: lifecycle_msgs.srv.GetState_Request()\n\nresponse:\n"
                           "lifecycle_msgs.srv.GetState_Response(current_state=lifecycle_msgs.msg.State(id=2, "
                           "label='inactive'))\n\n"),
            std::string::npos)
      << state.out;
  const ShellRun activate =
      run("service call /demo/talker/change_state lifecycle_msgs/srv/ChangeState \"{transition: {id: 3}}\"");
  EXPECT_EQ(activate.rc, 0) << activate.out;
  EXPECT_NE(activate.out.find("requester: making request: lifecycle_msgs.srv.ChangeState_Request(transition="
                              "lifecycle_msgs.msg.Transition(id=3, label=''))\n"),
            std::string::npos)
      << activate.out;
  EXPECT_NE(activate.out.find("lifecycle_msgs.srv.ChangeState_Response(success=True)"), std::string::npos)
      << activate.out;
  EXPECT_EQ(run("lifecycle get /demo/talker").out, "active [3]\n");
  const ShellRun bad_field = run("service call /demo/talker/get_state lifecycle_msgs/srv/GetState \"{id: 1}\"");
  EXPECT_EQ(bad_field.rc, 1);
  EXPECT_NE(bad_field.out.find("Failed to populate field: "), std::string::npos) << bad_field.out;
  const ShellRun absent = run("service call /nobody/get_state lifecycle_msgs/srv/GetState --timeout 1");
  EXPECT_EQ(absent.rc, 1);
  EXPECT_NE(absent.out.find("service '/nobody/get_state' is not available"), std::string::npos) << absent.out;
}

// Every verb's usage errors in one format, exit code 2; values that are not what the type holds, exit code 1.
TEST(Cli, UsageErrorsAreUniform) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"topic pub --frob /x std_msgs/msg/String", "topic pub"},
      {"topic pub /x", "topic pub"},
      {"topic pub -1 -t 3 /x std_msgs/msg/String", "topic pub"},
      {"topic pub -r 0 /x std_msgs/msg/String", "topic pub"},
      {"topic info", "topic info"},
      {"topic", "topic"},
      {"service", "service"},
      {"service call /x", "service call"},
      {"service list --frob", "service list"},
      {"lifecycle get", "lifecycle get"},
      {"param set /x name", "param set"},
      {"node list --wait soon", "node list"},
      {"record --duration -1", "record"},
      {"bag info", "bag info"},
      {"launch --frob", "launch"},
      {"security create_enclave /tmp", "security create_enclave"},
  };
  for (const auto& [args, command] : cases) {
    const ShellRun r = run(args);
    EXPECT_EQ(r.rc, 2) << args << ": " << r.out;
    const std::string prefix = "ironflight " + command + ": ";
    EXPECT_EQ(r.out.rfind(prefix, 0), 0u) << args << ": " << r.out;
    EXPECT_NE(r.out.find(" (see 'ironflight " + command + " --help')\n"), std::string::npos) << args << ": " << r.out;
  }
  EXPECT_NE(run("topic pub --frob /x std_msgs/msg/String").out.find("--frob"), std::string::npos);
  EXPECT_NE(run("topic pub /x").out.find("message_type is required"), std::string::npos);
  const ShellRun not_a_map = run("topic pub /x std_msgs/msg/String \"[1, 2]\"");
  EXPECT_EQ(not_a_map.rc, 1);
  EXPECT_NE(not_a_map.out.find("The passed value needs to be a dictionary in YAML format"), std::string::npos)
      << not_a_map.out;
  const ShellRun no_field = run("topic pub -1 /x std_msgs/msg/String \"{text: hi}\"");
  EXPECT_EQ(no_field.rc, 1);
  EXPECT_NE(no_field.out.find("Failed to populate field: the message: std_msgs/msg/String has no field 'text' (it "
                              "has: data)"),
            std::string::npos)
      << no_field.out;
  const ShellRun wrong_kind = run("topic pub -1 /x std_msgs/msg/Header \"{stamp: {sec: soon}}\"");
  EXPECT_EQ(wrong_kind.rc, 1);
  EXPECT_NE(wrong_kind.out.find("field 'stamp.sec': 'soon' is not an integer"), std::string::npos) << wrong_kind.out;
  const ShellRun unknown_type = run("topic pub -1 /x std_msgs/msg/Nope");
  EXPECT_EQ(unknown_type.rc, 1) << unknown_type.out;
  for (const char* verb : {"topic pub", "topic info", "service", "service call", "record", "bag", "report", "param",
                           "params", "lifecycle set"}) {
    const ShellRun h = run(std::string(verb) + " --help");
    EXPECT_EQ(h.rc, 0) << verb;
    EXPECT_EQ(h.out.rfind("usage: ironflight " + std::string(verb), 0), 0u) << verb << ": " << h.out;
  }
}

TEST(Cli, BadInputGivesClearErrorsAndExitCodes) {
  EXPECT_EQ(run("").rc, 2);
  EXPECT_EQ(run("--help").rc, 0);
  EXPECT_EQ(run("frobnicate").rc, 2);
  EXPECT_EQ(run("topic").rc, 2);
  EXPECT_EQ(run("topic echo /x --count many").rc, 2);
  const ShellRun missing_file = run("launch /no/such/file.yaml");
  EXPECT_EQ(missing_file.rc, 1);
  EXPECT_NE(missing_file.out.find("/no/such/file.yaml: cannot open launch config"), std::string::npos);
  for (const char* verb : {"node", "topic", "lifecycle", "launch", "security"}) {
    const ShellRun h = run(std::string(verb) + " --help");
    EXPECT_EQ(h.rc, 0) << verb;
    EXPECT_NE(h.out.find("usage: ironflight"), std::string::npos) << verb;
  }
}

// ironflight security: a keystore, an enclave with and without a policy, the
// list, and usage errors (the files themselves: libs/security's test_security).
TEST(Cli, SecurityVerbsMakeAndListAKeystore) {
  std::string tmpl = "/tmp/ironflight_cli_security_XXXXXX";
  const std::string dir = mkdtemp(tmpl.data());
  const std::string ks = dir + "/keys", policy = dir + "/policy.xml";
  FILE* f = std::fopen(policy.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs(
      "<policy version=\"0.2.0\"><enclaves><enclave path=\"/ops/operator\"><profiles>\n"
      "<profile ns=\"/ops\" node=\"operator\"><topics publish=\"ALLOW\"><topic>/jets/setpoint</topic></topics>"
      "</profile></profiles></enclave></enclaves></policy>\n",
      f);
  std::fclose(f);
  EXPECT_EQ(run("security create_keystore " + ks).rc, 0);
  const ShellRun again = run("security create_keystore " + ks);
  EXPECT_EQ(again.rc, 1);
  EXPECT_NE(again.out.find(ks + ": already holds a keystore"), std::string::npos) << again.out;
  EXPECT_EQ(run("security create_enclave " + ks + " /flight_controller").rc, 0);
  const ShellRun with_policy = run("security create_enclave " + ks + " /ops/operator --policy " + policy);
  EXPECT_EQ(with_policy.rc, 0) << with_policy.out;
  const ShellRun not_in_policy = run("security create_enclave " + ks + " /other --policy " + policy);
  EXPECT_EQ(not_in_policy.rc, 1);
  EXPECT_NE(not_in_policy.out.find(policy + ": no <enclave path=\"/other\"> (it has: /ops/operator)"),
            std::string::npos)
      << not_in_policy.out;
  const ShellRun bad_name = run("security create_enclave " + ks + " flight");
  EXPECT_EQ(bad_name.rc, 1);
  EXPECT_NE(bad_name.out.find("invalid enclave name 'flight': it must start with '/'"), std::string::npos);
  EXPECT_EQ(run("security list_enclaves " + ks).out, "/flight_controller\n/ops/operator\n");
  EXPECT_EQ(run("security").rc, 2);
  EXPECT_EQ(run("security create_enclave " + ks).rc, 2);
  EXPECT_EQ(run("security list_enclaves " + ks + " --policy " + policy).rc, 2);
  const ShellRun help = run("security --help");
  EXPECT_EQ(help.rc, 0);
  EXPECT_NE(help.out.find("usage: ironflight security create_keystore DIR"), std::string::npos);
  std::system(("rm -rf " + dir).c_str());
}

namespace {

std::string readFile(const std::string& path) {
  std::string out;
  if (FILE* f = std::fopen(path.c_str(), "r")) {
    std::array<char, 4096> buf{};
    for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), f)) > 0;) out.append(buf.data(), n);
    std::fclose(f);
  }
  return out;
}

// Runs `args` with the ROS_SECURITY_* environment of a ROS 2 shell given that enclave (empty: unsecured).
ShellRun runAs(const std::string& keystore, const std::string& enclave, const std::string& args) {
  if (!enclave.empty()) {
    setenv("ROS_SECURITY_ENABLE", "true", 1);
    setenv("ROS_SECURITY_STRATEGY", "Enforce", 1);
    setenv("ROS_SECURITY_KEYSTORE", keystore.c_str(), 1);
    setenv("ROS_SECURITY_ENCLAVE_OVERRIDE", enclave.c_str(), 1);
  }
  const ShellRun r = run(args);
  for (const char* v :
       {"ROS_SECURITY_ENABLE", "ROS_SECURITY_STRATEGY", "ROS_SECURITY_KEYSTORE", "ROS_SECURITY_ENCLAVE_OVERRIDE"})
    unsetenv(v);
  return r;
}

}  // namespace

// generate_policy makes the enclaves of a launch config; the launch then runs secured from its security: section;
// the /observer enclave reads its data, the /operator enclave its lifecycle states, a shell without keys nothing.
TEST(Cli, SecuredLaunchFromAGeneratedPolicy) {
  setenv("ROS_DOMAIN_ID", std::to_string(ironflight::testing::isolatedDomainId()).c_str(), 1);
  std::string tmpl = "/tmp/ironflight_cli_secured_XXXXXX";
  const std::string dir = mkdtemp(tmpl.data());
  const std::string ks = dir + "/keys", config = dir + "/demo_secure.yaml", policy = dir + "/policy.xml";
  FILE* f = std::fopen(config.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs(("name: demo_secure\n"
              "security: {keystore: " +
              ks +
              ", strategy: Enforce, enclave: /demo_stack}\n"
              "components:\n"
              "  - {name: talker, type: demo/Talker, namespace: /demo, parameters: {rate_hz: 20.0}}\n"
              "  - {name: listener, type: demo/Listener, namespace: /demo}\n")
                 .c_str(),
             f);
  std::fclose(f);

  // Without the keystore, Enforce refuses to start and says why.
  const ShellRun refused = run("launch " + config + " --duration 1");
  EXPECT_EQ(refused.rc, 1);
  EXPECT_NE(refused.out.find("security (Enforce): keystore " + ks + " is not a directory"), std::string::npos)
      << refused.out;

  const ShellRun generated = run("security generate_policy " + config + " --output " + policy + " --keystore " + ks);
  ASSERT_EQ(generated.rc, 0) << generated.out;
  const std::string xml = readFile(policy);
  const auto talker = xml.find("<profile ns=\"/demo\" node=\"talker\">");
  ASSERT_NE(talker, std::string::npos) << xml;
  const auto talker_end = xml.find("</profile>", talker);
  const std::string talker_xml = xml.substr(talker, talker_end - talker);
  EXPECT_NE(talker_xml.find("<topics publish=\"ALLOW\">"), std::string::npos) << talker_xml;
  EXPECT_NE(talker_xml.find("<topic>/demo/chatter</topic>"), std::string::npos) << talker_xml;
  EXPECT_NE(talker_xml.find("<service>/demo/talker/change_state</service>"), std::string::npos) << talker_xml;
  EXPECT_EQ(talker_xml.find("/demo/listener/"), std::string::npos) << "the talker gets only its own names";
  EXPECT_EQ(run("security list_enclaves " + ks).out, "/demo_stack\n/observer\n/operator\n");

  const pid_t launcher = fork();
  if (launcher == 0) {
    const std::string b = bin();
    execl(b.c_str(), b.c_str(), "launch", config.c_str(), "--duration", "60", static_cast<char*>(nullptr));
    _exit(127);
  }
  const ShellRun observed = runAs(ks, "/observer", "topic echo /demo/chatter --count 1 --timeout 20");
  EXPECT_EQ(observed.rc, 0) << observed.out;
  EXPECT_NE(observed.out.find("frame_id: hello"), std::string::npos) << observed.out;
  const ShellRun state = runAs(ks, "/operator", "lifecycle get /demo/talker --timeout 10");
  EXPECT_EQ(state.out, "active [3]\n");
  const ShellRun observer_state = runAs(ks, "/observer", "lifecycle get /demo/talker --timeout 3");
  EXPECT_NE(observer_state.rc, 0) << "the observer may not call lifecycle services: " << observer_state.out;
  const ShellRun outsider = runAs(ks, "", "topic echo /demo/chatter --count 1 --timeout 3");
  EXPECT_EQ(outsider.rc, 1);
  EXPECT_NE(outsider.out.find("no publisher on '/demo/chatter'"), std::string::npos) << outsider.out;

  kill(launcher, SIGINT);
  int status = 0;
  waitpid(launcher, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "launcher status " << status;
  std::system(("rm -rf " + dir).c_str());
}
