// The ironflight plant: a lockstep simulation of the jet-powered humanoid.
//
// Simbody multibody system built from any URDF (floating base, revolute /
// continuous / prismatic joints, fixed joints merged), plus
//  - a 1 kHz joint position controller per movable joint (PD, torque- and
//    velocity-limited) tracking setJointReferences();
//  - four (or N) turbines: the ECU samples setThrottleCommands() at 10 Hz,
//    thrust follows jet_model::integrate(), start-up/shut-down sequence,
//    thrust along -z of each jet frame at its origin;
//  - compliant foot/ground contact, a crane rope (tension-only), wind;
//  - sensors (IMU, tracking camera, jet-mount FT, joint states, turbine RPM)
//    with noise, bias, vibration and latency, and ground truth;
//  - scheduled fault injection.
//
// Inputs:  setJointReferences, setThrottleCommands, setJetPower, injectFault.
// Step:    advance(dt) integrates the fixed steps (integration_step, 0.5 ms)
//          that fit in the accumulated time; remainders carry over, so the
//          time grid does not depend on how dt is split.
// Outputs: take*() drain the samples produced since the last call (each
//          stamped with its capture time); latest*() peek at the newest one;
//          groundTruth() is exact and noise-free at the current time.
//
// Frames: world z up, gravity -z; base pose is root_link in world;
// quaternions are Eigen (w, x, y, z) rotating body vectors into world.
// Same parameters + seed + input sequence => bit-identical outputs.
#pragma once

#include "ironflight/plant/plant_parameters.hpp"
#include "ironflight/robot_model/robot_model.hpp"

#include <Eigen/Geometry>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ironflight::plant {

// The rigid-body tree the plant is built from (libs/robot_model).
using robot_model::JointType;
using robot_model::loadRobotModel;
using robot_model::MassProperties;
using robot_model::RobotBody;
using robot_model::RobotJoint;
using robot_model::RobotLink;
using robot_model::RobotModel;

using Vector6d = Eigen::Matrix<double, 6, 1>;

struct ImuSample {
  double stamp = 0.0;                                               // capture time [s]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // IMU frame -> world
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();       // IMU frame [rad/s]
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();    // specific force, IMU frame [m/s^2]
};

struct CameraSample {
  double stamp = 0.0;                                               // capture time [s] (delivered `latency` later)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // camera frame origin in world
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // camera frame -> world
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();        // world [m/s]
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();       // world [rad/s]
};

// Wrench the turbine exerts on its mount, about the FT frame origin, in the
// FT frame: [force; torque]. Static and running: thrust + turbine weight.
struct FtSample {
  double stamp = 0.0;
  int jet = 0;
  Vector6d wrench = Vector6d::Zero();
};

struct JointStateSample {
  double stamp = 0.0;
  std::vector<double> position, velocity, effort;  // in jointNames() order
};

struct RpmSample {
  double stamp = 0.0;
  int jet = 0;
  double krpm = 0.0;  // thousands of RPM
};

enum class TurbineStatus { Off, Starting, Running, ShuttingDown, Failed };
// Lower-case name: "off", "starting", "running", "shutting_down", "failed".
const char* toString(TurbineStatus status);

struct FootContact {
  std::string name;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // ground on foot, world [N]
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  // about the foot's first contact point, world [N m]
  int active_points = 0;
};

struct GroundTruth {
  double time = 0.0;
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond base_orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d base_linear_velocity = Eigen::Vector3d::Zero();   // world
  Eigen::Vector3d base_angular_velocity = Eigen::Vector3d::Zero();  // world
  Eigen::Vector3d com_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();
  std::vector<double> thrust;    // true thrust per jet [N]
  std::vector<double> throttle;  // throttle held by each ECU [%]
  std::vector<TurbineStatus> turbine_status;
  std::vector<FootContact> feet;
  std::vector<double> cable_tension;  // [N] per cable (0 when slack)
  std::vector<double> cable_stretch;  // [m] length - rest length (negative: slack)
  Eigen::Vector3d wind_force = Eigen::Vector3d::Zero();
  std::vector<double> joint_position, joint_velocity, joint_torque;
  // Mechanical energy [J] (for conservation checks): kinetic energy of all
  // bodies, gravity potential m g z_com, and the cables' elastic energy
  // (k s^2 / 2 while stretched). Contact and joint-stop springs not included.
  double kinetic_energy = 0.0;
  double gravity_potential_energy = 0.0;
  double cable_elastic_energy = 0.0;
};

// PX4-style failure taxonomy (docs/plant.md).
enum class FaultKind {
  Off,            // sensor: no samples; jet: commanded shutdown; tether: rope released
  Stuck,          // sensor repeats its last value
  Garbage,        // NaN / inf / out-of-range values
  Wrong,          // value * scale + magnitude (bias/scale)
  Delayed,        // extra latency of `magnitude` seconds
  Intermittent,   // each sample dropped with probability `magnitude`
  Flameout,       // jet: thrust decays to zero, cannot restart
  StuckThrottle,  // jet: ECU keeps the throttle held at the fault time
  ThrustLoss,     // jet: thrust reduced by fraction `magnitude` (smoothly, 0.1 s)
  StartFailure,   // jet: the next (or current) start-up fails
  Gust,           // wind: extra force `magnitude` [N] along `direction`
  Snag,           // tether: the rope stops paying out, rest length shortened by `magnitude` [m]
  Slow,           // sensor: rate drops to `magnitude` [Hz] (samples in between are not produced)
  SlowSpool,      // jet: spool dynamics `magnitude` (> 1) times slower (time-scaled model), same steady state
};
// Snake-case name ("stuck_throttle"), the form faultKindFromString and the fault specs accept.
const char* toString(FaultKind kind);
FaultKind faultKindFromString(const std::string& name);  // throws std::invalid_argument

struct FaultRequest {
  // "imu", "camera", "joints", "ft_<jet>", "rpm_<jet>", "jet_<jet>", "tether"
  // (or "cable_<i>"), "wind"; <jet> is the index 0..N-1 or the jet frame name.
  std::string target;
  FaultKind kind = FaultKind::Off;
  double start_time = 0.0;                   // simulated time [s]
  double duration = 0.0;                     // [s], 0 = permanent
  double magnitude = 0.0;                    // kind-specific (see FaultKind)
  double scale = 1.0;                        // Wrong: multiplicative error
  Eigen::Vector3d direction{1.0, 0.0, 0.0};  // Gust direction (world, normalised)
};

class Plant {
 public:
  // Empty until initialize(): before it the other methods throw std::logic_error (time() returns 0).
  Plant();
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  // Builds the system and the initial state; throws std::runtime_error /
  // std::invalid_argument naming the bad element or field.
  void initialize(const PlantParameters& parameters);

  // Position references by joint name (unknown names throw). Clamped into the
  // joint limits; the controller slews towards them at the velocity limit.
  void setJointReferences(const std::vector<std::string>& names, const std::vector<double>& positions);
  // Full vector in jointNames() order.
  void setJointReferences(const std::vector<double>& positions);
  // Throttle [%] per jet, sampled by the ECUs at jets.controller_rate.
  void setThrottleCommands(const std::vector<double>& throttle_percent);
  // Start (true) or stop (false) each turbine.
  void setJetPower(const std::vector<bool>& on);
  // Schedules a fault; throws std::invalid_argument for an unknown target, a kind that does not apply to it, or
  // bad timing/magnitude. A start_time already past takes effect at the next step.
  void injectFault(const FaultRequest& fault);

  // Simulates dt [s] more (see "Step" above); dt must be finite and >= 0 (else std::invalid_argument).
  void advance(double dt);

  // Simulated time [s]: integration steps done times integration_step (0 before initialize()).
  double time() const;
  // The parameters given to initialize().
  const PlantParameters& parameters() const;
  // The rigid-body tree as simulated (fixed joints merged, locked joints welded).
  const RobotModel& robotModel() const;
  const std::vector<std::string>& jointNames() const;  // controlled joints
  // Jet frame names in jet index order (FtSample::jet, RpmSample::jet, throttle and power vectors).
  std::vector<std::string> jetNames() const;
  // Mass of the whole robot [kg] (every URDF link, turbines included).
  double totalMass() const;

  // Samples delivered since the last call, in capture order; FT and RPM of all jets merged by stamp.
  std::vector<ImuSample> takeImuSamples();
  std::vector<CameraSample> takeCameraSamples();
  std::vector<FtSample> takeFtSamples();
  std::vector<JointStateSample> takeJointStateSamples();
  std::vector<RpmSample> takeRpmSamples();
  // Newest delivered sample (take*() does not clear it); nullopt until the first delivery.
  std::optional<ImuSample> latestImu() const;
  std::optional<CameraSample> latestCamera() const;
  std::optional<JointStateSample> latestJointState() const;

  // Exact, noise-free state at time() (see GroundTruth).
  GroundTruth groundTruth() const;
  // Noise-free FT wrench of each jet mount now (for tests and ground truth).
  std::vector<Vector6d> trueFtWrenches() const;
  // World pose of any URDF link/frame now.
  Eigen::Isometry3d framePose(const std::string& link) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ironflight::plant
