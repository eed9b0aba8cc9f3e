#include "ironflight/flight_controller_node/flight_controller_node.hpp"

#include <ironflight_msgs/msg/ControllerStatusPubSubTypes.h>
#include <ironflight_msgs/msg/FaultInjectionPubSubTypes.h>
#include <ironflight_msgs/msg/FlightReferencePubSubTypes.h>
#include <ironflight_msgs/msg/JetCommandPubSubTypes.h>
#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyStatusPubSubTypes.h>
#include <ironflight_msgs/msg/ThrustEstimatePubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <sensor_msgs/msg/ImuPubSubTypes.h>
#include <sensor_msgs/msg/JointStatePubSubTypes.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <limits>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "ironflight/flight_control/centroidal_state.hpp"
#include "ironflight/flight_control/cycle_timing.hpp"
#include "ironflight/flight_control/mission_sequencer.hpp"
#include "ironflight/flight_control/multi_rate_mpc.hpp"
#include "ironflight/flight_control/reference_generator.hpp"
#include "ironflight/framework/data_path.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/input_checks.hpp"
#include "ironflight/framework/msg_conversions.hpp"
#include "ironflight/jet_model/turbine_state.hpp"
#include "ironflight/jet_model/jet_model.hpp"
#include "ironflight/qp/qp_io.hpp"

namespace ironflight::flight_controller_node {

using namespace framework;
namespace msg = ironflight_msgs::msg;
namespace fc = ironflight::flight_control;

namespace {

std::uint8_t phaseMsg(fc::FlightPhase p) {
  namespace C = msg::FlightReference_Constants;
  switch (p) {
    case fc::FlightPhase::Takeoff: return C::PHASE_TAKEOFF;
    case fc::FlightPhase::Climb: return C::PHASE_CLIMB;
    case fc::FlightPhase::Square: return C::PHASE_SQUARE;
    case fc::FlightPhase::Hover: return C::PHASE_HOVER;
    case fc::FlightPhase::Descent: return C::PHASE_DESCENT;
    case fc::FlightPhase::Landing: return C::PHASE_LANDING;
    case fc::FlightPhase::Finished: return C::PHASE_LANDED;
  }
  return C::PHASE_GROUNDED;
}

std::uint8_t qpStatusMsg(qp::QpStatus s) {
  namespace C = msg::ControllerStatus_Constants;
  switch (s) {
    case qp::QpStatus::Solved: return C::QP_SOLVED;
    case qp::QpStatus::IterationLimit: return C::QP_MAX_ITERATIONS;
    case qp::QpStatus::PrimalInfeasible:
    case qp::QpStatus::DualInfeasible: return C::QP_INFEASIBLE;
    case qp::QpStatus::NumericalFailure: return C::QP_NUMERICAL_ERROR;
    default: return C::QP_NOT_RUN;
  }
}

Eigen::Quaterniond quaternionFromRpy(const Eigen::Vector3d& rpy) {
  return Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX());
}

fc::SupervisorAction supervisorAction(std::uint8_t action) {
  namespace A = msg::SafetyStatus_Constants;
  switch (action) {
    case A::ACTION_WARN: return fc::SupervisorAction::Warn;
    case A::ACTION_HOLD: return fc::SupervisorAction::Hold;
    case A::ACTION_LAND: return fc::SupervisorAction::Land;
    case A::ACTION_JETS_SHUTDOWN: return fc::SupervisorAction::JetsShutdown;
    default: return fc::SupervisorAction::None;
  }
}

class FlightControllerNode : public LifecycleNode {
 public:
  using LifecycleNode::LifecycleNode;

 protected:
  CallbackResult on_configure(LifecycleStateId) override {
    try {
      if (!declared_) declareParameters();
      configureFromParameters();
    } catch (const std::exception& e) {
      setError(std::string("flight controller: ") + e.what());
      IRONFLIGHT_ERROR(*this) << "configure failed: " << e.what();
      return CallbackResult::Failure;
    }
    if (!command_pub_) createPublishers();
    createInputs();
    return CallbackResult::Success;
  }

  CallbackResult on_activate(LifecycleStateId) override {
    std::lock_guard<std::mutex> lock(mutex_);
    try {
      mpc_.initialize(mpc_parameters_);  // fresh integrals and no stale plan
      // The mission starts at the first cycle with all inputs, no supervisor
      // decision latched, the first cycle plans from the measured joints.
      sequencer_.initialize(sequencer_parameters_, mpc_.horizonNodeTimes());
    } catch (const std::exception& e) {
      setError(std::string("flight controller: ") + e.what());
      return CallbackResult::Failure;
    }
    last_status_ = 255;
    cycles_ = 0;
    mirrored_roll_from_.reset();
    slow_cycle_from_.reset();
    timing_.initialize({mpc_parameters_.horizon.mpc_period, 1.0, 600});
    imu_stamps_.clear();
    return CallbackResult::Success;
  }

  CallbackResult on_deactivate(LifecycleStateId) override { return CallbackResult::Success; }

 private:
  void declareParameters() {
    auto& ps = parameters();
    mpc_file_ = ps.declare<std::string>("mpc_config", "components/flight_controller/lib/config/mpc.yaml",
                                        "MpcParameters YAML (docs/flight_controller.md)");
    model_file_ = ps.declare<std::string>("model", "models/ironflight-mk3/ironflight_mk3.urdf",
                                          "URDF of the robot (jet geometry, CoM, momenta)");
    jet_frames_ = ps.declare<std::vector<std::string>>(
        "jet_frames", jet_model::jetFrameNames(),
        "URDF frames of the 4 jets (thrust along -z), in ThrustEstimate/JetCommand order");
    input_timeout_ = ps.declare<double>("input_timeout", 0.05, "[s] estimates older than this: no command",
                                        ParameterRange{0.001, 10.0});
    sequencer_parameters_.wait_for_jets =
        ps.declare<bool>("wait_for_jets", true,
                         "start the mission reference (alpha ramp) only once /jets/telemetry reports "
                         "every turbine idle or running");
    log_period_ = ps.declare<double>("log_period", 0.0, "[s] print a one-line state summary this often; 0 = off",
                                     ParameterRange{0.0, 3600.0});
    qp_dump_dir_ = ps.declare<std::string>("qp_dump_dir", "",
                                           "folder where the QP of every failed cycle is written (qp_io format)");
    fc::ReferenceParameters d;
    auto& r = sequencer_parameters_.reference;
    r.takeoff_duration = ps.declare<double>("takeoff_duration", d.takeoff_duration, "[s] alpha ramp 0 -> 1");
    r.climb_height = ps.declare<double>("climb_height", d.climb_height, "[m]");
    r.climb_duration = ps.declare<double>("climb_duration", d.climb_duration, "[s]");
    r.square_side = ps.declare<double>("square_side", d.square_side, "[m]; 0 skips the square");
    r.square_leg_duration = ps.declare<double>("square_leg_duration", d.square_leg_duration, "[s] per side");
    r.hover_duration = ps.declare<double>("hover_duration", d.hover_duration, "[s]");
    r.descent_duration = ps.declare<double>("descent_duration", d.descent_duration, "[s]");
    r.landing_duration = ps.declare<double>("landing_duration", d.landing_duration, "[s] alpha ramp 1 -> 0");
    declared_ = true;
  }

  void configureFromParameters() {
    if (jet_frames_.size() != static_cast<size_t>(fc::kJetCount)) {
      throw std::invalid_argument("parameter 'jet_frames': expected " + std::to_string(fc::kJetCount) +
                                  " frame names, got " + std::to_string(jet_frames_.size()));
    }
    fc::validate(sequencer_parameters_.reference);
    mpc_parameters_ = fc::loadMpcParameters(resolveDataPath(mpc_file_));
    mpc_.initialize(mpc_parameters_);  // validates (names the field)
    sequencer_parameters_.mpc_period = mpc_parameters_.horizon.mpc_period;
    std::array<std::string, fc::kJetCount> frames;
    for (int i = 0; i < fc::kJetCount; ++i) frames[static_cast<size_t>(i)] = jet_frames_[static_cast<size_t>(i)];
    state_builder_.initialize(robot_model::loadRobotModel(resolveDataPath(model_file_)), frames);
    model_joint_names_ = state_builder_.kinematics().jointNames();
    if (!qp_dump_dir_.empty()) std::filesystem::create_directories(qp_dump_dir_);
  }

  // The publishers, once (kept across cleanup).
  void createPublishers() {
    const auto reliable = QosProfile{}.reliable().keepLast(10);
    joint_reference_pub_ = createPublisher<sensor_msgs::msg::JointStatePubSubType>("/joint_references", reliable);
    command_pub_ = createPublisher<msg::JetCommandPubSubType>("/jets/setpoint", reliable);
    reference_pub_ = createPublisher<msg::FlightReferencePubSubType>("/flight/reference", reliable);
    status_pub_ = createPublisher<msg::ControllerStatusPubSubType>("/controller/status", reliable);
  }
  // The subscriptions and the cycle's timer, on every configure: kept by the node, which releases them with the
  // configuration (timer_ is held for the cycle's due time only).
  void createInputs() {
    const auto reliable = QosProfile{}.reliable().keepLast(10);
    createSubscription<nav_msgs::msg::OdometryPubSubType>(
        "/estimation/base", reliable, [this](const nav_msgs::msg::Odometry& m) {
          const auto& p = m.pose().pose();
          const auto& v = m.twist().twist();
          for (double x : {p.position().x(), p.position().y(), p.position().z(), p.orientation().w(),
                           p.orientation().x(), p.orientation().y(), p.orientation().z(), v.linear().x(),
                           v.linear().y(), v.linear().z(), v.angular().x(), v.angular().y(), v.angular().z()})
            requireFinite(x, "base estimate");
          std::lock_guard<std::mutex> lock(mutex_);
          base_stamps_.check(toSeconds(m.header().stamp()), clock().nowSeconds());
          base_ = m;
        });
    // Only the stamps: the end-to-end latency runs from the IMU sample behind
    // the base estimate to the jet command (cycle_timing.hpp).
    createSubscription<sensor_msgs::msg::ImuPubSubType>(
        "/imu", QosProfile{}.reliable().keepLast(100), [this](const sensor_msgs::msg::Imu& m) {
          std::lock_guard<std::mutex> lock(mutex_);
          imu_stamps_gate_.check(toSeconds(m.header().stamp()), clock().nowSeconds());
          imu_stamps_.push_back(toSeconds(m.header().stamp()));
          while (imu_stamps_.size() > kImuStampHistory) imu_stamps_.pop_front();
        });
    createSubscription<msg::ThrustEstimatePubSubType>(
        "/estimation/thrust", reliable, [this](const msg::ThrustEstimate& m) {
          requireFinite(m.thrust().begin(), m.thrust().end(), "thrust");
          requireFinite(m.thrust_rate().begin(), m.thrust_rate().end(), "thrust_rate");
          std::lock_guard<std::mutex> lock(mutex_);
          thrust_stamps_.check(toSeconds(m.header().stamp()), clock().nowSeconds());
          thrust_ = m;
        });
    createSubscription<sensor_msgs::msg::JointStatePubSubType>(
        "/joint_states", QosProfile{}.reliable().keepLast(100), [this](const sensor_msgs::msg::JointState& m) {
          requireSizeAtMost(m.name().size(), kMaxJointStateEntries, "joint names");
          requireInput(m.position().size() <= m.name().size() && m.velocity().size() <= m.name().size(),
                       "more positions or velocities than joint names");
          requireFinite(m.position().begin(), m.position().end(), "joint position");
          requireFinite(m.velocity().begin(), m.velocity().end(), "joint velocity");
          std::lock_guard<std::mutex> lock(mutex_);
          joints_stamps_.check(toSeconds(m.header().stamp()), clock().nowSeconds());
          joints_ = m;
        });
    createSubscription<msg::JetCommandPubSubType>("/jets/command", reliable, [this](const msg::JetCommand& m) {
      requireFinite(m.throttle().begin(), m.throttle().end(), "throttle");
      std::lock_guard<std::mutex> lock(mutex_);
      applied_ = m;
    });
    createSubscription<msg::JetTelemetryPubSubType>("/jets/telemetry", reliable, [this](const msg::JetTelemetry& m) {
      for (auto st : m.state()) requireEnumAtMost(st, msg::JetTelemetry_Constants::STATE_FAULT, "turbine state");
      std::lock_guard<std::mutex> lock(mutex_);
      telemetry_ = m;
    });
    createSubscription<msg::SafetyStatusPubSubType>("/safety/status", reliable, [this](const msg::SafetyStatus& m) {
      requireEnumAtMost(m.action(), msg::SafetyStatus_Constants::ACTION_JETS_SHUTDOWN, "action");
      std::lock_guard<std::mutex> lock(mutex_);
      sequencer_.requestAction(supervisorAction(m.action()));  // latched until reactivation
    });
    // Fault injection for safety tests (docs/flight_controller_node.md): a
    // request whose target is this node. "mirrored_roll": from start_time on
    // the controller reads the base roll with the wrong sign, as a frame bug
    // would, and so drives the roll away instead of back. "slow_cycle": from
    // start_time on every cycle takes `magnitude` seconds of wall time more,
    // as an overloaded computer would (deadline misses in wall-clock mode).
    createSubscription<msg::FaultInjectionPubSubType>("/faults/inject", reliable, [this](const msg::FaultInjection& m) {
      if (m.target() != fullyQualifiedName()) return;
      std::lock_guard<std::mutex> lock(mutex_);
      if (m.kind() == "mirrored_roll") {
        mirrored_roll_from_ = toSeconds(m.start_time());
        IRONFLIGHT_WARN(*this) << "/faults/inject: mirrored_roll from t = " << *mirrored_roll_from_ << " s";
      } else if (m.kind() == "slow_cycle" && std::isfinite(m.magnitude()) && m.magnitude() > 0.0 &&
                 m.magnitude() <= 1.0) {
        slow_cycle_from_ = toSeconds(m.start_time());
        slow_cycle_seconds_ = m.magnitude();
        IRONFLIGHT_WARN(*this) << "/faults/inject: slow_cycle (+" << slow_cycle_seconds_
                               << " s of wall time per cycle) from t = " << *slow_cycle_from_ << " s";
      } else {
        IRONFLIGHT_WARN(*this) << "/faults/inject: refused: kind '" << m.kind() << "' magnitude " << m.magnitude()
                               << " (known: mirrored_roll; slow_cycle with magnitude in (0, 1] s)" << std::endl;
      }
    });
    const auto period =
        std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(mpc_parameters_.horizon.mpc_period * 1e9)));
    timer_ = createTimer(
        period, [this] { cycle(); }, TimerPhase::AlignedToPeriod);
  }

  bool jetsLit() const {
    if (!telemetry_) return false;
    for (auto st : telemetry_->state()) {
      if (!jet_model::isLit(jet_model::turbineStateFromTelemetry(st))) return false;
    }
    return true;
  }

  // Why the inputs cannot make an MPC input now ("" when they can). Fills the
  // measured state; time, reference and the joints the MPC plans from are the
  // sequencer's.
  std::string buildInput(double now, fc::MpcInput& in) {
    if (!base_) return "no base estimate on /estimation/base";
    if (!thrust_) return "no thrust estimate on /estimation/thrust";
    if (!joints_) return "no /joint_states";
    const double base_age = now - toSeconds(base_->header().stamp());
    const double thrust_age = now - toSeconds(thrust_->header().stamp());
    const double joints_age = now - toSeconds(joints_->header().stamp());
    std::ostringstream why;
    if (base_age > input_timeout_) why << "base estimate " << base_age << " s old; ";
    if (thrust_age > input_timeout_) why << "thrust estimate " << thrust_age << " s old; ";
    if (joints_age > input_timeout_) why << "joint states " << joints_age << " s old; ";
    if (!why.str().empty()) return why.str();

    robot_model::KinematicState ks;
    const auto& pose = base_->pose().pose();
    const Eigen::Quaterniond q_estimate = toEigen(pose.orientation()).normalized();
    Eigen::Quaterniond q = q_estimate;
    // nav_msgs convention: the twist is in child_frame_id (the base frame).
    Eigen::Vector3d angular_in_base = toEigen(base_->twist().twist().angular());
    if (mirrored_roll_from_ && now >= *mirrored_roll_from_) {
      // Injected fault: R = Rz Ry Rx(roll) read as Rz Ry Rx(-roll).
      const Eigen::Matrix3d R = q_estimate.toRotationMatrix();
      const double roll = std::atan2(R(2, 1), R(2, 2));
      q = (q_estimate * Eigen::AngleAxisd(-2.0 * roll, Eigen::Vector3d::UnitX())).normalized();
      angular_in_base.x() = -angular_in_base.x();
    }
    ks.base_pose.linear() = q.toRotationMatrix();
    ks.base_pose.translation() = toEigen(pose.position());
    ks.base_linear_velocity = q_estimate * toEigen(base_->twist().twist().linear());
    ks.base_angular_velocity = q * angular_in_base;
    const auto nj = static_cast<Eigen::Index>(model_joint_names_.size());
    ks.joint_positions = Eigen::VectorXd::Zero(nj);
    ks.joint_velocities = Eigen::VectorXd::Zero(nj);
    const auto& names = joints_->name();
    std::vector<bool> seen(static_cast<size_t>(nj), false);
    for (size_t k = 0; k < names.size(); ++k) {
      for (Eigen::Index j = 0; j < nj; ++j) {
        if (model_joint_names_[static_cast<size_t>(j)] != names[k]) continue;
        if (k < joints_->position().size()) ks.joint_positions[j] = joints_->position()[k];
        if (k < joints_->velocity().size()) ks.joint_velocities[j] = joints_->velocity()[k];
        seen[static_cast<size_t>(j)] = true;
      }
    }
    for (int a = 0; a < fc::kNumJoints; ++a) {
      if (!seen[static_cast<size_t>(state_builder_.armJointIndices()[static_cast<size_t>(a)])])
        return std::string("arm joint '") + fc::kArmJointNames[static_cast<size_t>(a)] + "' missing from /joint_states";
    }
    state_builder_.compute(ks, in);
    for (int i = 0; i < fc::kJetCount; ++i) {
      in.thrust[i] = thrust_->thrust()[static_cast<size_t>(i)];
      in.thrust_rate[i] = thrust_->thrust_rate()[static_cast<size_t>(i)];
      // A jet that lost thrust (shaft at speed) gets a smaller share; an
      // estimate outside the plausible range is not trusted.
      const double e = thrust_->efficiency()[static_cast<size_t>(i)];
      in.thrust_efficiency[i] = std::isfinite(e) && e > 0.0
                                    ? std::clamp(e, jet_model::kThrustEfficiencyMin, jet_model::kThrustEfficiencyMax)
                                    : 1.0;
      in.throttles[i] = applied_ ? applied_->throttle()[static_cast<size_t>(i)] : 0.0;
    }
    return "";
  }

  void cycle() {
    if (currentState().id != LifecycleStateId::Active) return;
    std::lock_guard<std::mutex> lock(mutex_);
    const double now = clock().nowSeconds();
    const auto stamp = toTimeMsg(clock().nowNs());
    const double due = static_cast<double>(timer_->dueNs()) * 1e-9;
    cycle_start_wall_ = std::chrono::steady_clock::now();
    cycle_start_ = now;
    fc::MissionSequencerInput next;
    next.time = now;
    std::string waiting;
    try {
      waiting = buildInput(now, next.mpc_input);
    } catch (const std::exception& e) {
      waiting = std::string("bad input: ") + e.what();
    }
    next.estimates_ready = waiting.empty();
    next.jets_lit = jetsLit();
    sequencer_.setInput(next);
    sequencer_.advance();
    const fc::MissionSequencerOutput& decision = sequencer_.getOutput();
    const fc::ReferenceGenerator& reference = sequencer_.reference();
    msg::ControllerStatus status;
    status.header().stamp(stamp);
    if (decision.mode == fc::CycleMode::Stopped) {
      if (decision.stopped_now) {
        IRONFLIGHT_INFO(*this) << "t=" << now << " safety supervisor JETS_SHUTDOWN: mission stopped, no commands sent";
      }
      status.status(msg::ControllerStatus_Constants::STATUS_WAITING);
      status.qp_status(msg::ControllerStatus_Constants::QP_NOT_RUN);
      status.message("jets shut down by the safety supervisor: mission stopped (reactivate after the operator reset)");
      status.phase(msg::FlightReference_Constants::PHASE_GROUNDED);
      if (reference.started()) {
        status.phase(publishReference(decision.stop_time, stamp));  // the reference of the instant it stopped
        status.alpha(reference.evaluate(decision.stop_time).alpha);
      }
      publishStatus(status, due);
      return;
    }
    if (decision.mode == fc::CycleMode::WaitingForEstimates) {
      status.status(msg::ControllerStatus_Constants::STATUS_WAITING);
      status.qp_status(msg::ControllerStatus_Constants::QP_NOT_RUN);
      status.message(waiting);
      status.phase(reference.started() ? phaseMsg(reference.phase(now))
                                       : msg::FlightReference_Constants::PHASE_GROUNDED);
      publishStatus(status, due);
      return;
    }
    if (decision.mode == fc::CycleMode::WaitingForJets) {
      status.status(msg::ControllerStatus_Constants::STATUS_WAITING);
      status.qp_status(msg::ControllerStatus_Constants::QP_NOT_RUN);
      status.phase(msg::FlightReference_Constants::PHASE_SPOOL_UP);
      status.message("waiting for every turbine to reach idle (/jets/telemetry)");
      publishStatus(status, due);
      return;
    }
    const fc::MpcInput& in = decision.mpc_input;
    if (decision.started_now) {
      IRONFLIGHT_INFO(*this) << "t=" << now << " mission reference started at CoM (" << in.com_position.transpose()
                             << "), alpha ramp of " << sequencer_parameters_.reference.takeoff_duration << " s";
    }
    if (decision.held_now) {
      IRONFLIGHT_INFO(*this)
          << "t=" << now << " safety supervisor HOLD: the mission reference stops here (a LAND still descends from it)";
    }
    if (decision.landing_now) {
      IRONFLIGHT_INFO(*this)
          << "t=" << now
          << " safety supervisor LAND: controlled descent from the current reference, then the landing ramp";
    }
    bool ok = false;
    try {
      mpc_.setInput(in);
      ok = mpc_.advance();
    } catch (const std::exception& e) {
      status.status(msg::ControllerStatus_Constants::STATUS_WAITING);
      status.message(std::string("bad MPC input: ") + e.what());
      publishStatus(status, due);
      return;
    }
    ++cycles_;
    if (slow_cycle_from_ && now >= *slow_cycle_from_)
      std::this_thread::sleep_for(std::chrono::duration<double>(slow_cycle_seconds_));
    const fc::MpcOutput& out = mpc_.getOutput();
    if (!ok && !qp_dump_dir_.empty() && out.qp_status != qp::QpStatus::Solved) {
      std::ostringstream f;
      f << qp_dump_dir_ << "/qp_t" << std::fixed << std::setprecision(3) << now << ".qp";
      try {
        qp::writeQp(f.str(), mpc_.qpProblem());
      } catch (const std::exception& e) {
        IRONFLIGHT_ERROR(*this) << "cannot write " << f.str() << ": " << e.what();
      }
    }

    const fc::MissionCommands commands = sequencer_.commandsFor(out);
    if (commands.joint_references) {
      sensor_msgs::msg::JointState refs;
      refs.header().stamp(stamp);
      for (int j = 0; j < fc::kNumJoints; ++j) {
        refs.name().push_back(fc::kArmJointNames[static_cast<size_t>(j)]);
        refs.position().push_back(out.joint_position_references[j]);
      }
      joint_reference_pub_->publish(refs);
    }
    if (commands.throttle_setpoints) {
      msg::JetCommand sp;
      sp.header().stamp(stamp);
      for (int i = 0; i < fc::kJetCount; ++i) sp.throttle()[static_cast<size_t>(i)] = out.throttle_setpoints[i];
      command_pub_->publish(sp);
      const double imu_stamp = imuStampBehind(toSeconds(base_->header().stamp()));
      command_latency_ = std::isfinite(imu_stamp) ? cycleClockNow() - imu_stamp : kNoLatency;
      timing_.recordLatency(command_latency_);
    }

    const fc::ReferencePoint r = reference.evaluate(now);
    const fc::FlightPhase phase = reference.phase(now);
    publishReference(now, stamp);

    namespace C = msg::ControllerStatus_Constants;
    status.phase(phaseMsg(phase));
    status.alpha(r.alpha);
    status.qp_status(qpStatusMsg(out.qp_status));
    status.qp_iterations(static_cast<std::uint32_t>(out.qp_iterations));
    status.solve_time(out.cycle_time_s);
    status.fallback_active(out.fallback_active);
    status.com_position_error(toVector3Msg(r.com_position - in.com_position));
    status.com_velocity_error(toVector3Msg(r.com_velocity - in.linear_momentum / in.geometry.mass));
    const Eigen::Quaterniond q_meas = quaternionFromRpy(in.rpy), q_ref = quaternionFromRpy(r.rpy);
    status.orientation_error(q_meas.angularDistance(q_ref));
    status.status(out.status == fc::MpcStatus::Ok         ? C::STATUS_OK
                  : out.status == fc::MpcStatus::Fallback ? C::STATUS_FALLBACK
                                                          : C::STATUS_FAILED);
    status.message(out.status == fc::MpcStatus::Ok ? "" : out.message);
    publishStatus(status, due);
    if (log_period_ > 0.0 && now >= next_log_) {
      next_log_ = now + log_period_;
      std::ostringstream l;
      l << std::fixed << std::setprecision(3) << "t=" << now << " " << fc::toString(phase) << " alpha=" << r.alpha
        << " com=(" << in.com_position.transpose() << ") ref=(" << r.com_position.transpose() << ") rpy=("
        << in.rpy.transpose() << ") L=(" << in.angular_momentum.transpose() << ") T=(" << in.thrust.transpose()
        << ") u=(" << out.throttle_setpoints.transpose() << ") q=(" << out.joint_position_references.transpose()
        << ") qp=" << qp::toString(out.qp_status) << "/" << out.qp_iterations;
      IRONFLIGHT_INFO(*this) << l.str();
    }
    if (phase != last_phase_) {
      IRONFLIGHT_INFO(*this) << "t=" << now << " phase " << fc::toString(phase);
      last_phase_ = phase;
    }
  }

  // Publishes the mission reference of `now` on /flight/reference; returns its phase.
  std::uint8_t publishReference(double now, const builtin_interfaces::msg::Time& stamp) {
    const fc::ReferencePoint r = sequencer_.reference().evaluate(now);
    msg::FlightReference ref;
    ref.header().stamp(stamp);
    ref.header().frame_id("world");
    ref.com_position(toPointMsg(r.com_position));
    ref.com_velocity(toVector3Msg(r.com_velocity));
    ref.base_orientation(toQuaternionMsg(quaternionFromRpy(r.rpy)));
    ref.alpha(r.alpha);
    ref.phase(phaseMsg(sequencer_.reference().phase(now)));
    reference_pub_->publish(ref);
    return ref.phase();
  }

  // The newest IMU stamp not younger than `estimate_stamp` (NaN: none heard).
  double imuStampBehind(double estimate_stamp) const {
    for (auto it = imu_stamps_.rbegin(); it != imu_stamps_.rend(); ++it)
      if (*it <= estimate_stamp) return *it;
    return kNoLatency;
  }

  // The time now, within the cycle. In lockstep simulated time waits for the
  // node: the node clock is the answer. Otherwise time runs on while the cycle
  // works, but a /clock-driven node clock only moves between callbacks (the
  // /clock subscription shares the executor), so the wall time the cycle took counts.
  double cycleClockNow() const {
    const double clock_now = clock().nowSeconds();
    if (lockstep()) return clock_now;
    const double wall_elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - cycle_start_wall_).count();
    return std::max(clock_now, cycle_start_ + wall_elapsed);
  }

  // Fills the timing fields (the cycle ends here), logs a status change and publishes.
  void publishStatus(msg::ControllerStatus& status, double due) {
    timing_.recordCycle(due, cycleClockNow());
    const fc::CycleTimingOutput& t = timing_.getOutput();
    status.deadline_misses(static_cast<std::uint32_t>(std::min<std::uint64_t>(t.deadline_misses, UINT32_MAX)));
    status.deadline_miss_ratio(t.miss_ratio);
    status.cycle_lateness(t.last_lateness);
    status.command_latency(command_latency_);
    status.command_latency_median(t.latency_samples ? t.latency_median : kNoLatency);
    status.command_latency_p99(t.latency_samples ? t.latency_p99 : kNoLatency);
    command_latency_ = kNoLatency;
    report(status);
    status_pub_->publish(status);
  }

  // Logs status changes (not every cycle).
  void report(const msg::ControllerStatus& s) {
    if (s.status() == last_status_) return;
    last_status_ = s.status();
    static const char* names[] = {"OK", "FALLBACK", "FAILED", "WAITING"};
    IRONFLIGHT_INFO(*this) << "t=" << clock().nowSeconds() << " status " << (s.status() < 4 ? names[s.status()] : "?")
                           << (s.message().empty() ? "" : ": ") << s.message();
  }

  bool declared_ = false;
  std::string mpc_file_, model_file_, qp_dump_dir_;
  std::vector<std::string> jet_frames_;
  double input_timeout_ = 0.05;
  std::optional<double> mirrored_roll_from_;  // injected fault (/faults/inject): [s] simulated start
  std::optional<double> slow_cycle_from_;     // injected fault: [s] simulated start
  double slow_cycle_seconds_ = 0.0;           // [s] of wall time added to each cycle
  double log_period_ = 0.0, next_log_ = 0.0;
  fc::MpcParameters mpc_parameters_;
  fc::MissionSequencerParameters sequencer_parameters_;  // mission reference, wait_for_jets, mpc_period
  fc::MultiRateMpc mpc_;
  fc::MissionSequencer sequencer_;  // mission reference, the supervisor's decisions latched, the joint anchor
  fc::CentroidalStateBuilder state_builder_;
  fc::CycleTiming timing_;
  static constexpr double kNoLatency = std::numeric_limits<double>::quiet_NaN();
  static constexpr std::size_t kImuStampHistory = 64;  // 160 ms at 400 Hz: longer than input_timeout allows
  std::deque<double> imu_stamps_;
  StampGate base_stamps_, thrust_stamps_, joints_stamps_, imu_stamps_gate_;  // out-of-order and far-future stamps
  static constexpr std::size_t kMaxJointStateEntries = 256;                  // a humanoid's joints, with room
  double command_latency_ = kNoLatency;                                      // [s] of this cycle's jet command
  std::chrono::steady_clock::time_point cycle_start_wall_{};                 // this cycle's start, wall time
  double cycle_start_ = 0.0;                                                 // [s] node clock
  std::vector<std::string> model_joint_names_;

  std::mutex mutex_;
  std::optional<nav_msgs::msg::Odometry> base_;
  std::optional<msg::ThrustEstimate> thrust_;
  std::optional<sensor_msgs::msg::JointState> joints_;
  std::optional<msg::JetCommand> applied_;
  std::optional<msg::JetTelemetry> telemetry_;
  std::uint8_t last_status_ = 255;
  fc::FlightPhase last_phase_ = fc::FlightPhase::Finished;
  long cycles_ = 0;

  std::shared_ptr<Publisher<sensor_msgs::msg::JointStatePubSubType>> joint_reference_pub_;
  std::shared_ptr<Publisher<msg::JetCommandPubSubType>> command_pub_;
  std::shared_ptr<Publisher<msg::FlightReferencePubSubType>> reference_pub_;
  std::shared_ptr<Publisher<msg::ControllerStatusPubSubType>> status_pub_;
  std::shared_ptr<Timer> timer_;
};

}  // namespace

void registerComponents() {
  ComponentRegistry::instance().add<FlightControllerNode>(
      "ironflight/FlightController",
      "200 Hz multi-rate LPV MPC: /joint_references every cycle, /jets/setpoint at 10 Hz, alpha take-off");
}

}  // namespace ironflight::flight_controller_node
