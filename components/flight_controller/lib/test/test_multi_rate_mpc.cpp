// Unit tests of MultiRateMpc on the analytic jet geometry of point_mass_sim.hpp.
#include "ironflight/flight_control/multi_rate_mpc.hpp"
#include "ironflight/qp/qp_io.hpp"
#include "point_mass_sim.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <unistd.h>

using namespace ironflight::flight_control;
using ironflight::flight_control::testing::PointMassSim;
namespace jm = ironflight::jet_model;

namespace {

jm::JetModelParameters jets() { return jm::loadJetModelParameters("models/ironflight-mk3/jets.yaml"); }

MpcParameters parameters() {
  MpcParameters p;
  p.jets = jets();
  p.qp.eps_abs = 1e-7;
  p.qp.eps_rel = 1e-7;
  p.qp.max_iterations = 50;
  return p;
}

// Hover equilibrium in the air: thrusts sum to m g (equal by symmetry of the
// geometry), zero momentum, throttles at their steady-state value.
PointMassSim hoverSim(const jm::JetModelParameters& jp, double time = 10.0) {
  PointMassSim sim(jp);
  sim.time = time;
  sim.com = Eigen::Vector3d(0.0, 0.0, 1.6);
  const double T = sim.mass * sim.gravity / 4.0;
  for (auto& j : sim.jets) j = {T, 0.0};
  sim.applied_throttle.setConstant(jm::steadyStateThrottle(jp, T));
  return sim;
}

MpcInput hoverInput(const PointMassSim& sim, const Eigen::Vector3d& com_ref) {
  MpcInput in = sim.mpcInput();
  ReferencePoint r;
  r.com_position = com_ref;
  r.rpy = sim.rpy;
  r.alpha = 1.0;
  in.reference = {r};
  return in;
}

}  // namespace

TEST(MultiRateMpc, HorizonIsWarpedThenCoarse) {
  MultiRateMpc mpc;
  mpc.initialize(parameters());
  const auto& dt = mpc.stepDurations();
  ASSERT_EQ(dt.size(), 17u);
  EXPECT_NEAR(dt[0], 0.005, 1e-12);
  double fine = 0.0;
  for (int k = 0; k < 7; ++k) {
    fine += dt[k];
    if (k > 0) {
      EXPECT_GT(dt[k], dt[k - 1]);
    }
  }
  EXPECT_NEAR(fine, 0.1, 1e-12);
  for (int k = 7; k < 17; ++k) EXPECT_NEAR(dt[k], 0.1, 1e-12);
  EXPECT_NEAR(mpc.horizonNodeTimes().back(), 1.1, 1e-9);
}

TEST(MultiRateMpc, QpPatternIsConstantAcrossCycles) {
  const auto jp = jets();
  MultiRateMpc mpc;
  mpc.initialize(parameters());
  PointMassSim sim = hoverSim(jp);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  std::vector<int> outer, inner, p_outer, p_inner;
  for (int cycle = 0; cycle < 40; ++cycle) {
    PointMassSim s = sim;
    s.time = 10.0 + 0.005 * cycle + 0.0013;  // every phase w.r.t. the 10 Hz clock
    s.com += 0.05 * Eigen::Vector3d(d(rng), d(rng), d(rng));
    s.velocity = 0.2 * Eigen::Vector3d(d(rng), d(rng), d(rng));
    s.rpy = 0.05 * Eigen::Vector3d(d(rng), d(rng), d(rng));
    for (int j = 0; j < 8; ++j) s.joints[j] = 0.2 + 0.1 * d(rng);
    for (auto& j : s.jets) j = {j.thrust + 10.0 * d(rng), 20.0 * d(rng)};
    mpc.setInput(hoverInput(s, Eigen::Vector3d(0.0, 0.0, 1.6 + 0.3 * d(rng))));
    ASSERT_TRUE(mpc.advance()) << mpc.getOutput().message;
    const auto& A = mpc.qpProblem().A;
    const auto& P = mpc.qpProblem().P;
    std::vector<int> o(A.outerIndexPtr(), A.outerIndexPtr() + A.cols() + 1);
    std::vector<int> i(A.innerIndexPtr(), A.innerIndexPtr() + A.nonZeros());
    std::vector<int> po(P.outerIndexPtr(), P.outerIndexPtr() + P.cols() + 1);
    std::vector<int> pi(P.innerIndexPtr(), P.innerIndexPtr() + P.nonZeros());
    if (cycle == 0) {
      outer = o, inner = i, p_outer = po, p_inner = pi;
    } else {
      EXPECT_EQ(o, outer) << "cycle " << cycle;
      EXPECT_EQ(i, inner) << "cycle " << cycle;
      EXPECT_EQ(po, p_outer);
      EXPECT_EQ(pi, p_inner);
    }
  }
  EXPECT_EQ(mpc.symbolicAnalysisCount(), 1);
}

// bench_mpc --write-qps and the node's qp_dump_dir write qpProblem(): it must
// be the QP of that cycle, and the file must give it back exactly.
TEST(MultiRateMpc, WrittenQpIsTheSolvedOneAndReadsBackExactly) {
  const auto jp = jets();
  MultiRateMpc mpc;
  mpc.initialize(parameters());
  PointMassSim sim = hoverSim(jp);
  sim.com.x() += 0.03;
  for (auto& j : sim.jets) j.thrust += 5.0;
  mpc.setInput(hoverInput(sim, Eigen::Vector3d(0.0, 0.0, 1.7)));
  ASSERT_TRUE(mpc.advance()) << mpc.getOutput().message;
  const ironflight::qp::QpProblem& qp = mpc.qpProblem();
  const std::string path =
      (std::filesystem::temp_directory_path() / ("mpc_qp_" + std::to_string(::getpid()) + ".qp")).string();
  ironflight::qp::writeQp(path, qp);
  const ironflight::qp::QpProblem back = ironflight::qp::readQp(path);
  std::filesystem::remove(path);
  using Upper = Eigen::MatrixXd;
  EXPECT_EQ(Upper(Eigen::MatrixXd(qp.P).triangularView<Eigen::Upper>()),
            Upper(Eigen::MatrixXd(back.P).triangularView<Eigen::Upper>()));
  EXPECT_EQ(Eigen::MatrixXd(qp.A), Eigen::MatrixXd(back.A));
  EXPECT_EQ(qp.q, back.q);
  EXPECT_EQ(qp.l, back.l);
  EXPECT_EQ(qp.u, back.u);
  // The file alone is enough to solve that cycle again (qp_solve does this).
  ironflight::qp::QpSettings settings = parameters().qp;
  const ironflight::qp::QpResult r = ironflight::qp::solveQp(back, settings);
  ASSERT_EQ(r.status, ironflight::qp::QpStatus::Solved) << r.message;
  EXPECT_EQ(mpc.getOutput().qp_status, ironflight::qp::QpStatus::Solved);
  EXPECT_LE(r.primal_residual, 1e-6);
  EXPECT_LE(r.dual_residual, 1e-6);
}

TEST(MultiRateMpc, HoverEquilibriumGivesZeroIncrementsAndSteadyThrottles) {
  const auto jp = jets();
  MultiRateMpc mpc;
  mpc.initialize(parameters());
  const PointMassSim sim = hoverSim(jp);
  const double u_ss = sim.applied_throttle[0];
  for (int cycle = 0; cycle < 5; ++cycle) {
    MpcInput in = hoverInput(sim, sim.com);
    in.time += 0.005 * cycle;
    mpc.setInput(in);
    ASSERT_TRUE(mpc.advance()) << mpc.getOutput().message;
    const auto& out = mpc.getOutput();
    EXPECT_EQ(out.status, MpcStatus::Ok);
    EXPECT_LT((out.joint_position_references - sim.joints).cwiseAbs().maxCoeff(), 1e-4);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(out.throttle_setpoints[i], u_ss, 0.05) << "jet " << i;
    // The whole plan stays at the equilibrium.
    for (const auto& node : out.predicted) {
      EXPECT_LT((node.state.segment<3>(StateIndex::com_position) - sim.com).norm(), 1e-3);
      EXPECT_LT((node.state.segment<4>(StateIndex::thrust).array() - sim.jets[0].thrust).abs().maxCoeff(), 0.1);
    }
  }
}

TEST(MultiRateMpc, AltitudeStepRaisesThrottles) {
  const auto jp = jets();
  MultiRateMpc mpc;
  mpc.initialize(parameters());
  const PointMassSim sim = hoverSim(jp);
  const double u_ss = sim.applied_throttle[0];
  mpc.setInput(hoverInput(sim, sim.com + Eigen::Vector3d(0, 0, 0.3)));
  ASSERT_TRUE(mpc.advance()) << mpc.getOutput().message;
  const auto& out = mpc.getOutput();
  for (int i = 0; i < 4; ++i) EXPECT_GT(out.throttle_setpoints[i], u_ss + 1.0) << "jet " << i;
  // The jets take a few hundred ms to spool up: within the 1.1 s horizon the
  // CoM is planned to rise and to be moving up at the end.
  EXPECT_GT(out.predicted.back().state[StateIndex::com_position + 2], sim.com.z() + 0.005);
  EXPECT_GT(out.predicted.back().state[StateIndex::linear_momentum + 2], 1.0);
  // And a step down lowers them.
  MultiRateMpc down;
  down.initialize(parameters());
  down.setInput(hoverInput(sim, sim.com - Eigen::Vector3d(0, 0, 0.3)));
  ASSERT_TRUE(down.advance());
  for (int i = 0; i < 4; ++i) EXPECT_LT(down.getOutput().throttle_setpoints[i], u_ss - 1.0) << "jet " << i;
}

TEST(MultiRateMpc, ThrottlePlanIsPiecewiseConstantAt10Hz) {
  const auto jp = jets();
  MultiRateMpc mpc;
  mpc.initialize(parameters());
  PointMassSim sim = hoverSim(jp);
  for (double t : {10.0, 10.037, 10.0951, 10.1}) {
    sim.time = t;
    mpc.setInput(hoverInput(sim, sim.com + Eigen::Vector3d(0.0, 0.0, 0.5)));
    ASSERT_TRUE(mpc.advance()) << mpc.getOutput().message;
    const auto& out = mpc.getOutput();
    ASSERT_GE(out.throttle_plan.size(), 2u);
    // Segment 0 is the throttle applied now; segments start on the 10 Hz clock.
    EXPECT_LT((out.throttle_plan[0].throttle - sim.applied_throttle).norm(), 1e-9);
    for (size_t s = 0; s < out.throttle_plan.size(); ++s) {
      const double start = out.throttle_plan[s].start_time;
      EXPECT_NEAR(start / 0.1, std::round(start / 0.1), 1e-6) << "t " << t << " segment " << s;
      if (s > 0) {
        EXPECT_NEAR(start - out.throttle_plan[s - 1].start_time, 0.1, 1e-9);
      }
    }
    EXPECT_LE(out.throttle_plan[0].start_time, t + 1e-9);
    EXPECT_GT(out.throttle_plan[1].start_time, t);
    EXPECT_NEAR(out.throttle_setpoint_time, out.throttle_plan[1].start_time, 1e-12);
    EXPECT_LT((out.throttle_setpoints - out.throttle_plan[1].throttle).norm(), 1e-12);
    // Every step's throttle is the time average of the segments it covers:
    // a step inside one segment has exactly that segment's throttle.
    for (size_t k = 0; k + 1 < out.predicted.size(); ++k) {
      const double a = out.predicted[k].time, b = out.predicted[k + 1].time;
      Eigen::Vector4d mean = Eigen::Vector4d::Zero();
      for (size_t s = 0; s < out.throttle_plan.size(); ++s) {
        const double s0 = s == 0 ? -1e9 : out.throttle_plan[s].start_time;
        const double s1 = s + 1 < out.throttle_plan.size() ? out.throttle_plan[s + 1].start_time : 1e9;
        mean += std::max(0.0, std::min(b, s1) - std::max(a, s0)) / (b - a) * out.throttle_plan[s].throttle;
      }
      EXPECT_LT((out.predicted[k].throttle - mean).norm(), 1e-6) << "t " << t << " step " << k;
    }
    // The plan actually changes throttle between segments (not trivially constant).
    EXPECT_GT((out.throttle_plan[1].throttle - out.throttle_plan[0].throttle).norm(), 1.0);
  }
}

TEST(MultiRateMpc, PlanRespectsThrottleAndJointLimits) {
  const auto jp = jets();
  MpcParameters p = parameters();
  p.joints.position_min = JointVector::Constant(-0.05);
  p.joints.position_max = JointVector::Constant(0.05);
  p.joints.velocity_max = JointVector::Constant(0.5);
  MultiRateMpc mpc;
  mpc.initialize(p);
  const PointMassSim sim = hoverSim(jp);
  // Far up and sideways: throttles saturate, joints want to tilt the arm jets.
  mpc.setInput(hoverInput(sim, sim.com + Eigen::Vector3d(2.0, -2.0, 5.0)));
  ASSERT_TRUE(mpc.advance()) << mpc.getOutput().message;
  const auto& out = mpc.getOutput();
  double u_max = 0.0, q_abs_max = 0.0;
  for (const auto& seg : out.throttle_plan) {
    EXPECT_GE(seg.throttle.minCoeff(), p.throttle_min - 1e-5);
    EXPECT_LE(seg.throttle.maxCoeff(), p.throttle_max + 1e-5);
    u_max = std::max(u_max, seg.throttle.maxCoeff());
  }
  EXPECT_GT(u_max, p.throttle_max - 0.5) << "the reference should saturate the throttles";
  for (size_t k = 0; k < out.predicted.size(); ++k) {
    const auto& q = out.predicted[k].joint_positions;
    EXPECT_GE(q.minCoeff(), -0.05 - 1e-5);
    EXPECT_LE(q.maxCoeff(), 0.05 + 1e-5);
    q_abs_max = std::max(q_abs_max, q.cwiseAbs().maxCoeff());
    if (k > 0) {
      const double dt = out.predicted[k].time - out.predicted[k - 1].time;
      EXPECT_LE((q - out.predicted[k - 1].joint_positions).cwiseAbs().maxCoeff(), 0.5 * dt + 1e-6) << "step " << k;
    }
  }
  EXPECT_GT(q_abs_max, 0.04) << "the joints should be pushed to their limits";
}

TEST(MultiRateMpc, FallbackHoldsLastPlanThenFails) {
  const auto jp = jets();
  MpcParameters p = parameters();
  p.fallback_max_duration = 0.05;
  MultiRateMpc mpc;
  mpc.initialize(p);
  PointMassSim sim = hoverSim(jp);
  const Eigen::Vector3d ref = sim.com + Eigen::Vector3d(0, 0, 0.2);
  for (int c = 0; c < 4; ++c) {
    mpc.setInput(hoverInput(sim, ref));
    ASSERT_TRUE(mpc.advance());
    sim.time += 0.005;
  }
  const double good_time = sim.time - 0.005;
  const auto good = mpc.getOutput();
  // Impossible bounds: a joint far beyond its limit cannot come back within one step.
  int held = 0;
  bool failed = false;
  for (int c = 0; c < 20; ++c) {
    PointMassSim bad = sim;
    bad.joints[1] = p.joints.position_max[1] + 0.5;
    mpc.setInput(hoverInput(bad, ref));
    EXPECT_FALSE(mpc.advance());
    const auto& out = mpc.getOutput();
    EXPECT_NE(out.qp_status, ironflight::qp::QpStatus::Solved);
    EXPECT_TRUE(out.fallback_active);
    if (sim.time - good_time <= p.fallback_max_duration + 1e-9) {
      EXPECT_EQ(out.status, MpcStatus::Fallback) << out.message;
      EXPECT_NE(out.message.find("holding"), std::string::npos) << out.message;
      // The held plan: its throttles, joints near the good plan's.
      EXPECT_LT((out.throttle_setpoints - good.throttle_setpoints).norm(), 1e-9);
      EXPECT_LT((out.joint_position_references - good.joint_position_references).norm(), 1e-2);
      ++held;
    } else {
      EXPECT_EQ(out.status, MpcStatus::Failed) << out.message;
      EXPECT_NE(out.message.find("older than fallback_max_duration"), std::string::npos) << out.message;
      failed = true;
    }
    sim.time += 0.005;
  }
  EXPECT_GE(held, 9);
  EXPECT_TRUE(failed);
  // Back to a feasible problem: the MPC recovers.
  mpc.setInput(hoverInput(sim, ref));
  EXPECT_TRUE(mpc.advance());
  EXPECT_EQ(mpc.getOutput().status, MpcStatus::Ok);
  EXPECT_FALSE(mpc.getOutput().fallback_active);
  // Infeasible cycles only changed values: still one symbolic analysis.
  EXPECT_EQ(mpc.symbolicAnalysisCount(), 1);
}

TEST(MultiRateMpc, FailsWithoutAnyPlan) {
  const auto jp = jets();
  MultiRateMpc mpc;
  mpc.initialize(parameters());
  PointMassSim bad = hoverSim(jp);
  bad.joints[0] = 3.0;
  mpc.setInput(hoverInput(bad, bad.com));
  EXPECT_FALSE(mpc.advance());
  EXPECT_EQ(mpc.getOutput().status, MpcStatus::Failed);
  EXPECT_NE(mpc.getOutput().message.find("no previous plan"), std::string::npos);
}

TEST(MultiRateMpc, RefusesPitchNearTheRpySingularity) {
  const auto jp = jets();
  MultiRateMpc mpc;
  mpc.initialize(parameters());
  PointMassSim sim = hoverSim(jp);
  sim.rpy.y() = 1.4;
  mpc.setInput(hoverInput(sim, sim.com));
  EXPECT_FALSE(mpc.advance());
  EXPECT_NE(mpc.getOutput().message.find("pitch"), std::string::npos) << mpc.getOutput().message;
  EXPECT_NEAR(rpyRateToAngularVelocity(Eigen::Vector3d(0.3, M_PI / 2, 0.2)).determinant(), 0.0, 1e-12);
}

TEST(MultiRateMpc, BadInputsNameTheField) {
  const auto jp = jets();
  MultiRateMpc mpc;
  mpc.initialize(parameters());
  const PointMassSim sim = hoverSim(jp);
  auto expectThrow = [&](MpcInput in, const std::string& field) {
    try {
      mpc.setInput(in);
      FAIL() << "no exception for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  MpcInput in = hoverInput(sim, sim.com);
  in.geometry.mass = 0.0;
  expectThrow(in, "geometry.mass");
  in = hoverInput(sim, sim.com);
  in.reference.resize(3);
  expectThrow(in, "reference");
  in = hoverInput(sim, sim.com);
  in.thrust[2] = NAN;
  expectThrow(in, "thrust");
  in = hoverInput(sim, sim.com);
  in.reference[0].alpha = 1.5;
  expectThrow(in, "alpha");
  EXPECT_THROW(MultiRateMpc().advance(), std::logic_error);
}

TEST(MultiRateMpc, IntegralsFadeWithAlphaOnTheWayDown) {
  const auto jp = jets();
  MultiRateMpc mpc;
  mpc.initialize(parameters());
  const PointMassSim sim = hoverSim(jp);
  // Hovering 2 cm below the reference and tilted: both integrals grow.
  MpcInput in = hoverInput(sim, sim.com + Eigen::Vector3d(0, 0, 0.02));
  in.reference[0].rpy.x() = sim.rpy.x() - 0.01;
  for (int cycle = 0; cycle < 20; ++cycle) {
    in.time = sim.time + 0.005 * cycle;
    mpc.setInput(in);
    ASSERT_TRUE(mpc.advance()) << mpc.getOutput().message;
  }
  const Eigen::Vector3d com_integral = mpc.comErrorIntegral(), rpy_integral = mpc.rpyErrorIntegral();
  ASSERT_LT(com_integral.z(), -1e-3);
  ASSERT_GT(rpy_integral.x(), 1e-5);
  // The landing ramp, on the reference: alpha 1 -> 0.5 -> 0 with no error
  // left (nothing new to integrate): the integrals scale with alpha.
  MpcInput ground = hoverInput(sim, sim.com);
  double t = in.time;
  for (double alpha : {0.5, 0.0}) {
    ground.time = (t += 0.005);
    ground.reference[0].alpha = alpha;
    mpc.setInput(ground);
    mpc.advance();
    EXPECT_LT((mpc.comErrorIntegral() - alpha * com_integral).norm(), 1e-12) << "alpha " << alpha;
    EXPECT_LT((mpc.rpyErrorIntegral() - alpha * rpy_integral).norm(), 1e-12) << "alpha " << alpha;
  }
  // On the way up (take-off) nothing is scaled: the integrals run at rate alpha.
  MultiRateMpc up;
  up.initialize(parameters());
  MpcInput rising = hoverInput(sim, sim.com + Eigen::Vector3d(0, 0, 0.02));
  rising.reference[0].alpha = 0.5;
  rising.time = 0.0;
  up.setInput(rising);
  up.advance();
  rising.reference[0].alpha = 0.6;
  rising.time = 0.005;
  up.setInput(rising);
  up.advance();
  EXPECT_NEAR(up.comErrorIntegral().z(), -0.02 * 0.005 * 0.6, 1e-12);
}

TEST(MultiRateMpc, OnTheGroundTheArmsWalkToThePostureAtTheGroundedRate) {
  const auto jp = jets();
  MpcParameters p = parameters();
  p.grounded_below_alpha = 0.9;
  p.grounded_posture_rate = 0.1;
  PointMassSim sim = hoverSim(jp);
  p.joints.posture = sim.joints;
  // The flight left the arms 0.05 rad off the posture; the landing ramp is at alpha 0.5.
  const JointVector off = sim.joints + JointVector::Constant(0.05);
  MpcInput in = hoverInput(sim, sim.com);
  in.joint_positions = off;
  in.reference[0].alpha = 0.5;
  MultiRateMpc mpc;
  mpc.initialize(p);
  mpc.setInput(in);
  ASSERT_TRUE(mpc.advance()) << mpc.getOutput().message;
  const auto& out = mpc.getOutput();
  const double dt0 = mpc.horizonNodeTimes()[1] - mpc.horizonNodeTimes()[0];
  // First increment: the rate times the first step, towards the posture.
  EXPECT_LT((out.joint_position_references - (off - JointVector::Constant(0.1 * dt0))).cwiseAbs().maxCoeff(), 1e-7);
  // Along the plan the arms keep walking and never pass the posture.
  double last = 0.05;
  for (const auto& node : out.predicted) {
    const double dev = (node.joint_positions - sim.joints).maxCoeff();
    EXPECT_LE(dev, last + 1e-9);
    EXPECT_GE(dev, -1e-9);
    last = dev;
  }
  EXPECT_LT(last, 0.05 - 0.03);  // walked at 0.1 rad/s over the joint plan (0.04 rad in its 0.4 s)
  // Rate 0: held where they are (the old behaviour).
  p.grounded_posture_rate = 0.0;
  MultiRateMpc held;
  held.initialize(p);
  held.setInput(in);
  ASSERT_TRUE(held.advance());
  EXPECT_LT((held.getOutput().joint_position_references - off).cwiseAbs().maxCoeff(), 1e-9);
}

// A CoM 0.1 m behind its reference: in the air the MPC plans to fly there
// (tilting the thrust, so pitching); on grounded nodes the feet hold the CoM's
// horizontal position and the plan leaves it, and the attitude, alone.
TEST(MultiRateMpc, GroundedNodesLeaveTheHorizontalCoMToTheFeet) {
  const auto jp = jets();
  MpcParameters p = parameters();
  p.grounded_below_alpha = 0.9;
  PointMassSim sim = hoverSim(jp);
  p.joints.posture = sim.joints;
  MultiRateMpc mpc;
  mpc.initialize(p);
  auto plan = [&](double alpha, double& com_dx, double& max_tilt) {
    MpcInput in = hoverInput(sim, sim.com + Eigen::Vector3d(0.1, 0.0, 0.0));
    in.reference[0].alpha = alpha;
    mpc.setInput(in);
    ASSERT_TRUE(mpc.advance()) << mpc.getOutput().message;
    com_dx = 0.0;
    max_tilt = 0.0;
    for (const auto& node : mpc.getOutput().predicted) {
      com_dx = std::max(com_dx, node.state[StateIndex::com_position] - sim.com.x());
      max_tilt = std::max({max_tilt, std::abs(node.state[StateIndex::rpy]), std::abs(node.state[StateIndex::rpy + 1])});
    }
  };
  double air_dx = 0.0, air_tilt = 0.0, ground_dx = 0.0, ground_tilt = 0.0;
  plan(1.0, air_dx, air_tilt);
  plan(0.5, ground_dx, ground_tilt);
  EXPECT_GT(air_dx, 0.01) << "in the air the plan flies towards the reference";
  EXPECT_GT(air_tilt, 0.005) << "by tilting the thrust";
  EXPECT_LT(ground_dx, 1e-3) << "on the ground the plan chased the CoM reference";
  EXPECT_LT(ground_tilt, 1e-3) << "on the ground the plan tilted the robot";
}

// Jet 0 delivers half its core thrust (efficiency 0.5, from the thrust
// estimator): the MPC must not plan more than half its thrust limit from it
// and must give the others its share. With the efficiency left at 1 the same
// measured thrust deficit is planned to be made up by jet 0 itself.
TEST(MultiRateMpc, AJetThatLostThrustGetsASmallerShare) {
  const auto jp = jets();
  const PointMassSim sim = hoverSim(jp);
  const double weight = sim.mass * sim.gravity;
  ASSERT_GT(weight / 4.0, 0.5 * jp.thrust_max + 10.0) << "the test needs jet 0's share beyond its reduced limit";
  auto plan = [&](double efficiency) {
    MultiRateMpc mpc;
    mpc.initialize(parameters());
    MpcInput in = hoverInput(sim, sim.com);
    in.thrust[0] *= 0.5;  // what jet 0 delivers now
    in.thrust_efficiency[0] = efficiency;
    mpc.setInput(in);
    EXPECT_TRUE(mpc.advance()) << mpc.getOutput().message;
    return mpc.getOutput();
  };
  const auto lost = plan(0.5);
  const auto& end = lost.predicted.back().state;
  EXPECT_LT(end[StateIndex::thrust + 0], 0.5 * jp.thrust_max + 1.0);
  EXPECT_GT(end.segment<4>(StateIndex::thrust).sum(), 0.95 * weight) << "the others take over";
  for (int j = 1; j < 4; ++j) EXPECT_GT(end[StateIndex::thrust + j], weight / 4.0 + 5.0) << "jet " << j;
  const auto naive = plan(1.0);
  EXPECT_GT(naive.predicted.back().state[StateIndex::thrust + 0], 0.5 * jp.thrust_max + 10.0)
      << "without the efficiency the MPC counts on jet 0's lost thrust";
}

TEST(MultiRateMpc, RefusesAnImplausibleThrustEfficiency) {
  MultiRateMpc mpc;
  mpc.initialize(parameters());
  MpcInput in = hoverInput(hoverSim(jets()), Eigen::Vector3d(0.0, 0.0, 1.6));
  for (double e : {0.0, jm::kThrustEfficiencyMin - 0.01, jm::kThrustEfficiencyMax + 0.01}) {
    in.thrust_efficiency[3] = e;
    try {
      mpc.setInput(in);
      FAIL() << "no exception for efficiency " << e;
    } catch (const std::invalid_argument& ex) {
      EXPECT_NE(std::string(ex.what()).find("thrust_efficiency[3]"), std::string::npos) << ex.what();
    }
  }
  // The ends of the plausible range are what the flight controller node clamps to.
  in.thrust_efficiency[3] = jm::kThrustEfficiencyMin;
  EXPECT_NO_THROW(mpc.setInput(in));
  in.thrust_efficiency[3] = jm::kThrustEfficiencyMax;
  EXPECT_NO_THROW(mpc.setInput(in));
}
