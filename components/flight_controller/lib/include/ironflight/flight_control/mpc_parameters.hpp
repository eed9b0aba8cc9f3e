// Typed parameters of the multi-rate LPV MPC (MultiRateMpc), their validation
// and the YAML loader.
//
// Units: SI (m, s, rad, N, kg), throttle in % (0..100). Vectors indexed by
// joint follow the order of kArmJointNames; vectors indexed by jet follow the
// order of the JetGeometry columns (see multi_rate_mpc.hpp).
#pragma once

#include "ironflight/jet_model/jet_model.hpp"
#include "ironflight/jet_model/jets.hpp"
#include "ironflight/qp/qp_solver.hpp"

#include <Eigen/Dense>

#include <array>
#include <string>

namespace ironflight::flight_control {

using jet_model::kJetCount;  // the robot's jets (jet_model/jets.hpp)
constexpr int kNumJoints = 8;
constexpr int kNumStates = 26;

using JointVector = Eigen::Matrix<double, kNumJoints, 1>;
using JetVector = Eigen::Matrix<double, kJetCount, 1>;
using StateVector = Eigen::Matrix<double, kNumStates, 1>;

// The eight controlled arm joints, in the order used by every joint vector.
extern const std::array<const char*, kNumJoints> kArmJointNames;

// Layout of the 26-dimensional MPC state (same order as the iRonCub MPC).
struct StateIndex {
  static constexpr int com_position = 0;         // c [m], world
  static constexpr int linear_momentum = 3;      // p = m ċ [kg m/s], world
  static constexpr int rpy = 6;                  // base roll, pitch, yaw [rad] (R = Rz Ry Rx)
  static constexpr int angular_momentum = 9;     // L about the CoM [kg m²/s], world axes
  static constexpr int thrust = 12;              // T_i [N]
  static constexpr int thrust_rate = 16;         // Ṫ_i [N/s]
  static constexpr int com_error_integral = 20;  // ∫(c − c_ref) dt [m s]
  static constexpr int rpy_error_integral = 23;  // ∫(rpy − rpy_ref) dt [rad s]
};

struct HorizonParameters {
  // Fine (warped) part: fine_steps steps growing geometrically from
  // first_step, summing to fine_duration. Then coarse_steps of coarse_step.
  int fine_steps = 7;
  double first_step = 0.005;   // [s]
  double fine_duration = 0.1;  // [s]
  int coarse_steps = 10;
  double coarse_step = 0.1;      // [s]
  double throttle_period = 0.1;  // [s] jet control applies throttles at multiples of this
  double mpc_period = 0.005;     // [s] nominal call period (integral states, fallback shift)
  // Joints move over the first joint_control_nodes nodes and are held after
  // (a control horizon, as in the iRonCub MPC); 0 = the whole horizon.
  int joint_control_nodes = 10;
};

struct JointLimits {
  JointVector position_min = JointVector::Constant(-1.5);  // [rad]
  JointVector position_max = JointVector::Constant(1.5);   // [rad]
  JointVector velocity_max = JointVector::Constant(1.0);   // [rad/s]
  // Optional bound on every per-step increment [rad]; <= 0 disables.
  double max_increment = 0.0;
  // Measured joints outside [min, max] by at most this much widen the bound
  // to the measurement (encoder noise); further out the QP is infeasible.
  double limit_tolerance = 0.02;              // [rad]
  JointVector posture = JointVector::Zero();  // nominal posture the joints are pulled to [rad]
};

struct MpcWeights {
  Eigen::Vector3d com_position{1000.0, 1000.0, 1000.0};
  Eigen::Vector3d linear_momentum{0.05, 0.05, 0.05};
  Eigen::Vector3d rpy{200.0, 200.0, 100.0};
  Eigen::Vector3d angular_momentum{1.0, 1.0, 1.0};
  Eigen::Vector3d com_error_integral{3000.0, 3000.0, 3000.0};
  Eigen::Vector3d rpy_error_integral{10.0, 10.0, 10.0};
  double thrust_rate = 0.0;                                    // per jet, on Ṫ (damping of the jet plan)
  JointVector joint_increment = JointVector::Constant(200.0);  // on Δq per step
  JointVector joint_posture = JointVector::Constant(1.0);      // on q − posture
  double throttle_smoothness = 0.05;                           // on (u_s − u_{s−1})² between 10 Hz segments
  double thrust_slack_linear = 1e3;                            // soft thrust bounds: linear penalty [1/N]
  double thrust_slack_quadratic = 1e3;                         // and quadratic [1/N²]
};

struct MpcParameters {
  HorizonParameters horizon;
  jet_model::JetModelParameters jets;  // thrust_min/max are the soft thrust bounds
  JointLimits joints;
  double throttle_min = 0.0;    // [%]
  double throttle_max = 100.0;  // [%]
  MpcWeights weights;
  double gravity = 9.81;                              // [m/s²], along −z
  Eigen::Vector3d com_integral_limit{2.0, 2.0, 2.0};  // anti-windup clamp [m s]
  Eigen::Vector3d rpy_integral_limit{0.3, 0.3, 0.3};  // [rad s]
  double fallback_max_duration = 0.1;                 // [s] hold the last good plan at most this long
  double max_abs_pitch = 1.2;                         // [rad] refuse to run near the RPY singularity (±π/2)
  // Horizon nodes with alpha below this are "grounded" (the feet carry part of
  // the weight; 0 = never): there the arms do not move freely and the CoM's
  // horizontal position, momentum and integral carry no cost (the feet hold
  // them, not the jets).
  double grounded_below_alpha = 1.0;
  // On grounded nodes the arms are not left where the flight had them: they
  // walk to `joints.posture` (jets vertical) at this rate [rad/s]; 0 = hold still.
  double grounded_posture_rate = 0.1;
  qp::QpSettings qp;
};

// Throws std::invalid_argument naming the first bad field, e.g.
// "MpcParameters.weights.com_position[2] must be >= 0 (got -1)".
void validate(const MpcParameters& p);

// Durations of the horizon steps (fine then coarse) for these parameters.
// Throws std::invalid_argument if the warped steps cannot be built.
std::vector<double> horizonStepDurations(const HorizonParameters& h);

// Reads a YAML file (see components/flight_controller/lib/config/mpc.yaml).
// Every key is optional (default kept), unknown keys are refused. The jets
// model is read from `jets_file` (relative paths: first the working
// directory, then the YAML file's directory, then each folder above it,
// so that an installed tree's files find each other). `base: other.yaml` (same path
// rule) loads that file first and applies this one's keys over it, so a
// robot's file names only what differs from the default. Errors name file,
// line, field.
MpcParameters loadMpcParameters(const std::string& yaml_file);

}  // namespace ironflight::flight_control
