// Template bodies that need Fast DDS's SampleInfo.
#pragma once

#include <fastdds/dds/subscriber/SampleInfo.hpp>

namespace ironflight::framework {

// Samples are handed on in arrival order; in a lockstep node only at /clock
// (mayTakeNow), and a sample published in the current tick (and every one
// behind it) waits for the next.
template <class PubSubT>
bool Subscription<PubSubT>::execute() {
  if (paused() || !mayTakeNow()) return false;
  bool any = false;
  while (!held_.empty() && deliverable(held_.front().first)) {
    Message m = std::move(held_.front().second);
    const std::int64_t tag = held_.front().first;
    held_.pop_front();
    traceDelivery(&m, tag);
    deliver([&] { callback_(m); });
    any = true;
  }
  Message m;
  eprosima::fastdds::dds::SampleInfo info;
  while (takeRaw(&m, &info)) {
    if (!info.valid_data) continue;
    const std::int64_t tag = lockstepTag(info);
    if (held_.empty() && deliverable(tag)) {
      traceDelivery(&m, tag);
      deliver([&] { callback_(m); });
      any = true;
      continue;
    }
    if (held_.size() >= kMaxHeldSamples) {  // simulated time stopped: keep the newest
      held_.pop_front();
      countHeldDropped();
    }
    held_.emplace_back(tag, m);
  }
  return any;
}

}  // namespace ironflight::framework
