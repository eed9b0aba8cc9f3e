// Offset-free hover with a model error: the CoM-error integral state.
#include "closed_loop_scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace ironflight::flight_control;
using namespace ironflight::flight_control::testing;

// The robot is 3 kg heavier than the model the MPC is given: the CoM-error
// integral removes the steady-state altitude error.
TEST(ClosedLoop, IntegralActionRemovesMassMismatch) {
  MpcParameters p = loadMpcParameters("components/flight_controller/lib/config/mpc.yaml");
  p.joints.posture.setZero();
  p.joints.position_min.setConstant(-1.0);
  p.joints.position_max.setConstant(1.0);
  PointMassSim sim(p.jets);
  sim.mass = 69.0;
  sim.time = 50.0;
  sim.com = Eigen::Vector3d(0.0, 0.0, 1.6);
  const double model_mass = 66.0;
  for (auto& j : sim.jets) j = {model_mass * sim.gravity / 4.0, 0.0};
  sim.applied_throttle.setConstant(ironflight::jet_model::steadyStateThrottle(p.jets, sim.jets[0].thrust));
  MultiRateMpc mpc;
  mpc.initialize(p);
  ReferencePoint ref;
  ref.com_position = sim.com;
  double max_error = 0.0, final_error = 0.0;
  for (int c = 0; c < 1600; ++c) {  // 8 s
    MpcInput in = sim.mpcInput();
    in.geometry.mass = model_mass;
    in.linear_momentum = model_mass * sim.velocity;
    in.reference = {ref};
    mpc.setInput(in);
    ASSERT_TRUE(mpc.advance()) << mpc.getOutput().message;
    sim.step(0.005, mpc.getOutput().joint_position_references, mpc.getOutput().throttle_setpoints);
    const double e = (sim.com - ref.com_position).norm();
    max_error = std::max(max_error, e);
    final_error = e;
  }
  std::printf("mass_mismatch_max_error_m: %.4f final_error_m: %.4f com_integral_z: %.4f\n", max_error, final_error,
              mpc.comErrorIntegral().z());
  // Without the integral the MPC settles ~0.8 m low (its model believes the
  // extra thrust lifts the robot); with it the sag is bounded and removed.
  EXPECT_LT(max_error, 0.3);
  EXPECT_LT(final_error, 0.03);
  EXPECT_LT(mpc.comErrorIntegral().z(), -1e-3);  // it sagged, the integral holds it up
}
