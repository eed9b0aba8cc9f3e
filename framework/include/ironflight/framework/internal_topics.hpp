// The framework's own topics: plumbing, not data.
#pragma once

#include <string>

namespace ironflight::framework {

// Every lockstep participant acknowledges each tick here (docs/architecture.md,
// "Lockstep"). About a third of a mission's messages: recordings leave it out
// unless asked (RecorderOptions::include_internal_topics).
inline constexpr const char* kLockstepAckTopic = "/lockstep/ack";

// Whether `topic` (absolute, as recorded) is one of the framework's own, left out of recordings by default.
inline bool isInternalTopic(const std::string& topic) { return topic == kLockstepAckTopic; }

}  // namespace ironflight::framework
