// ironflight/Plant: the Simbody plant (ironflight_plant) as a lifecycle
// component, and the lockstep coordinator that owns simulated time.
// Topics, parameters, fault format and the lockstep role: docs/plant_node.md.
//
//   on_configure  reads the parameters (a set is refused while active, accepted
//                 otherwise: the next configure reads it), loads URDF + plant.yaml into a Plant,
//                 schedules the `faults` parameter, creates the endpoints
//   on_activate   starts the simulation thread; per tick of `tick` seconds:
//                 /clock = t (LockstepCoordinator::step, waits for every
//                 `lockstep_participants` ack; participants that left the
//                 graph are dropped, see lockstep.hpp) -> latest commands -> advance
//                 -> sensor samples of the interval (stamped at capture) ->
//                 ground truth at t + tick
//   on_deactivate stops the thread: simulated time freezes (resumes on activate)
//   on_cleanup / on_shutdown release the plant and the publishers
//
// Ports (absolute names; remap in the launch config; service ~/inject_fault):
//   in   /jets/command               ironflight_msgs/JetCommand      throttle + start/stop per turbine (the ECUs)
//   in   /joint_references           sensor_msgs/JointState          arm joint references for the 1 kHz joint loop
//   in   /faults/inject              ironflight_msgs/FaultInjection  plant faults (target "plant" or empty)
//   in   /lockstep/ack               ironflight_msgs/Heartbeat       participants' acks of each tick
//   out  /clock                      rosgraph_msgs/Clock             simulated time, one tick per `tick`
//   out  /imu                        sensor_msgs/Imu                 specific force, rate, AHRS attitude
//   out  /camera/odom                nav_msgs/Odometry               tracking-camera pose and twist (latency)
//   out  /ft/<jet>                   geometry_msgs/WrenchStamped     force-torque sensor under each turbine
//   out  /joint_states               sensor_msgs/JointState          measured joints
//   out  /jets/telemetry             ironflight_msgs/JetTelemetry    ECU telemetry: throttle, rpm, state
//   out  /tether                     ironflight_msgs/TetherState     crane rope tension and length
//   out  /ground_truth/base          nav_msgs/Odometry               true base pose and twist (scoring only)
//   out  /ground_truth/com           geometry_msgs/PoseStamped       true centre of mass
//   out  /ground_truth/com_velocity  geometry_msgs/TwistStamped      true CoM velocity
//   out  /ground_truth/thrust        ironflight_msgs/ThrustEstimate  true thrust per jet
//   out  /ground_truth/joint_states  sensor_msgs/JointState          true joints
//   out  /ground_truth/contact/<foot> geometry_msgs/WrenchStamped    ground contact wrench per foot
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ironflight/framework/lifecycle_node.hpp"
#include "ironflight/framework/lockstep.hpp"

namespace ironflight::plant_node {

// Registers "ironflight/Plant" with framework::ComponentRegistry.
void registerComponents();

class PlantNode : public framework::LifecycleNode {
 public:
  // Creates the lockstep coordinator, the input subscriptions and ~/inject_fault; the parameters are declared and
  // the plant built at configure (which also reports bad lockstep overrides).
  PlantNode(framework::Context& context, const std::string& name, const framework::NodeOptions& options = {});
  // Stops the simulation thread.
  ~PlantNode() override;

  // Simulated time of the plant [ns] (0 before the first tick).
  std::int64_t simulatedTimeNs() const;
  // Ticks simulated since the last configure (simulatedTimeNs() = ticks() * tick).
  std::uint64_t ticks() const;
  // Why the simulation loop stopped by itself (e.g. a lockstep timeout), or "".
  std::string loopError() const;
  // Lockstep participants the loop no longer waits for (left the graph, or
  // silent for lockstep_timeout with lockstep_on_timeout: drop), and every
  // such drop so far (each is also logged once on stderr).
  std::vector<std::string> lostParticipants() const;
  std::vector<framework::LockstepLoss> lockstepLosses() const;

 protected:
  framework::CallbackResult on_configure(framework::LifecycleStateId) override;
  framework::CallbackResult on_activate(framework::LifecycleStateId) override;
  framework::CallbackResult on_deactivate(framework::LifecycleStateId) override;
  framework::CallbackResult on_cleanup(framework::LifecycleStateId) override;
  framework::CallbackResult on_shutdown(framework::LifecycleStateId) override;
  framework::CallbackResult on_error(framework::LifecycleStateId) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ironflight::plant_node
