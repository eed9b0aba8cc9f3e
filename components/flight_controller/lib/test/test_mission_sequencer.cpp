#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "ironflight/flight_control/mission_sequencer.hpp"

using namespace ironflight::flight_control;

namespace {

const std::vector<double> kNodeTimes = {0.0, 0.01, 0.02, 0.05, 0.1};

MissionSequencerParameters parameters(bool wait_for_jets = true) {
  MissionSequencerParameters p;
  p.reference.takeoff_duration = 2.0;
  p.reference.climb_duration = 2.0;
  p.reference.square_side = 0.0;
  p.reference.hover_duration = 2.0;
  p.reference.descent_duration = 2.0;
  p.reference.landing_duration = 2.0;
  p.wait_for_jets = wait_for_jets;
  p.mpc_period = 0.005;
  return p;
}

MissionSequencerInput input(double time, bool estimates_ready = true, bool jets_lit = true) {
  MissionSequencerInput in;
  in.time = time;
  in.estimates_ready = estimates_ready;
  in.jets_lit = jets_lit;
  in.mpc_input.com_position = Eigen::Vector3d(0.1, -0.2, 0.6);
  in.mpc_input.rpy = Eigen::Vector3d(0.0, 0.0, 0.3);
  in.mpc_input.joint_positions = JointVector::Constant(0.25);  // measured
  return in;
}

const MissionSequencerOutput& step(MissionSequencer& s, const MissionSequencerInput& in) {
  s.setInput(in);
  s.advance();
  return s.getOutput();
}

MpcOutput mpcOutput(MpcStatus status, double joints, double throttle_setpoint_time) {
  MpcOutput out;
  out.status = status;
  out.joint_position_references = JointVector::Constant(joints);
  out.throttle_setpoint_time = throttle_setpoint_time;
  return out;
}

}  // namespace

TEST(MissionSequencer, BadParametersThrowNamingTheField) {
  MissionSequencer s;
  auto p = parameters();
  p.mpc_period = 0.0;
  try {
    s.initialize(p, kNodeTimes);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mpc_period"), std::string::npos) << e.what();
  }
  p = parameters();
  p.reference.takeoff_duration = -1.0;
  EXPECT_THROW(s.initialize(p, kNodeTimes), std::invalid_argument);
}

TEST(MissionSequencer, WithoutEstimatesTheMpcDoesNotRunAndTheMissionDoesNotStart) {
  MissionSequencer s;
  s.initialize(parameters(), kNodeTimes);
  EXPECT_EQ(step(s, input(1.0, false, true)).mode, CycleMode::WaitingForEstimates);
  EXPECT_FALSE(s.reference().started());
  // Once started, losing the estimates stops the MPC but not the mission clock.
  EXPECT_EQ(step(s, input(1.005)).mode, CycleMode::RunMpc);
  const auto& out = step(s, input(1.01, false, true));
  EXPECT_EQ(out.mode, CycleMode::WaitingForEstimates);
  EXPECT_TRUE(s.reference().started());
  EXPECT_FALSE(out.started_now);
}

TEST(MissionSequencer, TheTakeoffWaitsForEveryTurbineLitAndStartsAtTheMeasuredCom) {
  MissionSequencer s;
  s.initialize(parameters(true), kNodeTimes);
  EXPECT_EQ(step(s, input(1.0, true, false)).mode, CycleMode::WaitingForJets);
  EXPECT_EQ(step(s, input(1.005, true, false)).mode, CycleMode::WaitingForJets);
  EXPECT_FALSE(s.reference().started());

  const auto& started = step(s, input(1.01, true, true));
  EXPECT_EQ(started.mode, CycleMode::RunMpc);
  EXPECT_TRUE(started.started_now);
  EXPECT_EQ(s.reference().phase(1.01), FlightPhase::Takeoff);
  EXPECT_EQ(s.reference().phaseStart(FlightPhase::Takeoff), 1.01);
  const ReferencePoint r0 = s.reference().evaluate(1.01);
  EXPECT_EQ(r0.com_position, Eigen::Vector3d(0.1, -0.2, 0.6));
  EXPECT_EQ(r0.rpy, Eigen::Vector3d(0.0, 0.0, 0.3));
  EXPECT_EQ(r0.alpha, 0.0);

  // A turbine flaming out later does not stop a started mission.
  const auto& later = step(s, input(1.015, true, false));
  EXPECT_EQ(later.mode, CycleMode::RunMpc);
  EXPECT_FALSE(later.started_now);
}

TEST(MissionSequencer, WithoutWaitForJetsTheTakeoffStartsWithTheFirstEstimates) {
  MissionSequencer s;
  s.initialize(parameters(false), kNodeTimes);
  const auto& out = step(s, input(2.0, true, false));
  EXPECT_EQ(out.mode, CycleMode::RunMpc);
  EXPECT_TRUE(out.started_now);
  EXPECT_TRUE(s.reference().started());
}

TEST(MissionSequencer, TheMpcInputCarriesTheTimeAndTheReferenceAtTheHorizonNodes) {
  MissionSequencer s;
  s.initialize(parameters(), kNodeTimes);
  step(s, input(1.0));
  const auto& out = step(s, input(2.5));
  ASSERT_EQ(out.mode, CycleMode::RunMpc);
  EXPECT_EQ(out.mpc_input.time, 2.5);
  const auto expected = s.reference().sample(2.5, kNodeTimes);
  ASSERT_EQ(out.mpc_input.reference.size(), kNodeTimes.size());
  for (size_t k = 0; k < kNodeTimes.size(); ++k) {
    EXPECT_EQ(out.mpc_input.reference[k].com_position, expected[k].com_position) << k;
    EXPECT_EQ(out.mpc_input.reference[k].alpha, expected[k].alpha) << k;
  }
  // The measured state passes through unchanged.
  EXPECT_EQ(out.mpc_input.com_position, Eigen::Vector3d(0.1, -0.2, 0.6));
}

TEST(MissionSequencer, TheMpcPlansFromTheJointsLastCommandedNotTheMeasuredOnes) {
  MissionSequencer s;
  s.initialize(parameters(), kNodeTimes);
  // Until a command went out: the measured joints.
  EXPECT_EQ(step(s, input(1.0)).mpc_input.joint_positions, JointVector::Constant(0.25));
  const MissionCommands sent = s.commandsFor(mpcOutput(MpcStatus::Ok, 0.5, 1.1));
  EXPECT_TRUE(sent.joint_references);
  EXPECT_EQ(step(s, input(1.005)).mpc_input.joint_positions, JointVector::Constant(0.5));

  // A fallback still commands its (held) plan: that becomes the anchor.
  EXPECT_TRUE(s.commandsFor(mpcOutput(MpcStatus::Fallback, 0.6, 1.1)).joint_references);
  EXPECT_EQ(step(s, input(1.01)).mpc_input.joint_positions, JointVector::Constant(0.6));

  // A failed MPC commands nothing: the anchor stays the last command.
  const MissionCommands failed = s.commandsFor(mpcOutput(MpcStatus::Failed, 0.9, 1.1));
  EXPECT_FALSE(failed.joint_references);
  EXPECT_FALSE(failed.throttle_setpoints);
  EXPECT_EQ(step(s, input(1.015)).mpc_input.joint_positions, JointVector::Constant(0.6));

  // Reinitialised (reactivation): the measured joints again.
  s.initialize(parameters(), kNodeTimes);
  EXPECT_EQ(step(s, input(3.0)).mpc_input.joint_positions, JointVector::Constant(0.25));
}

TEST(MissionSequencer, ThrottleSetpointsGoOutOnTheLastCycleBeforeTheirBoundary) {
  MissionSequencer s;
  s.initialize(parameters(), kNodeTimes);
  step(s, input(1.09));
  EXPECT_FALSE(s.commandsFor(mpcOutput(MpcStatus::Ok, 0.0, 1.1)).throttle_setpoints);  // two periods before
  step(s, input(1.095));
  const MissionCommands last = s.commandsFor(mpcOutput(MpcStatus::Ok, 0.0, 1.1));
  EXPECT_TRUE(last.throttle_setpoints);
  EXPECT_TRUE(last.joint_references);
  step(s, input(1.1));
  EXPECT_TRUE(s.commandsFor(mpcOutput(MpcStatus::Fallback, 0.0, 1.2)).joint_references);
}

TEST(MissionSequencer, NoCommandsGoOutOfACycleThatDidNotRunTheMpc) {
  MissionSequencer s;
  s.initialize(parameters(), kNodeTimes);
  step(s, input(1.0, true, false));  // waiting for the jets
  const MissionCommands c = s.commandsFor(mpcOutput(MpcStatus::Ok, 0.5, 1.0));
  EXPECT_FALSE(c.joint_references);
  EXPECT_FALSE(c.throttle_setpoints);
  EXPECT_EQ(step(s, input(1.005)).mpc_input.joint_positions, JointVector::Constant(0.25));
}

TEST(MissionSequencer, HoldLatchesAndStopsTheMissionReferenceOnce) {
  MissionSequencer s;
  s.initialize(parameters(false), kNodeTimes);
  step(s, input(0.0));
  step(s, input(3.0));  // climbing
  s.requestAction(SupervisorAction::Hold);
  EXPECT_TRUE(s.holdRequested());
  const auto& held = step(s, input(3.005));
  EXPECT_EQ(held.mode, CycleMode::RunMpc);
  EXPECT_TRUE(held.held_now);
  EXPECT_TRUE(s.reference().held());
  // The supervisor's later NONE does not release it, nor is the hold applied again.
  s.requestAction(SupervisorAction::None);
  s.requestAction(SupervisorAction::Warn);
  const auto& later = step(s, input(4.0));
  EXPECT_FALSE(later.held_now);
  EXPECT_TRUE(s.holdRequested());
  EXPECT_EQ(s.reference().evaluate(4.0).com_position, s.reference().evaluate(3.005).com_position);
  EXPECT_EQ(later.mpc_input.reference.front().com_position, s.reference().evaluate(3.005).com_position);
}

TEST(MissionSequencer, AnActionBeforeTheTakeoffTakesEffectWhenTheMissionStarts) {
  MissionSequencer s;
  s.initialize(parameters(true), kNodeTimes);
  s.requestAction(SupervisorAction::Hold);
  const auto& waiting = step(s, input(1.0, true, false));
  EXPECT_EQ(waiting.mode, CycleMode::WaitingForJets);
  EXPECT_FALSE(waiting.held_now);
  const auto& started = step(s, input(1.005, true, true));
  EXPECT_TRUE(started.started_now);
  EXPECT_TRUE(started.held_now);
}

TEST(MissionSequencer, LandLatchesAndStartsTheDescentOnce) {
  MissionSequencer s;
  s.initialize(parameters(false), kNodeTimes);
  step(s, input(0.0));
  s.requestAction(SupervisorAction::Land);
  const auto& landing = step(s, input(3.0));  // in the climb
  EXPECT_TRUE(landing.landing_now);
  EXPECT_TRUE(s.landRequested());
  EXPECT_TRUE(s.reference().landingRequested());
  EXPECT_EQ(s.reference().phase(3.0), FlightPhase::Descent);
  EXPECT_FALSE(step(s, input(3.005)).landing_now);
  // A HOLD after the LAND latches as well (the descent runs on: ReferenceGenerator); the landing request stays.
  s.requestAction(SupervisorAction::Hold);
  EXPECT_TRUE(step(s, input(3.5)).held_now);
  EXPECT_TRUE(s.landRequested());
}

TEST(MissionSequencer, JetsShutdownStopsTheMissionForGoodAtTheFirstCycleAfterIt) {
  MissionSequencer s;
  s.initialize(parameters(false), kNodeTimes);
  step(s, input(0.0));
  step(s, input(1.0));
  s.requestAction(SupervisorAction::JetsShutdown);
  const auto& stopped = step(s, input(1.005));
  EXPECT_EQ(stopped.mode, CycleMode::Stopped);
  EXPECT_TRUE(stopped.stopped_now);
  EXPECT_EQ(stopped.stop_time, 1.005);
  EXPECT_FALSE(s.commandsFor(mpcOutput(MpcStatus::Ok, 0.5, 1.1)).joint_references);
  // It outranks missing estimates and every later decision; the stop time stays.
  s.requestAction(SupervisorAction::Land);
  const auto& later = step(s, input(2.0, false, false));
  EXPECT_EQ(later.mode, CycleMode::Stopped);
  EXPECT_FALSE(later.stopped_now);
  EXPECT_EQ(later.stop_time, 1.005);
  EXPECT_FALSE(s.reference().landingRequested());
  // Reinitialised (the operator's reset and reactivation): released.
  s.initialize(parameters(false), kNodeTimes);
  EXPECT_FALSE(s.jetsShutDown());
  const auto& again = step(s, input(5.0));
  EXPECT_EQ(again.mode, CycleMode::RunMpc);
  EXPECT_LT(again.stop_time, 0.0);
}

TEST(MissionSequencer, JetsShutdownBeforeTheTakeoffNeverStartsTheMission) {
  MissionSequencer s;
  s.initialize(parameters(false), kNodeTimes);
  s.requestAction(SupervisorAction::JetsShutdown);
  const auto& out = step(s, input(1.0));
  EXPECT_EQ(out.mode, CycleMode::Stopped);
  EXPECT_FALSE(s.reference().started());
}
