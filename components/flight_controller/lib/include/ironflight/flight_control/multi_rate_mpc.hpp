// Linear-parameter-varying, multi-rate model predictive controller for the
// jet-powered humanoid (after Gorbani et al. 2025, "multi-rate MPC iRonCub";
// see docs/flight_controller.md for the formulation).
//
// Usage (ami-iit BLF style), at 200 Hz:
//   MultiRateMpc mpc;  mpc.initialize(parameters);
//   every cycle:  mpc.setInput(input);  mpc.advance();  out = mpc.getOutput();
//
// Inputs (MpcInput), all in the world-aligned frame with origin at the CoM:
//   time                     [s], monotonic
//   com_position             c [m]
//   linear_momentum          p = m ċ [kg m/s]
//   rpy                      base roll, pitch, yaw [rad], R = Rz(yaw) Ry(pitch) Rx(roll)
//   angular_momentum         L about the CoM [kg m²/s]
//   thrust, thrust_rate      per jet, from the thrust estimator [N], [N/s]
//   thrust_efficiency        per jet, delivered / core thrust from the thrust
//                            estimator (1 healthy): scales the jet model and
//                            the thrust limits, so a jet that lost thrust gets
//                            a smaller share of the wrench
//   geometry                 jet positions r_i − c and axes a_i (unit), their
//                            Jacobians w.r.t. the 8 arm joints, centroidal
//                            inertia (world axes), total mass
//   joint_positions          current arm joints [rad] (order kArmJointNames)
//   throttles                throttles being applied now by jet control [%]
//   reference                1 point (held over the horizon) or one per
//                            horizon node (horizonNodeTimes(), from input.time)
// Outputs (MpcOutput):
//   joint_position_references  current joints + first planned increment
//   throttle_setpoints         throttle for the next 10 Hz segment, starting
//                              at throttle_setpoint_time (jet control applies it then)
//   predicted / throttle_plan  the plan; qp status, iterations, times;
//   status Ok | Fallback (QP failed, holding the last good plan, shifted in
//   time) | Failed (no plan, or fallback held longer than
//   fallback_max_duration: the supervisor must act); message says why.
#pragma once

#include "ironflight/flight_control/mpc_parameters.hpp"
#include "ironflight/flight_control/reference_generator.hpp"
#include "ironflight/qp/qp_solver.hpp"

#include <Eigen/Dense>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace ironflight::flight_control {

// Geometry of the jets relative to the CoM, computed by the caller from the
// robot model at the current configuration (world-aligned axes).
struct JetGeometry {
  Eigen::Matrix<double, 3, 4> positions_rel_com = Eigen::Matrix<double, 3, 4>::Zero();  // r_i − c [m]
  Eigen::Matrix<double, 3, 4> axes = Eigen::Matrix<double, 3, 4>::Zero();               // a_i, thrust T_i a_i
  Eigen::Matrix<double, 3, 8> d_position_d_joint[4];                                    // ∂(r_i − c)/∂q [m/rad]
  Eigen::Matrix<double, 3, 8> d_axis_d_joint[4];                                        // ∂a_i/∂q [1/rad]
  Eigen::Matrix3d centroidal_inertia = Eigen::Matrix3d::Identity();                     // [kg m²]
  double mass = 0.0;                                                                    // [kg]
  // Zeroes the Jacobians (fixed-size Eigen matrices are otherwise left uninitialised).
  JetGeometry() {
    for (int i = 0; i < 4; ++i) {
      d_position_d_joint[i].setZero();
      d_axis_d_joint[i].setZero();
    }
  }
};

struct MpcInput {
  double time = 0.0;
  Eigen::Vector3d com_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d linear_momentum = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_momentum = Eigen::Vector3d::Zero();
  JetVector thrust = JetVector::Zero();
  JetVector thrust_rate = JetVector::Zero();
  JetVector thrust_efficiency = JetVector::Ones();
  JetGeometry geometry;
  JointVector joint_positions = JointVector::Zero();
  JetVector throttles = JetVector::Zero();
  std::vector<ReferencePoint> reference;
};

enum class MpcStatus { Ok, Fallback, Failed };
// "ok", "fallback" or "failed" (for logs).
const char* toString(MpcStatus status);

struct PredictedNode {
  double time = 0.0;                        // absolute [s]
  StateVector state = StateVector::Zero();  // layout StateIndex
  JointVector joint_positions = JointVector::Zero();
  JetVector throttle = JetVector::Zero();  // mean throttle over the step that starts here
};

struct ThrottleSegment {
  double start_time = 0.0;  // absolute [s], a multiple of throttle_period
  JetVector throttle = JetVector::Zero();
};

struct MpcOutput {
  MpcStatus status = MpcStatus::Failed;
  std::string message = "not run";
  bool fallback_active = false;
  JointVector joint_position_references = JointVector::Zero();
  JetVector throttle_setpoints = JetVector::Zero();
  double throttle_setpoint_time = 0.0;         // when jet control should apply throttle_setpoints
  std::vector<PredictedNode> predicted;        // nodes 0..N of the plan in use
  std::vector<ThrottleSegment> throttle_plan;  // segment 0 = the throttles applied now
  qp::QpStatus qp_status = qp::QpStatus::InvalidProblem;
  int qp_iterations = 0;
  int qp_factorizations = 0;  // KKT factorisations / triangular solves of the last solve (cost proxies)
  int qp_kkt_solves = 0;
  double qp_primal_residual = 0.0;  // of the last solve (qp::QpResult, infinity norms)
  double qp_dual_residual = 0.0;
  double qp_solve_time_s = 0.0;  // inside the solver
  double cycle_time_s = 0.0;     // whole advance(): linearisation, QP build and solve
};

class MultiRateMpc {
 public:
  // Uninitialised: setInput() and advance() throw std::logic_error until initialize(). Move-only; a
  // moved-from MPC must be initialize()d again before any other call.
  MultiRateMpc();
  ~MultiRateMpc();
  MultiRateMpc(MultiRateMpc&&) noexcept;
  MultiRateMpc& operator=(MultiRateMpc&&) noexcept;

  // Validates (throws std::invalid_argument naming the field), builds the QP
  // sparsity pattern and resets the integral states and the fallback.
  void initialize(const MpcParameters& parameters);
  // Checks sizes and finiteness (throws std::invalid_argument naming the field).
  void setInput(const MpcInput& input);
  // Linearises, fills the QP values and solves one QP. Returns false when the
  // output status is not Ok.
  bool advance();
  // The last advance()'s output (status Failed, message "not run" before the first).
  const MpcOutput& getOutput() const;

  // Horizon: N step durations and N + 1 node offsets from the input time.
  const std::vector<double>& stepDurations() const;
  const std::vector<double>& horizonNodeTimes() const;
  // The QP of the last advance() and the solver's symbolic-analysis count
  // (1 as long as the pattern never changed).
  const qp::QpProblem& qpProblem() const;
  int symbolicAnalysisCount() const;
  // Integral states (∫ CoM error, ∫ rpy error) kept by the MPC.
  Eigen::Vector3d comErrorIntegral() const;
  Eigen::Vector3d rpyErrorIntegral() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Map from rpy rates to the world angular velocity, ω = E(rpy) d(rpy)/dt, for
// R = Rz(yaw) Ry(pitch) Rx(roll). det E = cos(pitch): singular at ±90° pitch.
Eigen::Matrix3d rpyRateToAngularVelocity(const Eigen::Vector3d& rpy);

}  // namespace ironflight::flight_control
