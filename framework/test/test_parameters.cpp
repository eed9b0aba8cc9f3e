// Parameters declared once per node and re-read on configure, and set() with
// rclcpp's checks (type, range, read-only) and reasons.
#include <gtest/gtest.h>

#include "ironflight/framework/parameters.hpp"

using namespace ironflight::framework;

namespace {
ParameterOverrides overridesOf(const std::string& yaml) {
  return parameterOverridesFromYaml(YAML::Load(yaml), "p.yaml");
}
}  // namespace

TEST(Parameters, ASecondDeclareReturnsTheCurrentValueTheLastSetElseTheOverrideElseTheDefault) {
  Parameters p(overridesOf("rate_hz: 50.0\n"));
  EXPECT_EQ(p.declare<double>("rate_hz", 10.0, "loop rate", ParameterRange{1.0, 1000.0}), 50.0);
  EXPECT_EQ(p.declare<double>("rate_hz", 10.0, "loop rate", ParameterRange{1.0, 1000.0}), 50.0);  // the override
  EXPECT_EQ(p.declare<int>("count", 3), 3);
  EXPECT_EQ(p.declare<int>("count", 3), 3);  // the default
  ASSERT_TRUE(p.set<double>("rate_hz", 20.0).successful);
  EXPECT_EQ(p.declare<double>("rate_hz", 10.0), 20.0);  // the value last set
  EXPECT_EQ(p.get<double>("rate_hz"), 20.0);
  ASSERT_TRUE(p.set<long>("count", 7).successful);  // int and long are both "integer"
  EXPECT_EQ(p.declare<int>("count", 3), 7);
  EXPECT_EQ(p.list().size(), 2u);
}

TEST(Parameters, DeclaringANameAgainWithAnotherTypeIsAnErrorNamingIt) {
  Parameters p;
  p.declare<double>("gain", 1.0);
  try {
    p.declare<std::string>("gain", "x");
    FAIL();
  } catch (const ParameterError& e) {
    EXPECT_STREQ(e.what(), "parameter 'gain' is declared as double and again as string");
  }
  EXPECT_EQ(p.get<double>("gain"), 1.0);
}

TEST(Parameters, SetChecksTypeRangeAndReadOnlyWithRclcppsReasons) {
  Parameters p;
  p.declare<double>("rate_hz", 10.0, "", ParameterRange{1.0, 1000.0});
  p.declare<long>("jets", 4, "", ParameterRange{1, 8});
  p.declare<std::vector<double>>("gains", {1.0, 2.0}, "", ParameterRange{0.0, 5.0});
  p.declare<std::string>("frame", "base_link", "", std::nullopt, /*read_only=*/true);

  EXPECT_TRUE(p.set<double>("rate_hz", 1000.0).successful);  // bounds included
  auto r = p.set<long>("rate_hz", 20);
  EXPECT_FALSE(r.successful);
  EXPECT_EQ(r.reason,
            "Wrong parameter type, parameter {rate_hz} is of type {double}, setting it to {integer} is not allowed.");
  r = p.set<double>("rate_hz", 5000.0);
  EXPECT_FALSE(r.successful);
  EXPECT_EQ(r.reason, "Parameter {rate_hz} doesn't comply with floating point range.");
  r = p.set<long>("jets", 9);
  EXPECT_FALSE(r.successful);
  EXPECT_EQ(r.reason, "Parameter {jets} doesn't comply with integer range.");
  r = p.set<std::vector<double>>("gains", {1.0, 6.0});
  EXPECT_FALSE(r.successful);
  EXPECT_EQ(r.reason, "Parameter {gains} doesn't comply with floating point range.");
  r = p.set<std::string>("frame", "odom");
  EXPECT_FALSE(r.successful);
  EXPECT_EQ(r.reason, "parameter 'frame' cannot be set because it is read-only");
  r = p.set<double>("missing", 1.0);
  EXPECT_FALSE(r.successful);
  EXPECT_EQ(r.reason, "parameter 'missing' cannot be set because it was not declared");

  // Refused sets change nothing.
  EXPECT_EQ(p.get<double>("rate_hz"), 1000.0);
  EXPECT_EQ(p.get<long>("jets"), 4);
  EXPECT_EQ(p.get<std::vector<double>>("gains"), (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(p.get<std::string>("frame"), "base_link");
  ASSERT_TRUE(p.describe("frame"));
  EXPECT_TRUE(p.describe("frame")->read_only);
  EXPECT_FALSE(p.describe("missing"));
}

TEST(Parameters, TheValueSetIsACopyTheCallerCannotChangeAfterwards) {
  Parameters p;
  p.declare<std::vector<std::string>>("names", {"a"});
  YAML::Node v;
  v.push_back("b");
  ASSERT_TRUE(p.set("names", "string_array", v).successful);
  v[0] = "c";
  EXPECT_EQ(p.get<std::vector<std::string>>("names"), (std::vector<std::string>{"b"}));
}
