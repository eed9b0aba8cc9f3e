#include "ironflight/framework/lifecycle_state_machine.hpp"

#include <gtest/gtest.h>

#include <map>
#include <stdexcept>
#include <tuple>

using namespace ironflight::framework;
using S = LifecycleStateId;

namespace {

enum class Behaviour { Success, Failure, Error, Throw };

// A machine whose callbacks return what the test says, and that records the
// transitions it was told about.
struct Harness {
  Behaviour main = Behaviour::Success;
  Behaviour on_error = Behaviour::Success;
  std::vector<LifecycleTransition> events;
  LifecycleStateMachine machine;

  static CallbackResult act(Behaviour b) {
    switch (b) {
      case Behaviour::Success: return CallbackResult::Success;
      case Behaviour::Failure: return CallbackResult::Failure;
      case Behaviour::Error: return CallbackResult::Error;
      case Behaviour::Throw: throw std::runtime_error("boom");
    }
    return CallbackResult::Error;
  }

  Harness()
      : machine(
            [this] {
              LifecycleStateMachine::Callbacks c;
              auto f = [this](LifecycleStateId) { return act(main); };
              c.on_configure = c.on_cleanup = c.on_activate = c.on_deactivate = c.on_shutdown = f;
              c.on_error = [this](LifecycleStateId) { return act(on_error); };
              return c;
            }(),
            [this](const LifecycleTransition& t) { events.push_back(t); }) {}

  void reach(S target) {
    const std::map<S, std::vector<std::uint8_t>> path = {
        {S::Unconfigured, {}}, {S::Inactive, {1}}, {S::Active, {1, 3}}, {S::Finalized, {5}}};
    for (auto id : path.at(target)) ASSERT_TRUE(machine.trigger(id).accepted);
    ASSERT_EQ(machine.current().id, target);
    events.clear();
  }
};

// Independent statement of the rules (ros2-wire.md / design.ros2.org).
std::optional<S> transitionState(S from, std::uint8_t id) {
  static const std::map<std::pair<S, std::uint8_t>, S> table = {
      {{S::Unconfigured, 1}, S::Configuring}, {{S::Unconfigured, 5}, S::ShuttingDown},
      {{S::Inactive, 2}, S::CleaningUp},      {{S::Inactive, 3}, S::Activating},
      {{S::Inactive, 6}, S::ShuttingDown},    {{S::Active, 4}, S::Deactivating},
      {{S::Active, 7}, S::ShuttingDown}};
  auto it = table.find({from, id});
  if (it == table.end()) return std::nullopt;
  return it->second;
}

S afterResult(S transition_state, S from, Behaviour main, Behaviour on_error) {
  if (main == Behaviour::Success) {
    switch (transition_state) {
      case S::Configuring: return S::Inactive;
      case S::CleaningUp: return S::Unconfigured;
      case S::Activating: return S::Active;
      case S::Deactivating: return S::Inactive;
      case S::ShuttingDown: return S::Finalized;
      default: break;
    }
  }
  if (main == Behaviour::Failure) {
    switch (transition_state) {
      case S::Configuring: return S::Unconfigured;
      case S::CleaningUp: return S::Inactive;
      case S::Activating: return S::Inactive;
      case S::Deactivating: return S::Active;
      case S::ShuttingDown: return S::Finalized;
      default: break;
    }
  }
  // error or exception: errorprocessing, then on_error decides.
  return on_error == Behaviour::Success ? S::Unconfigured : S::Finalized;
}

}  // namespace

TEST(LifecycleStateMachine, StartsUnconfigured) {
  LifecycleStateMachine m;
  EXPECT_EQ(m.current().id, S::Unconfigured);
  EXPECT_EQ(m.current().label, "unconfigured");
}

TEST(LifecycleStateMachine, EveryStateTransitionResultTriple) {
  const Behaviour all[] = {Behaviour::Success, Behaviour::Failure, Behaviour::Error, Behaviour::Throw};
  int checked = 0;
  for (S from : {S::Unconfigured, S::Inactive, S::Active, S::Finalized}) {
    for (int id = 0; id <= 16; ++id) {
      for (Behaviour main : all) {
        for (Behaviour on_error : all) {
          Harness h;
          h.reach(from);
          h.main = main;
          h.on_error = on_error;
          const auto outcome = h.machine.trigger(static_cast<std::uint8_t>(id));
          const auto ts = transitionState(from, static_cast<std::uint8_t>(id));
          SCOPED_TRACE(std::string("from ") + stateLabel(from) + " id " + std::to_string(id));
          if (!ts) {
            EXPECT_FALSE(outcome.accepted);
            EXPECT_FALSE(outcome.message.empty());
            EXPECT_EQ(h.machine.current().id, from);
            EXPECT_TRUE(h.events.empty());
            continue;
          }
          ASSERT_TRUE(outcome.accepted);
          const S expected = afterResult(*ts, from, main, on_error);
          EXPECT_EQ(outcome.final_state, expected);
          EXPECT_EQ(h.machine.current().id, expected);
          // Events: start -> transition state -> (errorprocessing ->) primary.
          const bool errored = main == Behaviour::Error || main == Behaviour::Throw;
          ASSERT_EQ(h.events.size(), errored ? 3u : 2u);
          EXPECT_EQ(h.events[0].start, from);
          EXPECT_EQ(h.events[0].goal, *ts);
          EXPECT_EQ(static_cast<int>(h.events[0].id), id);
          EXPECT_EQ(h.events.back().goal, expected);
          if (errored) {
            EXPECT_EQ(h.events[1].goal, S::ErrorProcessing);
          }
          if (main == Behaviour::Throw) {
            EXPECT_NE(outcome.message.find("boom"), std::string::npos);
          }
          ++checked;
        }
      }
    }
  }
  EXPECT_EQ(checked, 7 * 16);  // 7 valid (state, transition) pairs x 4 x 4 behaviours
}

TEST(LifecycleStateMachine, LabelsMatchRosAndShutdownSharesOneLabel) {
  LifecycleStateMachine m;
  auto avail = m.availableTransitions();
  ASSERT_EQ(avail.size(), 2u);
  EXPECT_EQ(avail[0].label, "configure");
  EXPECT_EQ(avail[1].label, "shutdown");
  EXPECT_TRUE(m.trigger("configure").accepted);
  EXPECT_EQ(m.current().id, S::Inactive);
  EXPECT_TRUE(m.trigger("shutdown").accepted);
  EXPECT_EQ(m.current().id, S::Finalized);
  EXPECT_TRUE(m.availableTransitions().empty());
  EXPECT_FALSE(m.trigger("configure").accepted);
  EXPECT_FALSE(m.trigger("no_such_label").accepted);
}

TEST(LifecycleStateMachine, GraphAndStatesAreComplete) {
  EXPECT_EQ(lifecycleTransitionGraph().size(), 25u);
  EXPECT_EQ(lifecycleStates().size(), 11u);
  for (const auto& t : lifecycleTransitionGraph()) {
    EXPECT_TRUE(isValidStateId(static_cast<std::uint8_t>(t.start)));
    EXPECT_TRUE(isValidStateId(static_cast<std::uint8_t>(t.goal)));
  }
  EXPECT_FALSE(isValidStateId(5));
  EXPECT_FALSE(isValidStateId(16));
}

TEST(LifecycleStateMachine, OnErrorReceivesTheStateTheTransitionStartedFrom) {
  S seen = S::Unknown;
  LifecycleStateMachine::Callbacks c;
  c.on_activate = [](S) { return CallbackResult::Error; };
  c.on_error = [&](S previous) {
    seen = previous;
    return CallbackResult::Success;
  };
  LifecycleStateMachine m(c);
  m.trigger(1);
  m.trigger(3);
  EXPECT_EQ(seen, S::Inactive);
  EXPECT_EQ(m.current().id, S::Unconfigured);
}

// An error outside any transition (a callback of the node threw): from each of
// unconfigured, inactive and active, errorprocessing, then on_error decides.
TEST(LifecycleStateMachine, RaiseErrorFromEveryLivePrimaryStateRunsOnErrorAndMovesOnByItsResult) {
  for (S from : {S::Unconfigured, S::Inactive, S::Active}) {
    for (Behaviour on_error : {Behaviour::Success, Behaviour::Failure, Behaviour::Error, Behaviour::Throw}) {
      SCOPED_TRACE(std::string(stateLabel(from)) + " on_error " + std::to_string(static_cast<int>(on_error)));
      Harness h;
      h.reach(from);
      h.on_error = on_error;
      const auto o = h.machine.raiseError("timer threw: boom");
      EXPECT_TRUE(o.accepted);
      EXPECT_EQ(o.result, CallbackResult::Error);
      const S expected = on_error == Behaviour::Success ? S::Unconfigured : S::Finalized;
      EXPECT_EQ(o.final_state, expected);
      EXPECT_EQ(h.machine.current().id, expected);
      EXPECT_EQ(o.message.rfind("timer threw: boom", 0), 0u) << o.message;
      ASSERT_EQ(h.events.size(), 2u);
      EXPECT_EQ(h.events[0].start, from);
      EXPECT_EQ(h.events[0].goal, S::ErrorProcessing);
      EXPECT_EQ(h.events[0].label, "transition_error");
      const LifecycleTransitionId id = from == S::Active     ? LifecycleTransitionId::OnActivateError
                                       : from == S::Inactive ? LifecycleTransitionId::OnConfigureError
                                                             : LifecycleTransitionId::OnCleanupError;
      EXPECT_EQ(h.events[0].id, id);
      EXPECT_EQ(h.events[1].start, S::ErrorProcessing);
      EXPECT_EQ(h.events[1].goal, expected);
    }
  }
}

TEST(LifecycleStateMachine, RaiseErrorIsRefusedWhenFinalizedAndOnErrorGetsThePreviousState) {
  Harness finalized;
  finalized.reach(S::Finalized);
  const auto refused = finalized.machine.raiseError("late");
  EXPECT_FALSE(refused.accepted);
  EXPECT_EQ(refused.final_state, S::Finalized);
  EXPECT_TRUE(finalized.events.empty());

  S seen = S::Unknown;
  LifecycleStateMachine::Callbacks c;
  c.on_error = [&](S previous) {
    seen = previous;
    return CallbackResult::Success;
  };
  LifecycleStateMachine m(c);
  m.trigger(1);
  m.trigger(3);
  m.raiseError("subscription threw");
  EXPECT_EQ(seen, S::Active);
  EXPECT_EQ(m.current().id, S::Unconfigured);
  // A node back in unconfigured is configured again as any other.
  EXPECT_EQ(m.trigger(1).final_state, S::Inactive);
}
