// Component `ironflight/ThrustEstimator`: a thin lifecycle node over
// ironflight::estimation::ThrustUkf (libs/estimation), one 3-state UKF per jet.
//
// Ports (absolute names; remap in the launch config):
//   in   /ft/<jet>           geometry_msgs/WrenchStamped     force the turbine applies on its mount sensor, sensor
//                                                            frame (one topic per name in `jets`, JET_* order)
//   in   /jets/telemetry     ironflight_msgs/JetTelemetry    rpm[4] [RPM] -> RPM measurement; throttle[4] is the
//                                                            process input only until a /jets/command arrives
//   in   /jets/command       ironflight_msgs/JetCommand      commanded throttle [%] = the process-model input
//   in   /estimation/base    nav_msgs/Odometry               base orientation: sensor orientation in world =
//                                                            q_base * ft_orientation_in_base[j] (identity until
//                                                            the first estimate), used to remove the turbine weight
//   in   /joint_states       sensor_msgs/JointState          arm joints: the turbines' centre of mass moves with the
//                                                            arm, its acceleration is removed from the FT force
//   in   /imu                sensor_msgs/Imu                 base acceleration (specific force + gravity), removed
//                                                            with the arm's; only with compensate_inertial_force
//   out  /estimation/thrust  ironflight_msgs/ThrustEstimate  thrust, thrust rate, variances, health per jet, at
//                                                            `rate_hz` (100) on the node clock
// Inputs are cached in the callbacks and fused in the timer (lockstep determinism).
// Parameters: rate_hz, jets, jet_model (YAML), the JetSensorParameters (shared by the
// four jets), ft_orientation_in_base, and the ThrustUkfParameters noise/timeouts
// (see docs/estimator_components.md).
// Parameters are read on configure; a set (ros2 param set) is refused while active
//   (LifecycleNode's rule) and accepted otherwise: the next configure reads it.
#pragma once

namespace ironflight::thrust_estimator_node {
// Adds "ironflight/ThrustEstimator" to the framework's ComponentRegistry.
void registerComponents();
}  // namespace ironflight::thrust_estimator_node
