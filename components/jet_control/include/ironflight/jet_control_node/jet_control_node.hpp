// Component `ironflight/JetControl`: a thin lifecycle node over
// ironflight::jet_control::JetController (components/jet_control/lib).
//
// Ports (topics relative to the node's namespace; remap in the launch config):
//   in   /jets/setpoint   ironflight_msgs/JetCommand    throttle setpoints from the flight controller
//   in   /safety/status   ironflight_msgs/SafetyStatus  armed flag and action; its stamp is the
//                                                       supervisor's heartbeat on the node's clock
//   in   /heartbeat       ironflight_msgs/Heartbeat     the supervisor's lifecycle state (active?)
//   in   /jets/telemetry  ironflight_msgs/JetTelemetry  turbine ECU telemetry (rpm, state)
//   out  /jets/command    ironflight_msgs/JetCommand    throttle + start/stop, at `rate_hz` (10)
// Parameters: rate_hz, supervisor_node (fully qualified name), jet_model (YAML),
//   jet_control (YAML of JetControlParameters, optional).
// Parameters are read on configure; a set (ros2 param set) is refused while active
//   (LifecycleNode's rule) and accepted otherwise: the next configure reads it.
#pragma once

namespace ironflight::jet_control_node {
// Adds "ironflight/JetControl" to the framework's ComponentRegistry.
void registerComponents();
}  // namespace ironflight::jet_control_node
