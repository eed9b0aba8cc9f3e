// Joint name patterns (a name or a prefix with '*') against the own model's
// movable joints: the eight arm joints.
#include <gtest/gtest.h>

#include "ironflight/robot_model/joint_patterns.hpp"
#include "own_model.hpp"

using namespace ironflight::robot_model;

TEST(JointPatterns, NameOrPrefixWithAStar) {
  EXPECT_TRUE(jointNameMatches("l_elbow", "l_elbow"));
  EXPECT_FALSE(jointNameMatches("l_elbow", "l_elb"));
  EXPECT_FALSE(jointNameMatches("l_elbow", "l_elbow_"));
  EXPECT_TRUE(jointNameMatches("l_elbow", "l_*"));
  EXPECT_TRUE(jointNameMatches("l_elbow", "l_elbow*"));
  EXPECT_TRUE(jointNameMatches("l_elbow", "*"));
  EXPECT_FALSE(jointNameMatches("r_elbow", "l_*"));
  EXPECT_FALSE(jointNameMatches("l_elbow", ""));
}

TEST(JointPatterns, MatchingJointsOfTheModel) {
  const RobotModel model = loadRobotModel(ownModelUrdf());
  EXPECT_EQ(matchingJoints(model, {}), std::set<std::string>{});
  EXPECT_EQ(matchingJoints(model, {"l_shoulder_*", "r_elbow"}),
            (std::set<std::string>{"l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw", "r_elbow"}));
  EXPECT_EQ(matchingJoints(model, {"l_*", "l_elbow"}).size(), 4u);  // overlapping patterns: each joint once
  EXPECT_EQ(matchingJoints(model, {"*"}).size(), model.joints.size());
}

TEST(JointPatterns, PatternMatchingNoMovableJointIsRefusedNamingIt) {
  const RobotModel model = loadRobotModel(ownModelUrdf());
  try {
    matchingJoints(model, {"l_elbow", "l_hip_pitch"});  // a fixed joint
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "'l_hip_pitch' matches no movable joint");
  }
  EXPECT_THROW(matchingJoints(model, {"x*"}), std::invalid_argument);
}
