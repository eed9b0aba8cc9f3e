// Every generated type: non-default values survive serialize -> deserialize, the
// re-serialized bytes are identical, and the DDS type name follows the ROS 2 rule.
#include "idl_test_types.hpp"

#include <gtest/gtest.h>

namespace ironflight::idl::test {
namespace {

template <class Entry>
class IdlRoundTrip : public ::testing::Test {};
using AllTypes = DropFirst<AllTypeEntries>::As<::testing::Types>;
TYPED_TEST_SUITE(IdlRoundTrip, AllTypes);

TYPED_TEST(IdlRoundTrip, NonDefaultValuesSurvive) {
  using Message = typename TypeParam::Message;
  using PubSub = typename TypeParam::PubSub;
  SCOPED_TRACE(TypeParam::rosName());
  Message original;
  ValueGenerator values;
  fill(original, values);
  ASSERT_NE(original, Message{}) << "fill() left the message at its defaults";

  const Bytes bytes = serialize<PubSub>(original);
  Message decoded;
  ASSERT_TRUE(deserialize<PubSub>(bytes, decoded));
  EXPECT_EQ(decoded, original);
  EXPECT_EQ(serialize<PubSub>(decoded), bytes);
  // The size provider a DataWriter uses must be exact (no trailing slack or overrun).
  PubSub type;
  EXPECT_EQ(type.getSerializedSizeProvider(&original)(), bytes.size());
}

TYPED_TEST(IdlRoundTrip, DefaultMessageSurvives) {
  using Message = typename TypeParam::Message;
  using PubSub = typename TypeParam::PubSub;
  const Message original;
  Message decoded;
  ValueGenerator values;
  fill(decoded, values);  // start from different values: all must be overwritten
  ASSERT_TRUE(deserialize<PubSub>(serialize<PubSub>(original), decoded));
  EXPECT_EQ(decoded, original);
}

TYPED_TEST(IdlRoundTrip, DdsTypeNameFollowsRosRule) {
  typename TypeParam::PubSub type;
  EXPECT_EQ(std::string(type.getName()), rosToDdsTypeName(TypeParam::rosName()));
}

TEST(IdlTypeNames, RuleHelperItself) {
  EXPECT_EQ(rosToDdsTypeName("lifecycle_msgs/msg/State"), "lifecycle_msgs::msg::dds_::State_");
  EXPECT_EQ(rosToDdsTypeName("lifecycle_msgs/srv/ChangeState_Request"),
            "lifecycle_msgs::srv::dds_::ChangeState_Request_");
  EXPECT_THROW(rosToDdsTypeName("State"), std::invalid_argument);
}

TEST(IdlTypeNames, SpotCheckLiteralNames) {
  // Literal strings, independent of the helper above.
  EXPECT_STREQ(std_msgs::msg::dds_::String_PubSubType().getName(), "std_msgs::msg::dds_::String_");
  EXPECT_STREQ(lifecycle_msgs::srv::GetAvailableTransitions_ResponsePubSubType().getName(),
               "lifecycle_msgs::srv::dds_::GetAvailableTransitions_Response_");
  EXPECT_STREQ(rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType().getName(),
               "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_");
  EXPECT_STREQ(rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_PubSubType().getName(),
               "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_");
  EXPECT_STREQ(ironflight_msgs::msg::JetCommandPubSubType().getName(), "ironflight_msgs::msg::dds_::JetCommand_");
}

TEST(IdlConstants, LifecycleValuesMatchRos) {
  namespace s = lifecycle_msgs::msg::State_Constants;
  namespace t = lifecycle_msgs::msg::Transition_Constants;
  EXPECT_EQ(s::PRIMARY_STATE_UNKNOWN, 0);
  EXPECT_EQ(s::PRIMARY_STATE_FINALIZED, 4);
  EXPECT_EQ(s::TRANSITION_STATE_CONFIGURING, 10);
  EXPECT_EQ(s::TRANSITION_STATE_ERRORPROCESSING, 15);
  EXPECT_EQ(t::TRANSITION_ACTIVE_SHUTDOWN, 7);
  EXPECT_EQ(t::TRANSITION_DESTROY, 8);
  EXPECT_EQ(t::TRANSITION_ON_ERROR_ERROR, 62);
  EXPECT_EQ(t::TRANSITION_CALLBACK_ERROR, 99);
}

TEST(IdlDefaults, QuaternionIsIdentity) {
  const geometry_msgs::msg::Quaternion q;
  EXPECT_EQ(q.x(), 0.0);
  EXPECT_EQ(q.w(), 1.0);
}

}  // namespace
}  // namespace ironflight::idl::test
