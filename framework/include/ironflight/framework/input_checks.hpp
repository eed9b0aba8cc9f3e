// Checks a component applies to what arrives from the wire, inside its
// subscription callbacks. A failed check throws InputRejected: the framework
// catches it (as any exception from a callback), counts the sample against
// the subscription and the node (Node::rejectedInputs, reported in every
// heartbeat) and logs it, rate limited; the component keeps the last good
// input, so a rejected sample ages like a missing one.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>

namespace ironflight::framework {

struct InputRejected : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Rejects the sample with `why` unless `ok`.
inline void requireInput(bool ok, const char* why) {
  if (!ok) throw InputRejected(why);
}

// Every value in [first, last) finite; `what` names the field.
template <class It>
void requireFinite(It first, It last, const char* what) {
  for (; first != last; ++first)
    if (!std::isfinite(static_cast<double>(*first))) throw InputRejected(std::string("non-finite ") + what);
}
// The same for one value.
inline void requireFinite(double v, const char* what) {
  if (!std::isfinite(v)) throw InputRejected(std::string("non-finite ") + what);
}

// An enumerated wire value no larger than the largest one the IDL defines.
inline void requireEnumAtMost(unsigned value, unsigned largest, const char* what) {
  if (value > largest)
    throw InputRejected(std::string(what) + " " + std::to_string(value) + " is not a defined value (largest " +
                        std::to_string(largest) + ")");
}

// A sequence no longer than a component can use.
inline void requireSizeAtMost(std::size_t size, std::size_t largest, const char* what) {
  if (size > largest)
    throw InputRejected(std::string(what) + " has " + std::to_string(size) + " elements, more than " +
                        std::to_string(largest));
}

// Stamps of one input stream: a sample older than the last one accepted (out
// of order, or replayed) or more than `max_ahead` seconds ahead of the node
// clock (a future stamp would look fresh for ever to an age check) is rejected.
class StampGate {
 public:
  // max_ahead [s]: how far ahead of the node clock a stamp may be.
  explicit StampGate(double max_ahead = 1.0) : max_ahead_(max_ahead) {}
  // Accepts `stamp` (a repeat of the last one included) or throws InputRejected; both in seconds on the node's clock.
  void check(double stamp, double now) {
    requireFinite(stamp, "stamp");
    if (stamp > now + max_ahead_)
      throw InputRejected("stamp " + std::to_string(stamp) + " s is ahead of the node clock " + std::to_string(now) +
                          " s by more than " + std::to_string(max_ahead_) + " s");
    if (stamp < last_)
      throw InputRejected("stamp " + std::to_string(stamp) + " s is older than the last accepted " +
                          std::to_string(last_) + " s");
    last_ = stamp;
  }
  // Forgets the last stamp, so that an older one passes again (a source that restarted, or time set back).
  void reset() { last_ = -std::numeric_limits<double>::infinity(); }

 private:
  double max_ahead_;
  double last_ = -std::numeric_limits<double>::infinity();
};

}  // namespace ironflight::framework
