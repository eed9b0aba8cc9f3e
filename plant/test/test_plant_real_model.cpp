// The real iRonCub-Mk3 URDF (61 links, 26 revolute joints, 65.95 kg) loads,
// stands and runs its jets. Skipped when ../shared/models/ironcub-mk3 is absent.
#include "test_common.hpp"

#include <gtest/gtest.h>

using namespace ironflight::plant;

TEST(PlantRealModel, LoadsStandsAndRunsJets) {
  const std::string dir = test::realModelDir();
  if (dir.empty()) {
    GTEST_SKIP() << "real iRonCub-Mk3 model not found (looked in $IRONFLIGHT_SHARED_DIR/models/ironcub-mk3 and "
                    "$IRONFLIGHT_SOURCE_DIR/../shared/models/ironcub-mk3)";
  }
  PlantParameters p = test::realModelParameters(dir);
  Plant plant;
  plant.initialize(p);
  EXPECT_NEAR(plant.totalMass(), 65.95, 0.01);
  EXPECT_EQ(plant.robotModel().urdf_revolute_joint_count, 26);
  EXPECT_EQ(plant.jointNames().size(), 26u - 12u);  // legs locked
  const double mg = plant.totalMass() * 9.81;

  // Thrust (-z of each jet frame) points up in the standing pose, as jets.ini says.
  for (const auto& jet : plant.jetNames()) {
    EXPECT_GT(-plant.framePose(jet).linear().col(2).z(), 0.7) << jet;
  }

  plant.advance(1.0);
  const GroundTruth g1 = plant.groundTruth();
  plant.advance(1.0);
  const GroundTruth g2 = plant.groundTruth();
  double feet = 0.0;
  for (const auto& f : g2.feet) feet += f.force.z();
  EXPECT_NEAR(feet, mg, 0.01 * mg);
  EXPECT_LT((g2.base_position - g1.base_position).norm(), 2e-3);
  EXPECT_LT(g2.base_orientation.angularDistance(g1.base_orientation), 5e-3);

  // Jets running at idle: the feet unload by the thrust, FT sees thrust +
  // turbine weight. (More thrust would tip the open-loop robot: the arm
  // jets' thrust has a large backward component in this pose.)
  p.jets.start_running = true;
  Plant running;
  running.initialize(p);
  const GroundTruth g_start = running.groundTruth();
  running.advance(3.0);
  const GroundTruth g = running.groundTruth();
  EXPECT_LT(g.base_orientation.angularDistance(g_start.base_orientation), 0.02);
  double thrust_up = 0.0, feet_running = 0.0;
  for (size_t i = 0; i < g.thrust.size(); ++i) {
    EXPECT_NEAR(g.thrust[i], p.jets.model.thrust_min, 1e-6);
    thrust_up += g.thrust[i] * -running.framePose(running.jetNames()[i]).linear().col(2).z();
  }
  for (const auto& f : g.feet) feet_running += f.force.z();
  EXPECT_NEAR(feet_running + thrust_up, mg, 0.03 * mg);
  const auto ft = running.trueFtWrenches();
  ASSERT_EQ(ft.size(), 4u);
  const double turbine_mass = running.robotModel().link("chest_l_jet_turbine").mass_properties.mass;
  const Eigen::Vector3d ft_world = running.framePose("l_jet_ft").linear() * ft[2].head<3>();
  const Eigen::Vector3d expected = -running.framePose("chest_l_jet_turbine").linear().col(2) * g.thrust[2] +
                                   Eigen::Vector3d(0, 0, -9.81 * turbine_mass);
  EXPECT_LT((ft_world - expected).norm(), 0.5);
}
