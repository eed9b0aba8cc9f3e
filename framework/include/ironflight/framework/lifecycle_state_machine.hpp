// The ROS 2 managed-node state machine (design.ros2.org/articles/node_lifecycle.html,
// as rcl_lifecycle implements it), as a plain library with no middleware.
//
// Primary states: unconfigured, inactive, active, finalized.
// Transition states: configuring, cleaningup, shuttingdown, activating,
// deactivating, errorprocessing. Ids and labels are lifecycle_msgs' values.
//
// A transition is requested by id (or label) from a primary state; the machine
// moves to the matching transition state, runs the user callback, and moves on
// by the callback's result (success / failure / error; an exception counts as
// error). From errorprocessing, on_error's success leads to unconfigured, its
// failure or error to finalized.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace ironflight::framework {

enum class LifecycleStateId : std::uint8_t {
  Unknown = 0,
  Unconfigured = 1,
  Inactive = 2,
  Active = 3,
  Finalized = 4,
  Configuring = 10,
  CleaningUp = 11,
  ShuttingDown = 12,
  Activating = 13,
  Deactivating = 14,
  ErrorProcessing = 15,
};

// lifecycle_msgs/msg/Transition ids.
enum class LifecycleTransitionId : std::uint8_t {
  Create = 0,
  Configure = 1,
  Cleanup = 2,
  Activate = 3,
  Deactivate = 4,
  UnconfiguredShutdown = 5,
  InactiveShutdown = 6,
  ActiveShutdown = 7,
  Destroy = 8,
  OnConfigureSuccess = 10,
  OnConfigureFailure = 11,
  OnConfigureError = 12,
  OnCleanupSuccess = 20,
  OnCleanupFailure = 21,
  OnCleanupError = 22,
  OnActivateSuccess = 30,
  OnActivateFailure = 31,
  OnActivateError = 32,
  OnDeactivateSuccess = 40,
  OnDeactivateFailure = 41,
  OnDeactivateError = 42,
  OnShutdownSuccess = 50,
  OnShutdownFailure = 51,
  OnShutdownError = 52,
  OnErrorSuccess = 60,
  OnErrorFailure = 61,
  OnErrorError = 62,
};

// Result of a user callback, as rclcpp_lifecycle's CallbackReturn (97/98/99).
enum class CallbackResult : std::uint8_t { Success = 97, Failure = 98, Error = 99 };

struct LifecycleState {
  LifecycleStateId id;
  std::string label;
};

struct LifecycleTransition {
  LifecycleTransitionId id;
  std::string label;
  LifecycleStateId start;
  LifecycleStateId goal;
};

// lifecycle_msgs' label ("unconfigured", "errorprocessing", ...), "unknown" for Unknown.
const char* stateLabel(LifecycleStateId id);
// Unconfigured, inactive, active or finalized.
bool isPrimaryState(LifecycleStateId id);
// One of lifecycle_msgs' state ids: 0-4 or 10-15 (0 is unknown).
bool isValidStateId(std::uint8_t id);

// Every transition of the default state machine (what get_transition_graph returns).
const std::vector<LifecycleTransition>& lifecycleTransitionGraph();
// Every state, primary then transition states (what get_available_states returns).
std::vector<LifecycleState> lifecycleStates();

class LifecycleStateMachine {
 public:
  // Callbacks per transition state; unset ones succeed. on_error receives the
  // state the failing transition started from.
  struct Callbacks {
    std::function<CallbackResult(LifecycleStateId previous)> on_configure, on_cleanup, on_activate, on_deactivate,
        on_shutdown, on_error;
  };
  // Called on every state change (twice per requested transition), with the
  // transition taken, for the transition_event topic.
  using ObserverFn = std::function<void(const LifecycleTransition&)>;

  struct Outcome {
    bool accepted = false;  // false: not a valid transition from the current state
    LifecycleStateId final_state = LifecycleStateId::Unknown;
    CallbackResult result = CallbackResult::Failure;
    std::string message;  // why it was refused, or the exception's text
  };

  // Starts unconfigured; the observer is not called for that initial state.
  explicit LifecycleStateMachine(Callbacks callbacks = {}, ObserverFn observer = {});

  // The current state, a transition state while a callback runs. Not thread-safe: LifecycleNode serialises access.
  LifecycleState current() const;
  // Transitions that can be requested now (from a primary state).
  std::vector<LifecycleTransition> availableTransitions() const;

  // Requests a transition by lifecycle_msgs id (1..8) and runs it to a primary state.
  Outcome trigger(std::uint8_t transition_id);
  // Requests a transition by label ("configure", "activate", "shutdown", ...).
  Outcome trigger(const std::string& label);
  // An error outside any transition (a callback of the node threw): from unconfigured, inactive or active, moves to
  // errorprocessing and runs on_error (given the state it came from): success leads to unconfigured, else finalized.
  // The transition_event of the first step carries the transition_error id of the transition state the node entered
  // its state through (activating for active, configuring for inactive, cleaningup for unconfigured). Not accepted
  // when finalized or during a transition; `what` becomes the outcome's message.
  Outcome raiseError(const std::string& what);

 private:
  Outcome run(const LifecycleTransition& requested);
  // Runs on_error from errorprocessing and moves on by its result (the last step of run() and raiseError()).
  void processError(LifecycleStateId previous, Outcome* o);
  CallbackResult invoke(LifecycleStateId transition_state, LifecycleStateId previous, std::string* error_text);
  const LifecycleTransition& resultTransition(LifecycleStateId from, CallbackResult r) const;

  Callbacks callbacks_;
  ObserverFn observer_;
  LifecycleStateId state_ = LifecycleStateId::Unconfigured;
  bool in_transition_ = false;
};

}  // namespace ironflight::framework
