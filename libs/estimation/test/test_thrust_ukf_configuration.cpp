// ThrustUkfParameters from the thrust estimator component's flat parameters:
// the per-jet list checks with their messages, and the filter parameters built
// from one jet model and one sensor description.
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "estimation_test_helpers.hpp"
#include "ironflight/estimation/thrust_ukf_configuration.hpp"

namespace est = ironflight::estimation;

namespace {
// The message of the std::invalid_argument f throws ("" if none).
std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ThrustUkfConfiguration, PerJetListsNeedOneEntryPerJet) {
  EXPECT_EQ(errorOf([] { est::requireOnePerJet("ft_frames", 4, "link names"); }), "");
  EXPECT_EQ(errorOf([] { est::requireOnePerJet("ft_frames", 3, "link names"); }),
            "parameter 'ft_frames': expected 4 link names, got 3");
  EXPECT_EQ(errorOf([] { est::requireOnePerJet("turbine_links", 0, "link names"); }),
            "parameter 'turbine_links': expected 4 link names, got 0");
}

TEST(ThrustUkfConfiguration, JetNamesAreFourNonEmptyNames) {
  EXPECT_EQ(errorOf([] { est::validateJetNames({"a", "b", "c", "d"}); }), "");
  EXPECT_EQ(errorOf([] { est::validateJetNames({"a", "b", "c"}); }), "parameter 'jets': expected 4 names, got 3");
  EXPECT_EQ(errorOf([] { est::validateJetNames({"a", "", "c", "d"}); }), "parameter 'jets': empty jet name");
}

TEST(ThrustUkfConfiguration, JetAxisIsThreeValues) {
  EXPECT_EQ(est::jetAxisFromList({0.0, 0.6, 0.8}), Eigen::Vector3d(0.0, 0.6, 0.8));
  EXPECT_EQ(errorOf([] {
              est::jetAxisFromList({0.0, 1.0});
            }),
            "parameter 'jet_axis_sensor': expected 3 values [x, y, z]");
  EXPECT_EQ(errorOf([] {
              est::jetAxisFromList({0.0, 0.0, 1.0, 0.0});
            }),
            "parameter 'jet_axis_sensor': expected 3 values [x, y, z]");
}

TEST(ThrustUkfConfiguration, TurbineMassesAreNoneOrOnePerJet) {
  EXPECT_EQ(errorOf([] { est::validateTurbineMasses({}); }), "");
  EXPECT_EQ(errorOf([] { est::validateTurbineMasses({1.0, 2.0, 3.0, 4.0}); }), "");
  EXPECT_EQ(errorOf([] {
              est::validateTurbineMasses({1.0, 2.0, 3.0});
            }),
            "parameter 'turbine_masses': expected 4 values or none, got 3");
}

TEST(ThrustUkfConfiguration, EveryJetGetsTheModelAndSensorAndTheFilterKeepsItsOwnSettings) {
  const auto model = est::testing::p250();
  est::JetSensorParameters sensor;
  sensor.jet_axis_sensor = Eigen::Vector3d(0.0, 0.6, 0.8);
  sensor.turbine_mass = 3.1;
  sensor.force_std = 2.5;
  est::ThrustUkfParameters filter;
  filter.rpm_timeout = 0.25;
  filter.compensate_inertial_force = false;
  const auto p = est::buildThrustUkfParameters(filter, model, sensor, {});
  for (std::size_t j = 0; j < static_cast<std::size_t>(est::kJetCount); ++j) {
    EXPECT_EQ(p.jet_models[j].thrust_max, model.thrust_max);
    EXPECT_EQ(p.jet_models[j].thrust_min, model.thrust_min);
    EXPECT_EQ(p.sensors[j].jet_axis_sensor, sensor.jet_axis_sensor);
    EXPECT_EQ(p.sensors[j].turbine_mass, 3.1);
    EXPECT_EQ(p.sensors[j].force_std, 2.5);
  }
  EXPECT_EQ(p.rpm_timeout, 0.25);
  EXPECT_FALSE(p.compensate_inertial_force);
  EXPECT_EQ(p.max_thrust_std, est::ThrustUkfParameters{}.max_thrust_std);
}

TEST(ThrustUkfConfiguration, TurbineMassesOverrideTheSharedMassPerJet) {
  const auto p = est::buildThrustUkfParameters({}, est::testing::p250(), {}, {2.0, 2.5, 3.0, 3.5});
  EXPECT_EQ(p.sensors[0].turbine_mass, 2.0);
  EXPECT_EQ(p.sensors[1].turbine_mass, 2.5);
  EXPECT_EQ(p.sensors[2].turbine_mass, 3.0);
  EXPECT_EQ(p.sensors[3].turbine_mass, 3.5);
  EXPECT_EQ(p.sensors[3].force_std, est::JetSensorParameters{}.force_std);  // only the mass differs
}

TEST(ThrustUkfConfiguration, InvalidResultIsRefusedNamingTheField) {
  const auto model = est::testing::p250();
  EXPECT_EQ(errorOf([&] {
              est::buildThrustUkfParameters({}, model, {}, {1.0, 2.0});
            }),
            "parameter 'turbine_masses': expected 4 values or none, got 2");
  EXPECT_NE(errorOf([&] {
              est::buildThrustUkfParameters({}, model, {}, {2.0, 2.0, -1.0, 2.0});
            }).find("jet 2: sensors.turbine_mass"),
            std::string::npos);
  est::JetSensorParameters tilted;
  tilted.jet_axis_sensor = Eigen::Vector3d(0.0, 1.0, 1.0);  // not unit
  EXPECT_NE(errorOf([&] { est::buildThrustUkfParameters({}, model, tilted, {}); }).find("sensors.jet_axis_sensor"),
            std::string::npos);
  est::ThrustUkfParameters filter;
  filter.rpm_timeout = -1.0;
  EXPECT_NE(errorOf([&] { est::buildThrustUkfParameters(filter, model, {}, {}); }).find("rpm_timeout"),
            std::string::npos);
}
