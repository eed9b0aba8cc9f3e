#include "ironflight/framework/names.hpp"

#include <gtest/gtest.h>

using namespace ironflight::framework;

TEST(Names, NodeNames) {
  EXPECT_NO_THROW(validateNodeName("base_estimator"));
  EXPECT_NO_THROW(validateNodeName("_private2"));
  EXPECT_THROW(validateNodeName(""), NameError);
  EXPECT_THROW(validateNodeName("2fast"), NameError);
  EXPECT_THROW(validateNodeName("has-dash"), NameError);
  EXPECT_THROW(validateNodeName("a/b"), NameError);
  EXPECT_THROW(validateNodeName(std::string(256, 'a')), NameError);
}

TEST(Names, Namespaces) {
  EXPECT_NO_THROW(validateNamespace("/"));
  EXPECT_NO_THROW(validateNamespace("/robot/arm"));
  EXPECT_THROW(validateNamespace("robot"), NameError);
  EXPECT_THROW(validateNamespace("/robot/"), NameError);
  EXPECT_THROW(validateNamespace("/a//b"), NameError);
  EXPECT_THROW(validateNamespace("/1a"), NameError);
}

TEST(Names, Expansion) {
  EXPECT_EQ(expandTopicName("imu", "est", "/"), "/imu");
  EXPECT_EQ(expandTopicName("imu", "est", "/robot"), "/robot/imu");
  EXPECT_EQ(expandTopicName("/imu", "est", "/robot"), "/imu");
  EXPECT_EQ(expandTopicName("~", "est", "/robot"), "/robot/est");
  EXPECT_EQ(expandTopicName("~/get_state", "est", "/robot"), "/robot/est/get_state");
  EXPECT_EQ(expandTopicName("~/get_state", "est", "/"), "/est/get_state");
  EXPECT_EQ(expandTopicName("{node}/out", "est", "/robot"), "/robot/est/out");
  EXPECT_EQ(expandTopicName("/{ns}/x", "est", "/robot"), "/robot/x");
  EXPECT_THROW(expandTopicName("~est", "est", "/"), NameError);
  EXPECT_THROW(expandTopicName("a/~/b", "est", "/"), NameError);
  EXPECT_THROW(expandTopicName("bad name", "est", "/"), NameError);
  EXPECT_THROW(expandTopicName("{unknown}", "est", "/"), NameError);
  EXPECT_THROW(expandTopicName("trailing/", "est", "/"), NameError);
  EXPECT_THROW(expandTopicName("9lives", "est", "/"), NameError);
  EXPECT_THROW(expandTopicName("", "est", "/"), NameError);
}

TEST(Names, Remapping) {
  Remapper r({parseRemapRule("imu:=/sensors/imu"), parseRemapRule("ctrl:odom:=/estimated/odom"),
              parseRemapRule("__ns:=/robot"), parseRemapRule("est:__node:=estimator")});
  EXPECT_EQ(r.remapTopic("/imu", "est", "/"), "/sensors/imu");
  EXPECT_EQ(r.remapTopic("/odom", "est", "/"), "/odom");
  EXPECT_EQ(r.remapTopic("/odom", "ctrl", "/"), "/estimated/odom");
  EXPECT_EQ(r.nodeName("est"), "estimator");
  EXPECT_EQ(r.nodeName("ctrl"), "ctrl");
  EXPECT_EQ(r.nodeNamespace("ctrl", "/"), "/robot");
  EXPECT_THROW(parseRemapRule("nothing"), NameError);
  EXPECT_THROW(parseRemapRule(":=x"), NameError);
  EXPECT_THROW(parseRemapRule("__ns:=relative"), NameError);
}

TEST(Names, DdsMangling) {
  EXPECT_EQ(ddsTopicName("/foo/bar"), "rt/foo/bar");
  EXPECT_EQ(ddsRequestTopicName("/node/change_state"), "rq/node/change_stateRequest");
  EXPECT_EQ(ddsReplyTopicName("/node/change_state"), "rr/node/change_stateReply");
  std::string ros;
  bool srv = false;
  ASSERT_TRUE(rosTopicFromDds("rq/node/change_stateRequest", &ros, &srv));
  EXPECT_EQ(ros, "/node/change_state");
  EXPECT_TRUE(srv);
  ASSERT_TRUE(rosTopicFromDds("rt/imu", &ros, &srv));
  EXPECT_EQ(ros, "/imu");
  EXPECT_FALSE(srv);
  EXPECT_FALSE(rosTopicFromDds("ros_discovery_info", &ros, &srv));
}
