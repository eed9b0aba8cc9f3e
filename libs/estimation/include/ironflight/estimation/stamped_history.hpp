// A short history of time-stamped samples, for a component that caches its
// inputs in callbacks and fuses them on its own timer (the thrust estimator).
// Two queries: the newest sample at or before a stamp within a maximum age
// (pairing a sample of one sensor with another's of the same instant), and
// the newest sample stamped before now, consumed with the older ones. Taking
// only samples stamped strictly before now makes a lockstep tick's result
// independent of whether the samples of that same tick arrived before or
// after its timer ran (docs/architecture.md "Lockstep").
// Samples are kept in arrival order; the queries assume the caller refuses
// out-of-order stamps (framework::StampGate), see latestBefore.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <utility>

namespace ironflight::estimation {

template <class T>
class StampedHistory {
 public:
  static constexpr std::size_t kCapacity = 64;  // add() drops the oldest sample beyond this

  // Appends a sample; a full history first drops its oldest arrival.
  void add(std::int64_t stamp_ns, const T& value) {
    if (entries_.size() >= kCapacity) entries_.pop_front();
    entries_.emplace_back(stamp_ns, value);
  }
  // The newest value stamped at or before stamp_ns and at most max_age_ns
  // older, if any; of equal stamps the first arrived. Removes nothing.
  std::optional<T> atOrBefore(std::int64_t stamp_ns, std::int64_t max_age_ns) const {
    const auto* best = static_cast<const std::pair<std::int64_t, T>*>(nullptr);
    for (const auto& e : entries_)
      if (e.first <= stamp_ns && (!best || e.first > best->first)) best = &e;
    if (!best || stamp_ns - best->first > max_age_ns) return std::nullopt;
    return best->second;
  }
  // The newest value stamped before now_ns, if any; it and older ones are
  // removed (the caller keeps the current value). Walks from the oldest
  // arrival and stops at the first one stamped at or after now_ns, so with
  // stamps out of arrival order it is the last of that leading run.
  std::optional<T> latestBefore(std::int64_t now_ns) {
    std::optional<T> found;
    while (!entries_.empty() && entries_.front().first < now_ns) {
      found = entries_.front().second;
      entries_.pop_front();
    }
    return found;
  }
  // Removes every sample.
  void clear() { entries_.clear(); }
  // How many samples are held.
  std::size_t size() const { return entries_.size(); }

 private:
  std::deque<std::pair<std::int64_t, T>> entries_;  // in arrival order
};

}  // namespace ironflight::estimation
