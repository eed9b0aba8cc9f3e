#include "ironflight/framework/lifecycle_state_machine.hpp"

#include <stdexcept>

namespace ironflight::framework {

using S = LifecycleStateId;
using T = LifecycleTransitionId;

const char* stateLabel(LifecycleStateId id) {
  switch (id) {
    case S::Unknown: return "unknown";
    case S::Unconfigured: return "unconfigured";
    case S::Inactive: return "inactive";
    case S::Active: return "active";
    case S::Finalized: return "finalized";
    case S::Configuring: return "configuring";
    case S::CleaningUp: return "cleaningup";
    case S::ShuttingDown: return "shuttingdown";
    case S::Activating: return "activating";
    case S::Deactivating: return "deactivating";
    case S::ErrorProcessing: return "errorprocessing";
  }
  return "unknown";
}

bool isPrimaryState(LifecycleStateId id) {
  return id == S::Unconfigured || id == S::Inactive || id == S::Active || id == S::Finalized;
}

bool isValidStateId(std::uint8_t id) { return id <= 4 || (id >= 10 && id <= 15); }

const std::vector<LifecycleTransition>& lifecycleTransitionGraph() {
  // Order and labels as rcl_lifecycle's default state machine registers them.
  static const std::vector<LifecycleTransition> graph = {
      {T::Configure, "configure", S::Unconfigured, S::Configuring},
      {T::OnConfigureSuccess, "transition_success", S::Configuring, S::Inactive},
      {T::OnConfigureFailure, "transition_failure", S::Configuring, S::Unconfigured},
      {T::OnConfigureError, "transition_error", S::Configuring, S::ErrorProcessing},
      {T::Cleanup, "cleanup", S::Inactive, S::CleaningUp},
      {T::OnCleanupSuccess, "transition_success", S::CleaningUp, S::Unconfigured},
      {T::OnCleanupFailure, "transition_failure", S::CleaningUp, S::Inactive},
      {T::OnCleanupError, "transition_error", S::CleaningUp, S::ErrorProcessing},
      {T::Activate, "activate", S::Inactive, S::Activating},
      {T::OnActivateSuccess, "transition_success", S::Activating, S::Active},
      {T::OnActivateFailure, "transition_failure", S::Activating, S::Inactive},
      {T::OnActivateError, "transition_error", S::Activating, S::ErrorProcessing},
      {T::Deactivate, "deactivate", S::Active, S::Deactivating},
      {T::OnDeactivateSuccess, "transition_success", S::Deactivating, S::Inactive},
      {T::OnDeactivateFailure, "transition_failure", S::Deactivating, S::Active},
      {T::OnDeactivateError, "transition_error", S::Deactivating, S::ErrorProcessing},
      {T::UnconfiguredShutdown, "shutdown", S::Unconfigured, S::ShuttingDown},
      {T::InactiveShutdown, "shutdown", S::Inactive, S::ShuttingDown},
      {T::ActiveShutdown, "shutdown", S::Active, S::ShuttingDown},
      {T::OnShutdownSuccess, "transition_success", S::ShuttingDown, S::Finalized},
      {T::OnShutdownFailure, "transition_failure", S::ShuttingDown, S::Finalized},
      {T::OnShutdownError, "transition_error", S::ShuttingDown, S::ErrorProcessing},
      {T::OnErrorSuccess, "transition_success", S::ErrorProcessing, S::Unconfigured},
      {T::OnErrorFailure, "transition_failure", S::ErrorProcessing, S::Finalized},
      {T::OnErrorError, "transition_error", S::ErrorProcessing, S::Finalized},
  };
  return graph;
}

std::vector<LifecycleState> lifecycleStates() {
  std::vector<LifecycleState> out;
  for (S id : {S::Unknown, S::Unconfigured, S::Inactive, S::Active, S::Finalized, S::Configuring, S::CleaningUp,
               S::ShuttingDown, S::Activating, S::Deactivating, S::ErrorProcessing}) {
    out.push_back({id, stateLabel(id)});
  }
  return out;
}

LifecycleStateMachine::LifecycleStateMachine(Callbacks callbacks, ObserverFn observer)
    : callbacks_(std::move(callbacks)), observer_(std::move(observer)) {}

LifecycleState LifecycleStateMachine::current() const { return {state_, stateLabel(state_)}; }

std::vector<LifecycleTransition> LifecycleStateMachine::availableTransitions() const {
  std::vector<LifecycleTransition> out;
  if (!isPrimaryState(state_)) return out;
  for (const auto& t : lifecycleTransitionGraph()) {
    if (t.start == state_) out.push_back(t);
  }
  return out;
}

LifecycleStateMachine::Outcome LifecycleStateMachine::trigger(std::uint8_t transition_id) {
  for (const auto& t : availableTransitions()) {
    if (static_cast<std::uint8_t>(t.id) == transition_id) return run(t);
  }
  Outcome o;
  o.final_state = state_;
  o.message =
      "transition id " + std::to_string(transition_id) + " is not available in state '" + stateLabel(state_) + "'";
  return o;
}

LifecycleStateMachine::Outcome LifecycleStateMachine::trigger(const std::string& label) {
  for (const auto& t : availableTransitions()) {
    if (t.label == label) return run(t);
  }
  Outcome o;
  o.final_state = state_;
  o.message = "transition '" + label + "' is not available in state '" + stateLabel(state_) + "'";
  return o;
}

const LifecycleTransition& LifecycleStateMachine::resultTransition(LifecycleStateId from, CallbackResult r) const {
  const char* label = r == CallbackResult::Success   ? "transition_success"
                      : r == CallbackResult::Failure ? "transition_failure"
                                                     : "transition_error";
  for (const auto& t : lifecycleTransitionGraph()) {
    if (t.start == from && t.label == label) return t;
  }
  throw std::logic_error("lifecycle graph has no result transition");  // unreachable
}

CallbackResult LifecycleStateMachine::invoke(LifecycleStateId transition_state, LifecycleStateId previous,
                                             std::string* error_text) {
  const std::function<CallbackResult(LifecycleStateId)>* cb = nullptr;
  switch (transition_state) {
    case S::Configuring: cb = &callbacks_.on_configure; break;
    case S::CleaningUp: cb = &callbacks_.on_cleanup; break;
    case S::Activating: cb = &callbacks_.on_activate; break;
    case S::Deactivating: cb = &callbacks_.on_deactivate; break;
    case S::ShuttingDown: cb = &callbacks_.on_shutdown; break;
    case S::ErrorProcessing: cb = &callbacks_.on_error; break;
    default: return CallbackResult::Error;
  }
  if (!*cb) return CallbackResult::Success;
  try {
    return (*cb)(previous);
  } catch (const std::exception& e) {
    *error_text = std::string("callback threw: ") + e.what();
  } catch (...) {
    *error_text = "callback threw a non-std exception";
  }
  return CallbackResult::Error;
}

LifecycleStateMachine::Outcome LifecycleStateMachine::run(const LifecycleTransition& requested) {
  Outcome o;
  if (in_transition_) {
    o.final_state = state_;
    o.message = "a transition is already in progress";
    return o;
  }
  in_transition_ = true;
  o.accepted = true;
  const LifecycleStateId previous = state_;
  state_ = requested.goal;
  if (observer_) observer_(requested);

  CallbackResult r = invoke(state_, previous, &o.message);
  o.result = r;
  const LifecycleTransition* next = &resultTransition(state_, r);
  state_ = next->goal;
  if (observer_) observer_(*next);

  if (state_ == S::ErrorProcessing) processError(previous, &o);
  o.final_state = state_;
  in_transition_ = false;
  return o;
}

void LifecycleStateMachine::processError(LifecycleStateId previous, Outcome* o) {
  std::string error_text;
  const CallbackResult er = invoke(S::ErrorProcessing, previous, &error_text);
  if (!error_text.empty()) o->message += (o->message.empty() ? "" : "; on_error: ") + error_text;
  const LifecycleTransition& next = resultTransition(S::ErrorProcessing, er);
  state_ = next.goal;
  if (observer_) observer_(next);
}

LifecycleStateMachine::Outcome LifecycleStateMachine::raiseError(const std::string& what) {
  Outcome o;
  o.final_state = state_;
  if (in_transition_ || !isPrimaryState(state_) || state_ == S::Finalized) {
    o.message = std::string("no error processing in state '") + stateLabel(state_) + "'";
    return o;
  }
  in_transition_ = true;
  o.accepted = true;
  o.result = CallbackResult::Error;
  o.message = what;
  const LifecycleStateId previous = state_;
  // rcl_lifecycle has no transition from a primary state into errorprocessing: the event names the error transition
  // of the transition state the node entered its state through.
  const T id = previous == S::Active     ? T::OnActivateError
               : previous == S::Inactive ? T::OnConfigureError
                                         : T::OnCleanupError;
  const LifecycleTransition into{id, "transition_error", previous, S::ErrorProcessing};
  state_ = S::ErrorProcessing;
  if (observer_) observer_(into);
  processError(previous, &o);
  o.final_state = state_;
  in_transition_ = false;
  return o;
}

}  // namespace ironflight::framework
