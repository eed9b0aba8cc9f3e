// Typed parameters of the plant (robot + jets + ground + tether + wind +
// sensors), loaded from a plant.yaml (schema: docs/plant.md and
// models/ironflight-mk3/plant.yaml, which documents every field).
//
// Units: SI, angles in rad, rates in Hz, throttle in percent.
#pragma once

#include "ironflight/jet_model/jet_model.hpp"

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace ironflight::plant {

struct JetParameters {
  std::string frame;         // jet frame (URDF link): origin at the nozzle, thrust on robot along -z
  std::string ft_frame;      // FT sensor frame between turbine and mount ("" = the jet frame)
  std::string turbine_link;  // link whose mass is the turbine ("" = the jet frame link)
  double thrust_gain = 1.0;  // actual thrust = thrust_gain * model thrust (mismatch)
};

struct JetsParameters {
  std::string model_file;               // jets.yaml for jet_model::loadJetModelParameters ("" = use `model`)
  jet_model::JetModelParameters model;  // filled from model_file when loading YAML
  std::vector<JetParameters> jets;
  double controller_rate = 10.0;        // [Hz] the turbine ECU samples the throttle command
  double startup_time = 6.0;            // [s] off -> idle spool-up
  double shutdown_time_constant = 1.5;  // [s] thrust decay after a stop command
  double flameout_time_constant = 0.4;  // [s] thrust decay after a flameout
  double start_failure_time = 3.0;      // [s] into a failing start the turbine gives up
  bool start_running = false;           // true: jets run at idle at t = 0
  // The ECU's own failsafe on command loss (docs/plant.md, "Jets"): once it has
  // had a command, no new one for this long takes the throttle to idle, and
  // for this long shuts the turbine down. 0: off.
  double command_loss_idle_after = 0.5;  // [s]
  double command_loss_off_after = 2.0;   // [s]
};

struct InitialState {
  Eigen::Vector3d base_position{0.0, 0.0, 0.0};   // [m]; z ignored when place_on_ground
  Eigen::Vector3d base_rpy{0.0, 0.0, 0.0};        // [rad] roll-pitch-yaw (ZYX) of root_link
  bool place_on_ground = true;                    // lowest contact sphere touches the ground
  std::map<std::string, double> joint_positions;  // unlisted joints start at 0 clamped into limits
};

struct JointControlParameters {
  double rate = 1000.0;  // [Hz] the joint position controller
  // PD gains per joint: kp = I_jj wn^2, kd = 2 zeta I_jj wn, I_jj the joint-space
  // inertia diagonal at the initial configuration (so light and heavy joints
  // get the same closed-loop bandwidth).
  double natural_frequency = 40.0;  // [rad/s]
  double damping_ratio = 0.9;
  double min_stiffness = 0.0;  // [N m/rad] floor on kp (then kd = 2 zeta sqrt(kp I))
  // The floor never raises a joint's bandwidth sqrt(kp/I) above this: a
  // zero-order-hold PD at `rate` goes unstable as wn approaches rate, and light
  // links (hands, head) would oscillate under a floor meant for the arms.
  double max_natural_frequency = 250.0;    // [rad/s]
  double max_effort = 200.0;               // [N m] caps URDF effort limits (0 or huge = unlimited)
  double max_velocity = 3.0;               // [rad/s] caps URDF velocity limits (reference slew rate)
  double limit_stiffness = 2000.0;         // [N m/rad] joint-limit stop
  double limit_damping = 20.0;             // [N m s/rad] (acts only inside the stop)
  std::vector<std::string> locked_joints;  // welded at their initial position; '*' suffix = prefix match
};

struct ContactPoint {
  std::string frame;                      // URDF link/frame
  Eigen::Vector3d offset{0.0, 0.0, 0.0};  // sphere centre in that frame [m]
};

struct FootParameters {
  std::string name;                  // "left", "right"
  std::vector<ContactPoint> points;  // sphere centres
};

struct ContactParameters {
  // Simbody compliant contact: a sphere per foot point on the ground half-space
  // (docs/plant.md "Ground contact, tether, wind").
  std::vector<FootParameters> feet;
  double sphere_radius = 0.01;  // [m]
  double stiffness = 2.0e6;     // Hertz: fn = k delta^1.5 (1 + 1.5 c v) [N/m^1.5]
  double dissipation = 1.0;     // Hunt-Crossley c [s/m]
  double static_friction = 0.9;
  double dynamic_friction = 0.7;
  // Stiction: each touching sphere is tied to an anchor on the ground by a
  // tangential spring-damper; when its force exceeds static_friction * fn the
  // anchor slides (force dynamic_friction * fn). Unlike a regularised
  // Coulomb law (Simbody's Stribeck) this holds a standing robot without
  // creep and stays stable with an explicit fixed step.
  double tangential_stiffness = 2.0e4;  // [N/m] per sphere
  double tangential_damping = 100.0;    // [N s/m] per sphere
  double ground_height = 0.0;           // [m]
};

struct CableParameters {
  std::string name;                       // "crane", "safety_left", ...
  Eigen::Vector3d anchor{0.0, 0.0, 2.0};  // world point [m]
  std::string attach_frame = "tether_eyelet";
  Eigen::Vector3d attach_offset{0.0, 0.0, 0.0};  // in attach_frame [m]
  double rest_length = -1.0;                     // [m]; < 0: initial distance + initial_slack
  double initial_slack = 0.05;                   // [m]
  double stiffness = 2.0e4;                      // [N/m]
  double damping = 300.0;                        // [N s/m], only while taut
  bool anchor_above_attach = false;              // true: anchor x,y follow the initial attach point
};

struct WindParameters {
  std::string link = "chest";                   // force applied at this link's origin
  Eigen::Vector3d steady_force{0.0, 0.0, 0.0};  // [N] world
  double gust_std = 0.0;                        // [N] per axis (x, y; z scaled by vertical_ratio)
  double gust_time_constant = 2.0;              // [s] first-order Gauss-Markov correlation
  double vertical_ratio = 0.3;
  double update_rate = 100.0;  // [Hz]
};

struct NoiseParameters3 {
  double white_std = 0.0;                 // per axis
  double bias_std = 0.0;                  // constant bias drawn once per run, per axis
  double vibration_std_per_newton = 0.0;  // added white std per N of total thrust
};

struct ImuParameters {
  std::string frame = "root_link_imu";
  double rate = 400.0;
  NoiseParameters3 gyro{0.002, 0.001, 1e-5};         // [rad/s]
  NoiseParameters3 accelerometer{0.02, 0.02, 2e-4};  // [m/s^2]
  double orientation_std = 0.002;                    // [rad] (small rotation, per axis)
};

struct CameraParameters {
  std::string frame = "head_tracking_camera";
  double rate = 200.0;
  double latency = 0.01;                // [s] delivery after capture
  double position_std = 0.002;          // [m]
  double orientation_std = 0.002;       // [rad]
  double linear_velocity_std = 0.01;    // [m/s]
  double angular_velocity_std = 0.005;  // [rad/s]
};

struct FtParameters {
  double rate = 200.0;
  NoiseParameters3 force{0.3, 0.5, 2e-3};     // [N]
  NoiseParameters3 torque{0.02, 0.03, 1e-4};  // [N m]
};

struct JointSensorParameters {
  double rate = 1000.0;
  double position_std = 1e-4;  // [rad]
  double velocity_std = 2e-3;  // [rad/s]
  double effort_std = 0.05;    // [N m]
};

struct RpmParameters {
  double rate = 10.0;
  double std_krpm = 0.2;  // [kRPM]
};

struct SensorParameters {
  ImuParameters imu;
  CameraParameters camera;
  FtParameters ft;
  JointSensorParameters joints;
  RpmParameters rpm;
};

struct PlantParameters {
  std::string urdf_file;                // relative paths resolve against the YAML file's folder
  std::string root_link = "root_link";  // informational: must be the URDF root
  double gravity = 9.81;                // [m/s^2] along -z
  double integration_step = 5e-4;       // [s] fixed step (semi-explicit Euler)
  unsigned long long seed = 1;          // all noise and gusts derive from it
  InitialState initial;
  JointControlParameters joint_control;
  JetsParameters jets;
  ContactParameters contact;
  std::vector<CableParameters> cables;  // cables[0] is the crane rope if present
  WindParameters wind;
  SensorParameters sensors;
};

// Reads plant.yaml. Relative file paths (urdf_file, jets.model_file) resolve
// against the YAML file's directory. Errors (std::runtime_error) name the
// file and the field.
PlantParameters loadPlantParameters(const std::string& yaml_file);

}  // namespace ironflight::plant
