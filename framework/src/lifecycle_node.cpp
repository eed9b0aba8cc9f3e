#include "ironflight/framework/lifecycle_node.hpp"

#include <atomic>
#include <ironflight_msgs/msg/HeartbeatPubSubTypes.h>
#include <lifecycle_msgs/msg/TransitionEventPubSubTypes.h>
#include <lifecycle_msgs/srv/ChangeStatePubSubTypes.h>
#include <lifecycle_msgs/srv/GetAvailableStatesPubSubTypes.h>
#include <lifecycle_msgs/srv/GetAvailableTransitionsPubSubTypes.h>
#include <lifecycle_msgs/srv/GetStatePubSubTypes.h>

#include <mutex>
#include <unordered_set>

namespace ironflight::framework {

namespace lm = lifecycle_msgs;

namespace {
lm::msg::State toMsg(LifecycleStateId id) {
  lm::msg::State s;
  s.id(static_cast<std::uint8_t>(id));
  s.label(stateLabel(id));
  return s;
}
lm::msg::TransitionDescription toMsg(const LifecycleTransition& t) {
  lm::msg::TransitionDescription d;
  d.transition().id(static_cast<std::uint8_t>(t.id));
  d.transition().label(t.label);
  d.start_state(toMsg(t.start));
  d.goal_state(toMsg(t.goal));
  return d;
}
// Work queued on the node's executor (error processing after a callback threw).
class QueuedTask : public Executable {
 public:
  explicit QueuedTask(std::function<void()> run) : run_(std::move(run)) {}
  bool execute() override {
    run_();
    return true;
  }

 private:
  std::function<void()> run_;
};
}  // namespace

struct LifecycleNode::Impl {
  std::unique_ptr<LifecycleStateMachine> machine;
  mutable std::recursive_mutex mutex;  // one transition at a time
  std::string last_error;
  std::vector<std::weak_ptr<PublisherBase>> managed;
  std::shared_ptr<Publisher<lm::msg::TransitionEventPubSubType>> events;
  std::vector<std::shared_ptr<Executable>> services;
  std::shared_ptr<Publisher<ironflight_msgs::msg::HeartbeatPubSubType>> heartbeat;
  std::shared_ptr<Timer> heartbeat_timer;
  std::shared_ptr<Timer> sim_heartbeat_timer;        // null unless the node is on simulated time
  std::atomic<std::uint64_t> heartbeat_sequence{0};  // the wall timer and transitions publish
  std::shared_ptr<Executable> error_task;            // runs raiseError from the executor
  std::atomic<bool> error_pending{false};
  std::mutex pending_mutex;  // not `mutex`: a Middleware-thread callback must not wait for a transition
  std::string pending_error;

  // Timers, subscriptions, services and clients created while on_configure ran (weakly: a component may release one
  // itself), released with the configuration.
  std::vector<std::weak_ptr<Executable>> configured;

  void setManaged(bool on) {
    for (auto& w : managed)
      if (auto p = w.lock()) p->setEnabled(on);
  }
  // Records what the node holds now and did not hold `before` (the snapshot taken as on_configure started).
  void rememberConfigured(Node& node, const Node::ExecutableList& before) {
    std::unordered_set<const Executable*> old;
    for (const auto& e : before) old.insert(e.get());
    for (const auto& e : *node.executables())
      if (!old.count(e.get())) configured.push_back(e);
  }
  // Lets go of what on_configure created (Node::release): the next configure's are the only ones. A timer is also
  // cancelled, so that an executor pass still holding the previous snapshot does not run it.
  void releaseConfigured(Node& node) {
    for (const auto& w : configured) {
      const auto e = w.lock();
      if (!e) continue;
      if (auto* t = dynamic_cast<Timer*>(e.get())) t->cancel();
      node.release(e);
    }
    configured.clear();
  }
  // Releases the configuration when the hook returns or throws (error processing and shutdown end unconfigured or
  // finalized whatever the hook's result).
  struct ReleaseOnExit {
    Impl& impl;
    Node& node;
    ~ReleaseOnExit() { impl.releaseConfigured(node); }
  };
};

void LifecycleNode::publishHeartbeat(LifecycleStateId state) {
  if (!impl_->heartbeat) return;  // a transition before the publisher exists
  ironflight_msgs::msg::Heartbeat h;
  const std::int64_t now = clock().nowNs();
  h.header().stamp().sec(static_cast<std::int32_t>(now / 1000000000));
  h.header().stamp().nanosec(static_cast<std::uint32_t>(now % 1000000000));
  h.node_name(fullyQualifiedName());
  h.lifecycle_state_id(static_cast<std::uint8_t>(state));
  h.sequence_number(++impl_->heartbeat_sequence);
  h.rejected_inputs(rejectedInputs());
  impl_->heartbeat->publish(h);
}

LifecycleNode::LifecycleNode(Context& context, const std::string& name, const NodeOptions& options)
    : Node(context, name, options), impl_(std::make_unique<Impl>()) {
  LifecycleStateMachine::Callbacks cb;
  cb.on_configure = [this](LifecycleStateId s) {
    const auto before = executables();
    CallbackResult r = CallbackResult::Error;
    try {
      r = on_configure(s);
    } catch (...) {
      impl_->rememberConfigured(*this, *before);  // released by on_error's wrapper
      throw;
    }
    impl_->rememberConfigured(*this, *before);
    if (r == CallbackResult::Failure) impl_->releaseConfigured(*this);  // back to unconfigured
    return r;
  };
  cb.on_cleanup = [this](LifecycleStateId s) {
    const auto r = on_cleanup(s);
    if (r == CallbackResult::Success) impl_->releaseConfigured(*this);
    return r;
  };
  cb.on_activate = [this](LifecycleStateId s) {
    const auto r = on_activate(s);
    if (r == CallbackResult::Success) impl_->setManaged(true);
    return r;
  };
  cb.on_deactivate = [this](LifecycleStateId s) {
    const auto r = on_deactivate(s);
    if (r == CallbackResult::Success) impl_->setManaged(false);
    return r;
  };
  cb.on_shutdown = [this](LifecycleStateId s) {
    impl_->setManaged(false);
    const Impl::ReleaseOnExit release{*impl_, *this};
    return on_shutdown(s);
  };
  cb.on_error = [this](LifecycleStateId s) {
    impl_->setManaged(false);
    const Impl::ReleaseOnExit release{*impl_, *this};
    return on_error(s);
  };
  // The event publisher is created before the observer can fire, and it is
  // not managed: transition events are published in every state.
  impl_->events = std::make_shared<Publisher<lm::msg::TransitionEventPubSubType>>(*this, "~/transition_event",
                                                                                  QosProfile::defaults());
  keepPublisher(impl_->events);
  impl_->error_task = std::make_shared<QueuedTask>([this] {
    LifecycleStateMachine::Outcome o;
    {
      std::string what;
      {
        std::lock_guard<std::mutex> pending(impl_->pending_mutex);
        what = impl_->pending_error;
      }
      std::lock_guard<std::recursive_mutex> lock(impl_->mutex);
      o = impl_->machine->raiseError(what);
      if (o.accepted) impl_->last_error = o.message;
    }
    impl_->error_pending = false;
    if (!o.accepted) {
      logger().error() << "error processing not run: " << o.message;
    } else if (o.final_state == LifecycleStateId::Unconfigured) {
      logger().error() << "error processing done (on_error succeeded): unconfigured";
    } else {
      logger().error() << "error processing done (on_error failed): " << stateLabel(o.final_state);
    }
  });
  impl_->machine = std::make_unique<LifecycleStateMachine>(cb, [this](const LifecycleTransition& t) {
    lm::msg::TransitionEvent e;
    e.timestamp(static_cast<std::uint64_t>(clock().nowNs()));
    e.transition().id(static_cast<std::uint8_t>(t.id));
    e.transition().label(t.label);
    e.start_state(toMsg(t.start));
    e.goal_state(toMsg(t.goal));
    impl_->events->publish(e);
    // A state change is heard at once, not up to a heartbeat period later
    // (in lockstep, at a wall-time-dependent tick): jet control reads the
    // supervisor's state from it.
    publishHeartbeat(t.goal);
  });

  // Heartbeat (the bond the lifecycle manager and the supervisor watch): on
  // the wall clock, in every state, so a dead process is noticed even when
  // simulated time stands still; and on every state change.
  impl_->heartbeat = std::make_shared<Publisher<ironflight_msgs::msg::HeartbeatPubSubType>>(
      *this, "/heartbeat", QosProfile::defaults().bestEffort());
  keepPublisher(impl_->heartbeat);
  impl_->heartbeat_timer =
      createWallTimer(std::chrono::milliseconds(100), [this] { publishHeartbeat(currentState().id); });
  // On simulated time also every 100 ms of it: watchdogs on simulated time (the
  // supervisor's node_heartbeat rule) then see a beat every 0.1 s at any
  // real-time factor (the wall beats alone come 0.5 s of simulated time apart at
  // five times real time), at the same ticks in every lockstep run.
  if (clock().isSimulated())
    impl_->sim_heartbeat_timer =
        createTimer(std::chrono::milliseconds(100), [this] { publishHeartbeat(currentState().id); });

  impl_->services.push_back(
      createService<lm::srv::ChangeState_RequestPubSubType, lm::srv::ChangeState_ResponsePubSubType>(
          "~/change_state", [this](const lm::srv::ChangeState_Request& req, lm::srv::ChangeState_Response& resp) {
            // As rclcpp: a label is used when the id is 0 (create) and a label is given.
            LifecycleStateMachine::Outcome o = (req.transition().id() == 0 && !req.transition().label().empty())
                                                   ? trigger(req.transition().label())
                                                   : trigger(req.transition().id());
            resp.success(o.accepted && o.result == CallbackResult::Success);
          }));
  impl_->services.push_back(createService<lm::srv::GetState_RequestPubSubType, lm::srv::GetState_ResponsePubSubType>(
      "~/get_state", [this](const lm::srv::GetState_Request&, lm::srv::GetState_Response& resp) {
        resp.current_state(toMsg(currentState().id));
      }));
  impl_->services.push_back(
      createService<lm::srv::GetAvailableStates_RequestPubSubType, lm::srv::GetAvailableStates_ResponsePubSubType>(
          "~/get_available_states",
          [](const lm::srv::GetAvailableStates_Request&, lm::srv::GetAvailableStates_Response& resp) {
            for (const auto& s : lifecycleStates()) resp.available_states().push_back(toMsg(s.id));
          }));
  using GatReq = lm::srv::GetAvailableTransitions_RequestPubSubType;
  using GatResp = lm::srv::GetAvailableTransitions_ResponsePubSubType;
  impl_->services.push_back(createService<GatReq, GatResp>(
      "~/get_available_transitions",
      [this](const lm::srv::GetAvailableTransitions_Request&, lm::srv::GetAvailableTransitions_Response& resp) {
        std::lock_guard<std::recursive_mutex> lock(impl_->mutex);
        for (const auto& t : impl_->machine->availableTransitions()) resp.available_transitions().push_back(toMsg(t));
      }));
  impl_->services.push_back(createService<GatReq, GatResp>(
      "~/get_transition_graph",
      [](const lm::srv::GetAvailableTransitions_Request&, lm::srv::GetAvailableTransitions_Response& resp) {
        for (const auto& t : lifecycleTransitionGraph()) resp.available_transitions().push_back(toMsg(t));
      }));
}

LifecycleNode::~LifecycleNode() = default;

LifecycleState LifecycleNode::currentState() const {
  std::lock_guard<std::recursive_mutex> lock(impl_->mutex);
  return impl_->machine->current();
}

LifecycleStateMachine::Outcome LifecycleNode::trigger(std::uint8_t id) {
  std::lock_guard<std::recursive_mutex> lock(impl_->mutex);
  auto o = impl_->machine->trigger(id);
  if (!o.message.empty()) impl_->last_error = o.message;
  return o;
}

LifecycleStateMachine::Outcome LifecycleNode::trigger(const std::string& label) {
  std::lock_guard<std::recursive_mutex> lock(impl_->mutex);
  auto o = impl_->machine->trigger(label);
  if (!o.message.empty()) impl_->last_error = o.message;
  return o;
}

LifecycleStateMachine::Outcome LifecycleNode::shutdown() { return trigger("shutdown"); }

ParameterSetResult LifecycleNode::onSetParameter(const std::string&, const YAML::Node&) {
  if (currentState().id == LifecycleStateId::Active)
    return {false, "read on configure: deactivate and clean up, or set it before configure"};
  return {};
}

void LifecycleNode::onCallbackException(CallbackKind, const std::string& where, const std::string& what) {
  // No state lookup here: it waits for a transition in progress, which may be waiting for this very callback (a
  // Middleware-thread subscription whose reader the transition deletes). The queued task checks the state.
  const std::string text = where + " threw: " + what;
  if (impl_->error_pending.exchange(true)) {
    logger().error() << text << " (error processing already pending)";
    return;
  }
  logger().error() << text << "; error processing follows";
  {
    std::lock_guard<std::mutex> lock(impl_->pending_mutex);
    impl_->pending_error = text;
  }
  queue().push(impl_->error_task);
}

std::string LifecycleNode::lastError() const {
  std::lock_guard<std::recursive_mutex> lock(impl_->mutex);
  return impl_->last_error;
}

void LifecycleNode::setError(const std::string& message) {
  std::lock_guard<std::recursive_mutex> lock(impl_->mutex);
  impl_->last_error = message;
}

void LifecycleNode::registerPublisher(const std::shared_ptr<PublisherBase>& p) {
  keepPublisher(p);
  p->setEnabled(currentState().id == LifecycleStateId::Active);
  std::lock_guard<std::recursive_mutex> lock(impl_->mutex);
  impl_->managed.push_back(p);
}

}  // namespace ironflight::framework
