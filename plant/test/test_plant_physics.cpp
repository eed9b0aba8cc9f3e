// Physics of the plant on the project's model: standing, lift-off, jets,
// tether, joint loop, FT at rest.
#include "test_common.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

using namespace ironflight::plant;

namespace {

double footForceZ(const GroundTruth& g) {
  double f = 0.0;
  for (const auto& foot : g.feet) f += foot.force.z();
  return f;
}

}  // namespace

TEST(PlantPhysics, StandsOnTheGround) {
  Plant plant;
  plant.initialize(test::ownParameters());
  const double mg = plant.totalMass() * 9.81;
  plant.advance(1.0);
  const GroundTruth g0 = plant.groundTruth();
  plant.advance(2.0);
  const GroundTruth g = plant.groundTruth();
  ASSERT_EQ(g.feet.size(), 2u);
  // Feet carry the weight (the slack rope carries nothing), shared evenly.
  EXPECT_NEAR(footForceZ(g), mg, 0.01 * mg);
  EXPECT_NEAR(g.feet[0].force.z(), g.feet[1].force.z(), 0.05 * mg);
  EXPECT_EQ(g.feet[0].active_points, 4);
  EXPECT_DOUBLE_EQ(g.cable_tension[0], 0.0);
  EXPECT_LT(g.cable_stretch[0], 0.0);
  // No drift between t = 1 s and t = 3 s.
  EXPECT_LT((g.base_position - g0.base_position).norm(), 1e-3);
  EXPECT_LT(g.base_linear_velocity.norm(), 1e-3);
  EXPECT_LT(g.base_orientation.angularDistance(g0.base_orientation), 1e-3);
}

// place_on_ground sinks the feet by the static penetration of the weight, so
// the robot starts at rest: no free fall into the contact, no bounce that the
// FT sensors and the IMU would report as a jolt in the first milliseconds
// (such a jolt, taken as FT bias at the thrust UKF's first sample, put a
// chest jet 10 N off).
TEST(PlantPhysics, StartsAtRestOnTheGround) {
  PlantParameters p = test::ownParameters();
  p.jets.start_running = true;
  Plant plant;
  plant.initialize(p);
  const double mg = plant.totalMass() * 9.81;
  const auto at_rest = plant.trueFtWrenches();
  double largest_ft_change = 0.0, largest_speed = 0.0, largest_load_error = 0.0;
  for (int k = 0; k < 50; ++k) {
    plant.advance(0.001);
    const auto w = plant.trueFtWrenches();
    for (size_t i = 0; i < w.size(); ++i)
      largest_ft_change = std::max(largest_ft_change, (w[i].head<3>() - at_rest[i].head<3>()).norm());
    const GroundTruth g = plant.groundTruth();
    largest_speed = std::max(largest_speed, g.base_linear_velocity.norm());
    double lift = 0.0;
    for (double t : g.thrust) lift += t;  // upper bound of the jets' upward part
    largest_load_error = std::max(largest_load_error, std::abs(footForceZ(g) - mg) - lift);
  }
  // The feet carry the weight from the first step (placed just touching, they
  // carried nothing, then 1.7 mg at 16 ms). The FT force changes by less than
  // 10 N: the arms' slow sag under gravity into their PD posture turns the
  // turbines' weight in the sensor frames (placed just touching: 39 N, the
  // turbine's weight and more, within 16 ms).
  EXPECT_LT(largest_load_error, 0.05 * mg);
  EXPECT_LT(largest_ft_change, 10.0);
  EXPECT_LT(largest_speed, 0.05);
}

// The feet's friction (ground anchors on Simbody's compliant contact): a
// steady push below the static limit does not make them creep, one above the
// dynamic limit makes them slide. Low friction coefficients keep the push
// small enough not to tip the robot over.
TEST(PlantPhysics, FeetHoldBelowTheStaticFrictionLimitAndSlideAbove) {
  auto sole_shift = [](double push_over_weight) {
    PlantParameters p = test::ownParameters();
    p.contact.static_friction = 0.03;
    p.contact.dynamic_friction = 0.02;
    Plant probe;
    probe.initialize(p);
    p.wind.steady_force = Eigen::Vector3d(push_over_weight * probe.totalMass() * 9.81, 0.0, 0.0);
    p.wind.gust_std = 0.0;
    Plant plant;
    plant.initialize(p);
    plant.advance(0.5);
    const Eigen::Vector3d start = plant.framePose(p.contact.feet[0].points[0].frame).translation();
    plant.advance(2.0);
    if (push_over_weight < p.contact.static_friction) {
      const GroundTruth g = plant.groundTruth();
      EXPECT_EQ(g.feet[0].active_points + g.feet[1].active_points, 8);
    }
    return (plant.framePose(p.contact.feet[0].points[0].frame).translation() - start).x();
  };
  const double held = sole_shift(0.015), slid = sole_shift(0.05);
  std::printf("sole shift over 2 s: push 0.015 m g %.3g m, push 0.05 m g %.3g m\n", held, slid);
  EXPECT_LT(std::abs(held), 1e-4);
  // Sliding from t = 0 against the dynamic friction, the robot accelerates at
  // a = (0.05 - 0.02) g: x(2.5 s) - x(0.5 s) = a (2.5^2 - 0.5^2) / 2 = 3 a.
  const double a = (0.05 - 0.02) * 9.81;
  EXPECT_NEAR(slid, 3.0 * a, 0.1 * 3.0 * a);
}

TEST(PlantPhysics, StartupTakesSecondsAndThrustNeverJumps) {
  PlantParameters p = test::ownParameters();
  Plant plant;
  plant.initialize(p);
  plant.setJetPower({true, true, true, true});
  plant.setThrottleCommands({30, 30, 30, 30});
  double previous = 0.0, max_jump = 0.0, time_to_idle = -1.0;
  const double idle = p.jets.model.thrust_min;
  for (int k = 0; k < 12000; ++k) {  // 12 s at 1 kHz
    plant.advance(0.001);
    const GroundTruth g = plant.groundTruth();
    max_jump = std::max(max_jump, std::abs(g.thrust[0] - previous));
    previous = g.thrust[0];
    if (time_to_idle < 0.0 && g.turbine_status[0] == TurbineStatus::Running) time_to_idle = g.time;
  }
  EXPECT_NEAR(time_to_idle, p.jets.startup_time, 0.01);
  EXPECT_GT(previous, idle + 5.0);  // running and following the 30 % throttle
  EXPECT_LT(max_jump, 0.5);         // [N] per ms
  plant.setJetPower({false, false, false, false});
  plant.advance(0.5);
  const double after_half_second = plant.groundTruth().thrust[0];
  EXPECT_GT(after_half_second, 0.3 * previous);  // decays over seconds, not at once
  plant.advance(15.0);
  EXPECT_EQ(plant.groundTruth().turbine_status[0], TurbineStatus::Off);
  EXPECT_DOUBLE_EQ(plant.groundTruth().thrust[0], 0.0);
}

// A symmetric test rig (box body, four jets around the COM, written here as a
// URDF): open loop, thrust lines balanced, so lift-off needs no controller.
// The humanoid itself is open-loop unstable in thrust (flight control is not
// the plant's job).
TEST(PlantPhysics, ThrustAboveWeightLiftsOffAndLandsAgain) {
  const std::string urdf = testing::TempDir() + "/ironflight_jet_rig.urdf";
  {
    std::ofstream out(urdf);
    out << "<robot name=\"rig\"><link name=\"root_link\"><inertial><origin xyz=\"0 0 0.2\"/><mass value=\"50\"/>"
           "<inertia ixx=\"2\" ixy=\"0\" ixz=\"0\" iyy=\"2\" iyz=\"0\" izz=\"2\"/></inertial></link>"
           "<link name=\"root_link_imu\"/><joint name=\"imu_j\" type=\"fixed\"><parent link=\"root_link\"/><child "
           "link=\"root_link_imu\"/></joint>"
           "<link name=\"tether_eyelet\"/><joint name=\"eye_j\" type=\"fixed\"><origin xyz=\"0 0 0.5\"/><parent "
           "link=\"root_link\"/><child link=\"tether_eyelet\"/></joint>";
    const double corners[4][2] = {{0.3, 0.3}, {0.3, -0.3}, {-0.3, 0.3}, {-0.3, -0.3}};
    for (int i = 0; i < 4; ++i) {
      out << "<link name=\"jet" << i << "\"><inertial><origin xyz=\"0 0 -0.15\"/><mass value=\"2.5\"/>"
          << "<inertia ixx=\"0.02\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.005\"/></inertial></link>"
          << "<joint name=\"jet" << i << "_j\" type=\"fixed\"><origin xyz=\"" << corners[i][0] << " " << corners[i][1]
          << " 0.35\" rpy=\"3.14159265358979 0 0\"/><parent link=\"root_link\"/><child link=\"jet" << i
          << "\"/></joint>";
    }
    out << "</robot>";
  }
  PlantParameters p = test::ownParameters();
  p.urdf_file = urdf;
  p.initial.joint_positions.clear();
  p.jets.start_running = true;
  p.jets.jets.clear();
  for (int i = 0; i < 4; ++i) p.jets.jets.push_back({"jet" + std::to_string(i), "", "", 1.0});
  p.contact.feet.clear();
  for (int f = 0; f < 2; ++f) {
    FootParameters foot;
    foot.name = f == 0 ? "left" : "right";
    for (double x : {0.2, -0.2}) foot.points.push_back({"root_link", Eigen::Vector3d(x, f == 0 ? 0.2 : -0.2, 0.0)});
    p.contact.feet.push_back(foot);
  }
  p.wind.link = "root_link";
  p.sensors.camera.frame = "root_link";
  // No crane: two safety cables from ground anchors to the eyelet, 15 cm slack.
  p.cables.clear();
  for (double y : {0.5, -0.5}) {
    CableParameters c;
    c.name = "safety";
    c.anchor = Eigen::Vector3d(0.0, y, 0.0);
    c.initial_slack = 0.15;
    c.stiffness = 5000.0;
    c.damping = 200.0;
    p.cables.push_back(c);
  }
  Plant plant;
  plant.initialize(p);
  const double mg = plant.totalMass() * 9.81;
  EXPECT_NEAR(plant.totalMass(), 60.0, 1e-9);
  plant.advance(0.5);
  const GroundTruth g0 = plant.groundTruth();
  const double z0 = g0.base_position.z();
  EXPECT_NEAR(footForceZ(g0) + 4 * p.jets.model.thrust_min, mg, 0.01 * mg);
  const double u = ironflight::jet_model::steadyStateThrottle(p.jets.model, 1.2 * mg / 4.0);
  plant.setThrottleCommands({u, u, u, u});
  double min_feet = 1e9, max_z = 0.0;
  for (int k = 0; k < 100; ++k) {
    plant.advance(0.1);
    const GroundTruth g = plant.groundTruth();
    min_feet = std::min(min_feet, footForceZ(g));
    max_z = std::max(max_z, g.base_position.z());
  }
  const GroundTruth g = plant.groundTruth();
  double thrust = 0.0;
  for (double t : g.thrust) thrust += t;
  EXPECT_GT(thrust, 1.15 * mg);
  EXPECT_DOUBLE_EQ(min_feet, 0.0);           // feet unloaded
  EXPECT_GT(g.base_position.z(), z0 + 0.1);  // lifted off ...
  EXPECT_LT(max_z, z0 + 0.3);                // ... and held by the safety cables
  // At rest on the cables: their vertical pull balances thrust - weight.
  double pull = 0.0;
  const Eigen::Vector3d eyelet = plant.framePose("tether_eyelet").translation();
  for (size_t i = 0; i < 2; ++i) {
    pull += g.cable_tension[i] * (eyelet - p.cables[i].anchor).normalized().z();
    EXPECT_NEAR(g.cable_tension[i], p.cables[i].stiffness * g.cable_stretch[i], 0.02 * mg);
  }
  EXPECT_NEAR(pull, thrust - mg, 0.03 * mg);
  EXPECT_LT(g.base_orientation.angularDistance(g0.base_orientation), 0.05);
  // Back to idle: it comes down and stands again.
  plant.setThrottleCommands({0, 0, 0, 0});
  plant.advance(8.0);
  const GroundTruth down = plant.groundTruth();
  double idle_thrust = 0.0;
  for (double t : down.thrust) idle_thrust += t;
  EXPECT_NEAR(footForceZ(down) + idle_thrust, mg, 0.02 * mg);
  EXPECT_NEAR(down.base_position.z(), z0, 0.01);
  EXPECT_LT(down.base_linear_velocity.norm(), 0.01);
  EXPECT_DOUBLE_EQ(down.cable_tension[0], 0.0);
}

TEST(PlantPhysics, TetherTautAndSlack) {
  PlantParameters p = test::ownParameters();
  Plant plant;
  plant.initialize(p);
  plant.advance(0.5);
  EXPECT_DOUBLE_EQ(plant.groundTruth().cable_tension[0], 0.0);  // slightly slack at rest
  // Lower the ground away: the robot hangs on the rope.
  PlantParameters hang = p;
  hang.contact.ground_height = -1.0;
  hang.initial.place_on_ground = false;
  hang.initial.base_position = plant.groundTruth().base_position;
  hang.cables[0].rest_length = 0.5;
  hang.cables[0].anchor_above_attach = false;
  const Eigen::Vector3d eyelet = plant.framePose("tether_eyelet").translation();
  hang.cables[0].anchor = eyelet + Eigen::Vector3d(0, 0, 0.6);  // above the eyelet
  Plant hanging;
  hanging.initialize(hang);
  hanging.advance(3.0);
  // Averaged over 2 s (the robot swings on the rope): T = m g = k stretch.
  double tension = 0.0, stretch = 0.0, feet = 0.0;
  const int n = 400;
  for (int k = 0; k < n; ++k) {
    hanging.advance(0.005);
    const GroundTruth g = hanging.groundTruth();
    tension += g.cable_tension[0] / n;
    stretch += g.cable_stretch[0] / n;
    feet += footForceZ(g);
    EXPECT_GE(g.cable_tension[0], 0.0);
  }
  const double mg = hanging.totalMass() * 9.81;
  EXPECT_NEAR(tension, mg, 0.02 * mg);
  EXPECT_NEAR(tension, hang.cables[0].stiffness * stretch, 0.01 * mg);
  EXPECT_DOUBLE_EQ(feet, 0.0);
  // Release the rope (tether "off" fault): no tension at all.
  hanging.injectFault({"tether", FaultKind::Off, hanging.time(), 0.0, 0.0});
  hanging.advance(0.01);
  EXPECT_DOUBLE_EQ(hanging.groundTruth().cable_tension[0], 0.0);
}

TEST(PlantPhysics, FtReadsThrustPlusTurbineWeightAtRest) {
  PlantParameters p = test::ownParameters();
  p.jets.start_running = true;
  Plant plant;
  plant.initialize(p);
  plant.advance(2.0);
  const auto w = plant.trueFtWrenches();
  const auto g = plant.groundTruth();
  const auto& model = plant.robotModel();
  // The (noise-free) FT samples taken now report exactly that wrench.
  const auto samples = plant.takeFtSamples();
  ASSERT_GE(samples.size(), w.size());
  for (size_t k = samples.size() - w.size(); k < samples.size(); ++k) {
    const auto& s = samples[k];
    EXPECT_NEAR(s.stamp, g.time, 1e-12);
    EXPECT_LT((s.wrench - w[static_cast<size_t>(s.jet)]).norm(), 1e-9) << "jet " << s.jet;
  }
  for (size_t i = 0; i < w.size(); ++i) {
    const auto& jet = p.jets.jets[i];
    const double m = model.link(jet.frame).mass_properties.mass;
    const Eigen::Isometry3d ft = plant.framePose(jet.ft_frame);
    const Eigen::Isometry3d nozzle = plant.framePose(jet.frame);
    const Eigen::Vector3d expected_world = -nozzle.linear().col(2) * g.thrust[i] + Eigen::Vector3d(0, 0, -9.81 * m);
    const Eigen::Vector3d measured_world = ft.linear() * w[i].head<3>();
    EXPECT_LT((measured_world - expected_world).norm(), 0.05) << jet.frame << " " << measured_world.transpose();
  }
}

TEST(PlantPhysics, JointLoopTracksAStepWithinLimits) {
  Plant plant;
  plant.initialize(test::ownParameters());
  const auto& names = plant.jointNames();
  const auto& model = plant.robotModel();
  plant.advance(0.5);
  // Step the left elbow by 0.5 rad and ask the shoulder pitch past its limit.
  const int elbow = model.jointIndex("l_elbow"), pitch = model.jointIndex("l_shoulder_pitch");
  const double elbow_target = plant.groundTruth().joint_position[elbow] + 0.5;
  plant.setJointReferences({"l_elbow", "l_shoulder_pitch"}, {elbow_target, 1.0});
  double max_speed = 0.0, max_pitch = -1e9, max_torque = 0.0;
  for (int k = 0; k < 1500; ++k) {
    plant.advance(0.001);
    const auto g = plant.groundTruth();
    max_speed = std::max(max_speed, std::abs(g.joint_velocity[elbow]));
    max_pitch = std::max(max_pitch, g.joint_position[pitch]);
    max_torque = std::max(max_torque, std::abs(g.joint_torque[elbow]));
  }
  const auto g = plant.groundTruth();
  EXPECT_NEAR(g.joint_position[elbow], elbow_target, 0.03);
  EXPECT_LT(max_speed, 1.2 * model.joints[elbow].velocity_limit);
  EXPECT_LE(max_torque, model.joints[elbow].effort_limit + 1e-9);
  EXPECT_LT(max_pitch, model.joints[pitch].upper + 0.01);  // reference clamped into the limits
  EXPECT_NEAR(g.joint_position[pitch], model.joints[pitch].upper, 0.03);
  EXPECT_EQ(names.size(), 8u);
  EXPECT_THROW(plant.setJointReferences({"no_such_joint"}, {0.0}), std::invalid_argument);
}

// Lifted off the ground and hanging still on the rope: tension = m g within
// 1 %. The robot is pitched so that its COM is right below the eyelet, the
// anchor right above it and the rest length set for the static stretch, so
// it starts (almost) at equilibrium and there is no pendulum swing to average.
TEST(PlantPhysics, HangingStillRopeTensionIsWeight) {
  PlantParameters p = test::ownParameters();
  p.contact.ground_height = -5.0;
  p.initial.place_on_ground = false;
  p.initial.base_position = Eigen::Vector3d(0.0, 0.0, 1.0);
  p.cables.resize(1);
  Eigen::Vector3d eyelet;
  double mass = 0.0;
  {
    Plant probe;
    probe.initialize(p);
    mass = probe.totalMass();
    const Eigen::Vector3d d = probe.framePose("tether_eyelet").translation() - probe.groundTruth().com_position;
    p.initial.base_rpy.y() = std::atan2(-d.x(), d.z());  // R_y(pitch) d is vertical
    Plant pitched;
    pitched.initialize(p);
    eyelet = pitched.framePose("tether_eyelet").translation();
    const Eigen::Vector3d below = eyelet - pitched.groundTruth().com_position;
    EXPECT_LT(below.head<2>().norm(), 1e-9);
  }
  auto& rope = p.cables[0];
  rope.anchor_above_attach = false;
  rope.anchor = eyelet + Eigen::Vector3d(0.0, 0.0, 0.6);
  rope.rest_length = 0.6 - mass * p.gravity / rope.stiffness;  // static stretch
  Plant plant;
  plant.initialize(p);
  const double mg = plant.totalMass() * p.gravity;
  plant.advance(3.0);
  double min_tension = 1e9, max_tension = 0.0;
  for (int k = 0; k < 500; ++k) {
    plant.advance(0.001);
    const GroundTruth g = plant.groundTruth();
    min_tension = std::min(min_tension, g.cable_tension[0]);
    max_tension = std::max(max_tension, g.cable_tension[0]);
    EXPECT_DOUBLE_EQ(footForceZ(g), 0.0);
  }
  const GroundTruth g = plant.groundTruth();
  std::printf("hanging: tension %.2f .. %.2f N over 0.5 s, m g = %.2f N\n", min_tension, max_tension, mg);
  EXPECT_NEAR(min_tension, mg, 0.01 * mg);
  EXPECT_NEAR(max_tension, mg, 0.01 * mg);
  EXPECT_NEAR(g.cable_tension[0], p.cables[0].stiffness * g.cable_stretch[0], 0.01 * mg);
  EXPECT_LT(g.com_velocity.norm(), 0.01);  // still
}

TEST(PlantPhysics, StiffnessFloorCapRejectsABandwidthBelowTheLoopsOwn) {
  PlantParameters p = test::ownParameters();
  p.joint_control.max_natural_frequency = p.joint_control.natural_frequency - 1.0;
  Plant plant;
  try {
    plant.initialize(p);
    FAIL() << "initialize accepted max_natural_frequency < natural_frequency";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_natural_frequency"), std::string::npos) << e.what();
  }
}

// The ECU's failsafe on command loss: commands stop (jet control died) and
// the turbine goes to idle after command_loss_idle_after, then shuts down
// after command_loss_off_after; a turbine that never had a command keeps
// running (start_running), and commands that go on keep it where they say.
TEST(PlantPhysics, EcuFailsafeIdlesThenStopsATurbineWhoseCommandsStop) {
  PlantParameters p = test::ownParameters();
  p.jets.start_running = true;
  const PlantParameters shipped = loadPlantParameters(test::ownModelDir() + "/plant.yaml");
  p.jets.command_loss_idle_after = shipped.jets.command_loss_idle_after;  // 0.5 s
  p.jets.command_loss_off_after = shipped.jets.command_loss_off_after;    // 2 s
  ASSERT_GT(p.jets.command_loss_idle_after, 0.0);
  ASSERT_GT(p.jets.command_loss_off_after, p.jets.command_loss_idle_after);
  Plant plant;
  plant.initialize(p);
  const std::size_t n = p.jets.jets.size();
  plant.advance(3.0);  // never commanded: no failsafe
  for (auto s : plant.groundTruth().turbine_status) EXPECT_EQ(s, TurbineStatus::Running);
  // 40 % at 10 Hz for 2 s, as jet control commands, then nothing (jet control died).
  for (int k = 0; k < 20; ++k) {
    plant.setThrottleCommands(std::vector<double>(n, 40.0));
    plant.advance(0.1);
  }
  EXPECT_NEAR(plant.groundTruth().throttle[0], 40.0, 1e-9);
  const double silent_from = plant.time() - 0.1;  // the last command
  double idle_at = -1.0, stopping_at = -1.0;
  while (plant.time() < silent_from + 4.0) {
    plant.advance(0.01);
    const GroundTruth g = plant.groundTruth();
    if (idle_at < 0 && g.throttle[0] == 0.0) idle_at = plant.time() - silent_from;
    if (stopping_at < 0 && g.turbine_status[0] != TurbineStatus::Running) stopping_at = plant.time() - silent_from;
  }
  // Idle at the first ECU sample (10 Hz) past 0.5 s; off past 2 s (to one 10 ms look).
  EXPECT_GT(idle_at, p.jets.command_loss_idle_after);
  EXPECT_LE(idle_at, p.jets.command_loss_idle_after + 0.1 + 0.01 + 1e-9);
  EXPECT_GT(stopping_at, p.jets.command_loss_off_after);
  EXPECT_LE(stopping_at, p.jets.command_loss_off_after + 0.01 + 1e-9);
  for (auto s : plant.groundTruth().turbine_status) EXPECT_EQ(s, TurbineStatus::ShuttingDown);
  EXPECT_LT(plant.groundTruth().thrust[0], p.jets.model.thrust_min);  // spooling down

  // With the failsafe off (0) the last command holds for ever.
  PlantParameters hold = test::ownParameters();
  hold.jets.start_running = true;
  hold.jets.command_loss_idle_after = 0.0;
  hold.jets.command_loss_off_after = 0.0;
  Plant held;
  held.initialize(hold);
  held.setThrottleCommands(std::vector<double>(n, 40.0));
  held.advance(5.0);
  EXPECT_NEAR(held.groundTruth().throttle[0], 40.0, 1e-9);
  for (auto s : held.groundTruth().turbine_status) EXPECT_EQ(s, TurbineStatus::Running);

  PlantParameters bad = test::ownParameters();
  bad.jets.command_loss_idle_after = 1.0;
  bad.jets.command_loss_off_after = 0.5;
  Plant refused;
  EXPECT_THROW(refused.initialize(bad), std::invalid_argument);
}
