// Component `ironflight/BasePoseEstimator`: a thin lifecycle node over
// ironflight::estimation::BasePoseUkf (libs/estimation).
//
// Ports (absolute names; remap in the launch config):
//   in   /imu                     sensor_msgs/Imu                  specific force, angular rate (IMU frame), AHRS
//                                                                  orientation; every sample is fed, in stamp order
//   in   /camera/odom             nav_msgs/Odometry                tracking-camera frame pose in world and twist in the
//                                                                  camera frame (ROS convention), stamped at exposure
//   out  /estimation/base         nav_msgs/Odometry                base pose (world) + twist (base frame) with 6x6
//                                                                  covariances, frame ids world_frame/base_frame, at
//                                                                  `rate_hz` (200) on the node clock, once initialised
//   out  /estimation/base/health  ironflight_msgs/EstimatorHealth  estimator "base", status + reason, 10 Hz node clock
// Inputs are buffered in the callbacks and fused in the timer (lockstep determinism).
// Parameters: rate_hz, world_frame, base_frame and the BasePoseUkfParameters fields
// (see docs/estimator_components.md); defaults are the library's.
// Parameters are read on configure; a set (ros2 param set) is refused while active
//   (LifecycleNode's rule) and accepted otherwise: the next configure reads it.
#pragma once

namespace ironflight::base_estimator_node {
// Adds "ironflight/BasePoseEstimator" to the framework's ComponentRegistry.
void registerComponents();
}  // namespace ironflight::base_estimator_node
