// Component ironflight/FlightController: the multi-rate LPV MPC
// (ironflight_flight_control) as a lifecycle node. Thin: topics, parameters,
// timing; the math is the library's.
//
// Ports (docs/flight_controller_node.md):
//   in   /estimation/base     nav_msgs/Odometry            base pose (world), twist (base frame)
//   in   /estimation/thrust   ironflight_msgs/ThrustEstimate  thrust and thrust rate per jet
//   in   /joint_states        sensor_msgs/JointState       measured joints (by name)
//   in   /imu                 sensor_msgs/Imu              stamps only: start of the IMU-to-command latency
//   in   /jets/command        ironflight_msgs/JetCommand   throttles jet control applies now
//   in   /jets/telemetry      ironflight_msgs/JetTelemetry  turbine states: take-off waits for all lit
//   in   /safety/status       ironflight_msgs/SafetyStatus  HOLD: reference stops; LAND: controlled descent +
//                                                       landing ramp; JETS_SHUTDOWN: no more commands
//   in   /faults/inject       ironflight_msgs/FaultInjection  target = this node: kind mirrored_roll or slow_cycle (safety tests)
//   out  /joint_references    sensor_msgs/JointState       8 arm joints, every cycle (200 Hz)
//   out  /jets/setpoint       ironflight_msgs/JetCommand   throttles for the next 10 Hz boundary
//   out  /flight/reference    ironflight_msgs/FlightReference  reference now, phase, alpha
//   out  /controller/status   ironflight_msgs/ControllerStatus  QP status, errors, OK/FALLBACK/FAILED,
//                                                       deadline misses, IMU-to-command latency
// Timing: one MPC cycle per `mpc_period` of the node clock (simulated time in
// lockstep), on the multiples of the period.
// Parameters are read on configure; a set (ros2 param set) is refused while active
//   (LifecycleNode's rule) and accepted otherwise: the next configure reads it.
#pragma once

namespace ironflight::flight_controller_node {

// Adds "ironflight/FlightController" to the framework's ComponentRegistry.
void registerComponents();

}  // namespace ironflight::flight_controller_node
