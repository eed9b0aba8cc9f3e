// LifecycleNode: a Node with the ROS 2 managed-node state machine and its
// services and topic, names and types exactly as rclcpp_lifecycle's:
//   ~/change_state               lifecycle_msgs/srv/ChangeState
//   ~/get_state                  lifecycle_msgs/srv/GetState
//   ~/get_available_states       lifecycle_msgs/srv/GetAvailableStates
//   ~/get_available_transitions  lifecycle_msgs/srv/GetAvailableTransitions
//   ~/get_transition_graph       lifecycle_msgs/srv/GetAvailableTransitions
//   ~/transition_event           lifecycle_msgs/msg/TransitionEvent
// and, as every Node, the parameter services and /parameter_events.
// Components override on_configure ... on_error; publishers created through
// the node are managed: they drop data unless the node is active. Timers,
// subscriptions, services and clients created while on_configure runs belong
// to the configuration: the node releases them (Node::release) when it leaves
// it — after a successful on_cleanup, a failed on_configure, on_error and
// on_shutdown — so the next on_configure's are the only ones.
#pragma once

#include <memory>
#include <string>

#include "ironflight/framework/lifecycle_state_machine.hpp"
#include "ironflight/framework/node.hpp"

namespace ironflight::framework {

class LifecycleNode : public Node {
 public:
  // Starts unconfigured, with the lifecycle services and topic above and /heartbeat (every 100 ms on the wall clock, in
  // every state, and at each state change); throws as Node's constructor.
  LifecycleNode(Context& context, const std::string& name, const NodeOptions& options = {});
  ~LifecycleNode() override;

  // Waits for a transition in progress on another thread; called from a transition hook, the transition state.
  LifecycleState currentState() const;
  // Runs a transition from code (same path as the change_state service).
  LifecycleStateMachine::Outcome trigger(std::uint8_t transition_id);
  LifecycleStateMachine::Outcome trigger(const std::string& label);
  // Shorthands for trigger() by lifecycle_msgs' transition id; shutdown() from whichever primary state the node is in.
  LifecycleStateMachine::Outcome configure() { return trigger(1); }
  LifecycleStateMachine::Outcome activate() { return trigger(3); }
  LifecycleStateMachine::Outcome deactivate() { return trigger(4); }
  LifecycleStateMachine::Outcome cleanup() { return trigger(2); }
  LifecycleStateMachine::Outcome shutdown();

  // Text of the last failed transition (for the lifecycle manager's report).
  std::string lastError() const;

  // Logs the exception at ERROR and takes the node through error processing (raiseError: on_error, then unconfigured
  // or finalized; a finalized node only logs), run from the node's executor queue: not inside the failing callback,
  // nor in Fast DDS's thread for a CallbackThread::Middleware subscription. Exceptions before it runs are only logged.
  void onCallbackException(CallbackKind kind, const std::string& where, const std::string& what) override;

 protected:
  // Transition hooks, run on the triggering thread (the executor for change_state), given the start state. Failure
  // returns there (failed shutdown: finalized); Error or a throw runs on_error (Success: unconfigured, else finalized).
  // What on_configure created is released after them as the header says; a hook resets the shared_ptrs it holds to
  // those entities itself (a subscription still held keeps taking samples).
  virtual CallbackResult on_configure(LifecycleStateId) { return CallbackResult::Success; }
  virtual CallbackResult on_cleanup(LifecycleStateId) { return CallbackResult::Success; }
  virtual CallbackResult on_activate(LifecycleStateId) { return CallbackResult::Success; }
  virtual CallbackResult on_deactivate(LifecycleStateId) { return CallbackResult::Success; }
  virtual CallbackResult on_shutdown(LifecycleStateId) { return CallbackResult::Success; }
  virtual CallbackResult on_error(LifecycleStateId) { return CallbackResult::Success; }
  // A component reports why a callback failed (shown by the manager and the CLI).
  void setError(const std::string& message);

  // Parameters are read on configure: refuses a set while active with the reason "read on configure: deactivate and
  // clean up, or set it before configure", accepts it in any other state (the next configure reads it). A component
  // that reads a parameter while active, or refuses more, overrides this and documents its choice in its header.
  ParameterSetResult onSetParameter(const std::string& name, const YAML::Node& value) override;

  // Manages the publisher: enabled at once only if active, then on at activation, off at deactivation, shutdown, error.
  void registerPublisher(const std::shared_ptr<PublisherBase>& p) override;

 private:
  void publishHeartbeat(LifecycleStateId state);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ironflight::framework
