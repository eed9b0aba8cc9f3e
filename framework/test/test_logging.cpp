// Node logging as rclcpp's (levels, thresholds, rcutils' console format, every
// line on /rosout read back by a plain Fast DDS reader of rcl_interfaces/msg/Log),
// and callbacks that throw: a lifecycle node goes through error processing, a
// plain node logs and skips the run; the process goes on.
#include <gtest/gtest.h>

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <rcl_interfaces/msg/LogPubSubTypes.h>
#include <std_msgs/msg/HeaderPubSubTypes.h>
#include <lifecycle_msgs/srv/GetStatePubSubTypes.h>

#include <atomic>
#include <regex>
#include <string>
#include <vector>

#include "ironflight/framework/lifecycle_node.hpp"
#include "ironflight/testing/dds_test_support.hpp"

using namespace ironflight::framework;
using namespace std::chrono_literals;
using ironflight::testing::eventually;
using ironflight::testing::isolatedOptions;
namespace fdds = eprosima::fastdds::dds;

TEST(Logging, LevelsParseAsRosLevelsAndNodeLoggerNamesAsRclcppForms) {
  EXPECT_EQ(static_cast<int>(LogLevel::Debug), 10);
  EXPECT_EQ(static_cast<int>(LogLevel::Fatal), 50);
  EXPECT_EQ(parseLogLevel("DEBUG"), LogLevel::Debug);
  EXPECT_EQ(parseLogLevel("warn"), LogLevel::Warn);
  EXPECT_EQ(parseLogLevel("40"), LogLevel::Error);
  EXPECT_EQ(parseLogLevel("loud"), std::nullopt);
  EXPECT_STREQ(logLevelName(LogLevel::Info), "INFO");
  EXPECT_EQ(nodeLoggerName("/", "talker"), "talker");
  EXPECT_EQ(nodeLoggerName("/robot", "fc"), "robot.fc");
  EXPECT_EQ(nodeLoggerName("/a/b", "c"), "a.b.c");
  EXPECT_THROW(setLogLevels("x:=loud"), std::invalid_argument);
  EXPECT_THROW(setLogLevels(":=info"), std::invalid_argument);
  setLogLevels("levels_test.named:=debug,levels_test.quiet:=error");
  EXPECT_EQ(configuredLogLevel("levels_test.named"), LogLevel::Debug);
  EXPECT_EQ(configuredLogLevel("levels_test.quiet"), LogLevel::Error);
  EXPECT_EQ(configuredLogLevel("levels_test.other"), LogLevel::Info);
}

TEST(Logging, ConsoleLinesHaveRcutilsDefaultFormatAndTheThresholdDropsLowerLevels) {
  Logger logger("fmt.node", Clock(Clock::Kind::Steady, nullptr), LogLevel::Info);
  ::testing::internal::CaptureStderr();
  logger.debug() << "not shown";
  logger.info() << "value " << 42 << std::endl;
  logger.setLevel(LogLevel::Warn);
  logger.info() << "dropped";
  logger.error() << "bad " << std::fixed << 1.5;
  const std::string out = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(out.find("not shown"), std::string::npos) << out;
  EXPECT_EQ(out.find("dropped"), std::string::npos) << out;
  EXPECT_TRUE(std::regex_search(out, std::regex(R"(^\[INFO\] \[[0-9]+\.[0-9]{9}\] \[fmt\.node\]: value 42\n)"))) << out;
  EXPECT_TRUE(std::regex_search(out, std::regex(R"(\n\[ERROR\] \[[0-9]+\.[0-9]{9}\] \[fmt\.node\]: bad 1\.500000\n$)")))
      << out;
}

TEST(Logging, NodeOptionsLogLevelAndTheNodesClockStampTheLine) {
  Context ctx(isolatedOptions("log_sim"));
  NodeOptions o;
  o.use_sim_time = true;  // no /clock yet: time 0
  o.log_level = LogLevel::Debug;
  o.enable_rosout = false;
  Node node(ctx, "sim_logger", o);
  EXPECT_EQ(node.logger().name(), "sim_logger");
  EXPECT_EQ(node.logger().level(), LogLevel::Debug);
  ::testing::internal::CaptureStderr();
  IRONFLIGHT_DEBUG(node) << "at zero";
  const std::string out = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "[DEBUG] [0.000000000] [sim_logger]: at zero\n");
}

// What a stock ROS 2 subscriber of /rosout sees: a plain Fast DDS reader of
// rt/rosout with rcl's rosout QoS, in another participant.
TEST(Logging, EveryLineAtOrAboveTheThresholdIsPublishedOnRosoutAsRclInterfacesLog) {
  Context ctx(isolatedOptions("log_rosout"));
  NodeOptions o;
  o.name_space = "/robot";
  Node node(ctx, "talker", o);
  node.logger().info() << "hello " << 1;
  node.logger().debug() << "below the threshold";
  const int line = __LINE__ + 1;
  IRONFLIGHT_WARN(node) << "careful";

  Context reader_ctx(isolatedOptions("log_rosout_reader"));
  auto* topic = reader_ctx.topic("rt/rosout", std::make_unique<rcl_interfaces::msg::LogPubSubType>());
  fdds::DataReaderQos rq = reader_ctx.subscriber()->get_default_datareader_qos();
  toFastDds(QosProfile::rosout(), &rq);  // transient local: the lines written before it matched arrive too
  auto* reader = reader_ctx.subscriber()->create_datareader(topic, rq);
  ASSERT_NE(reader, nullptr);
  std::vector<rcl_interfaces::msg::Log> got;
  ASSERT_TRUE(eventually([&] {
    rcl_interfaces::msg::Log m;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data && m.name() == "robot.talker") got.push_back(m);
    return got.size() >= 2;
  }));
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].level(), 20);
  EXPECT_EQ(got[0].msg(), "hello 1");
  EXPECT_GT(got[0].stamp().sec(), 1600000000);  // system time (no use_sim_time)
  EXPECT_EQ(got[0].line(), 0u);
  EXPECT_EQ(got[1].level(), 30);
  EXPECT_EQ(got[1].msg(), "careful");
  EXPECT_NE(got[1].file().find("test_logging.cpp"), std::string::npos) << got[1].file();
  EXPECT_NE(got[1].function().find("TestBody"), std::string::npos) << got[1].function();
  EXPECT_EQ(got[1].line(), static_cast<std::uint32_t>(line));
  reader_ctx.subscriber()->delete_datareader(reader);
}

TEST(Logging, ToolNodesLogToTheConsoleOnly) {
  Context ctx(isolatedOptions("log_tool"));
  Node tool(ctx, "_tool", toolNodeOptions());
  tool.logger().info() << "console only";
  Context reader_ctx(isolatedOptions("log_tool_reader"));
  auto* topic = reader_ctx.topic("rt/rosout", std::make_unique<rcl_interfaces::msg::LogPubSubType>());
  fdds::DataReaderQos rq = reader_ctx.subscriber()->get_default_datareader_qos();
  toFastDds(QosProfile::rosout(), &rq);
  auto* reader = reader_ctx.subscriber()->create_datareader(topic, rq);
  ASSERT_NE(reader, nullptr);
  std::this_thread::sleep_for(500ms);
  rcl_interfaces::msg::Log m;
  fdds::SampleInfo info;
  int from_tool = 0;
  while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK)
    if (info.valid_data && m.name() == "_tool") ++from_tool;
  EXPECT_EQ(from_tool, 0);
  reader_ctx.subscriber()->delete_datareader(reader);
}

namespace {

// Active after configure + activate; its timer, subscription and service throw on demand.
class Faulty : public LifecycleNode {
 public:
  Faulty(Context& ctx, const std::string& name, CallbackResult on_error_result = CallbackResult::Success)
      : LifecycleNode(ctx, name), on_error_result_(on_error_result) {}
  std::atomic<bool> timer_throws{false};
  std::atomic<int> timer_runs{0};
  std::atomic<int> samples{0};
  std::atomic<int> on_error_calls{0};
  std::atomic<int> on_error_previous{0};

 protected:
  CallbackResult on_configure(LifecycleStateId) override {
    timer_ = createTimer(10ms, [this] {
      ++timer_runs;
      if (timer_throws) throw std::runtime_error("timer boom");
    });
    sub_ = createSubscription<std_msgs::msg::HeaderPubSubType>("/faulty_in", QosProfile::defaults(),
                                                               [this](const std_msgs::msg::Header& h) {
                                                                 ++samples;
                                                                 if (h.frame_id() == "reject")
                                                                   throw InputRejected("refused frame");
                                                                 if (h.frame_id() == "throw")
                                                                   throw std::logic_error("subscription boom");
                                                               });
    service_ = createService<lifecycle_msgs::srv::GetState_RequestPubSubType,
                             lifecycle_msgs::srv::GetState_ResponsePubSubType>(
        "~/poke", [](const lifecycle_msgs::srv::GetState_Request&, lifecycle_msgs::srv::GetState_Response&) {
          throw std::runtime_error("service boom");
        });
    return CallbackResult::Success;
  }
  CallbackResult on_cleanup(LifecycleStateId) override {
    if (timer_) timer_->cancel();
    return CallbackResult::Success;
  }
  CallbackResult on_error(LifecycleStateId previous) override {
    ++on_error_calls;
    on_error_previous = static_cast<int>(previous);
    if (timer_) timer_->cancel();
    return on_error_result_;
  }

 private:
  CallbackResult on_error_result_;
  std::shared_ptr<Timer> timer_;
  std::shared_ptr<Subscription<std_msgs::msg::HeaderPubSubType>> sub_;
  std::shared_ptr<Executable> service_;
};

}  // namespace

TEST(CallbackErrors, AThrowingTimerTakesTheLifecycleNodeThroughErrorProcessingToUnconfigured) {
  Context ctx(isolatedOptions("err_timer"));
  Faulty node(ctx, "faulty_timer");
  ASSERT_EQ(node.configure().final_state, LifecycleStateId::Inactive);
  ASSERT_EQ(node.activate().final_state, LifecycleStateId::Active);
  Executor exec;
  exec.add(node);
  ASSERT_TRUE(exec.spinUntil([&] { return node.timer_runs.load() > 0; }, 5s));
  ::testing::internal::CaptureStderr();
  node.timer_throws = true;
  EXPECT_TRUE(exec.spinUntil([&] { return node.currentState().id == LifecycleStateId::Unconfigured; }, 5s));
  const std::string out = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(node.on_error_calls.load(), 1);
  EXPECT_EQ(node.on_error_previous.load(), static_cast<int>(LifecycleStateId::Active));
  EXPECT_NE(out.find("[ERROR] "), std::string::npos) << out;
  EXPECT_NE(out.find("[faulty_timer]: timer (period 0.01 s) threw: timer boom"), std::string::npos) << out;
  EXPECT_NE(node.lastError().find("timer boom"), std::string::npos) << node.lastError();
  // Back in unconfigured, the node is configured and activated again.
  node.timer_throws = false;
  EXPECT_EQ(node.configure().final_state, LifecycleStateId::Inactive);
  EXPECT_EQ(node.activate().final_state, LifecycleStateId::Active);
  exec.remove(node);
}

TEST(CallbackErrors, AThrowingSubscriptionRunsErrorProcessingAndAFailingOnErrorFinalizes) {
  Context ctx(isolatedOptions("err_sub"));
  Faulty node(ctx, "faulty_sub", CallbackResult::Failure);
  ASSERT_EQ(node.configure().final_state, LifecycleStateId::Inactive);
  ASSERT_EQ(node.activate().final_state, LifecycleStateId::Active);
  Node sender(ctx, "sender");
  auto pub = sender.createPublisher<std_msgs::msg::HeaderPubSubType>("/faulty_in");
  Executor exec;
  exec.add(node);
  ASSERT_TRUE(eventually([&] { return pub->matchedSubscriptions() > 0; }));
  // InputRejected is a refused sample: counted, the node stays active.
  std_msgs::msg::Header h;
  h.frame_id("reject");
  pub->publish(h);
  ASSERT_TRUE(exec.spinUntil([&] { return node.samples.load() >= 1; }, 5s));
  exec.spinSome();
  EXPECT_EQ(node.currentState().id, LifecycleStateId::Active);
  EXPECT_EQ(node.rejectedInputs(), 1u);
  EXPECT_EQ(node.on_error_calls.load(), 0);
  // Any other exception is a fault of the callback: error processing; on_error fails, so finalized.
  h.frame_id("throw");
  pub->publish(h);
  EXPECT_TRUE(exec.spinUntil([&] { return node.currentState().id == LifecycleStateId::Finalized; }, 5s));
  EXPECT_EQ(node.on_error_calls.load(), 1);
  EXPECT_EQ(node.rejectedInputs(), 2u);
  exec.remove(node);
}

TEST(CallbackErrors, AThrowingServiceRunsErrorProcessingAndTheProcessGoesOn) {
  Context ctx(isolatedOptions("err_srv"));
  Faulty node(ctx, "faulty_srv");
  ASSERT_EQ(node.configure().final_state, LifecycleStateId::Inactive);
  Node client_node(ctx, "poker");
  auto client = client_node.createClient<lifecycle_msgs::srv::GetState_RequestPubSubType,
                                         lifecycle_msgs::srv::GetState_ResponsePubSubType>("/faulty_srv/poke");
  Executor exec;
  exec.add(node);
  ironflight::testing::SpinThread spin(exec);
  ASSERT_TRUE(client->waitForService(5s));
  const auto reply = client->call(lifecycle_msgs::srv::GetState_Request{}, 500ms);
  EXPECT_FALSE(reply.has_value());  // the callback threw: no reply
  EXPECT_TRUE(eventually([&] { return node.currentState().id == LifecycleStateId::Unconfigured; }, 5000ms));
  EXPECT_EQ(node.on_error_previous.load(), static_cast<int>(LifecycleStateId::Inactive));
}

TEST(CallbackErrors, APlainNodesThrowingTimerIsLoggedAndTheTimerRunsOn) {
  Context ctx(isolatedOptions("err_plain"));
  Node node(ctx, "plain");
  std::atomic<int> runs{0};
  auto timer = node.createTimer(5ms, [&] {
    ++runs;
    throw std::runtime_error("plain boom");
  });
  Executor exec;
  exec.add(node);
  ::testing::internal::CaptureStderr();
  EXPECT_TRUE(exec.spinUntil([&] { return runs.load() >= 3; }, 5s));
  const std::string out = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(out.find("[ERROR] "), std::string::npos) << out;
  EXPECT_NE(out.find("[plain]: timer (period 0.005 s) threw: plain boom; that run is skipped"), std::string::npos)
      << out;
  exec.remove(node);
}
