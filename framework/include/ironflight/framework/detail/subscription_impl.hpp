// Template bodies that need Fast DDS's SampleInfo.
#pragma once

#include <fastdds/dds/subscriber/SampleInfo.hpp>

namespace ironflight::framework {

template <class PubSubT>
bool Subscription<PubSubT>::accept(std::int64_t tag, Message& m) {
  if (held_.empty() && deliverable(tag)) {
    traceDelivery(&m, tag);
    deliver([&] { callback_(m); });
    return true;
  }
  if (held_.size() >= kMaxHeldSamples) {  // simulated time stopped: keep the newest
    held_.pop_front();
    countHeldDropped();
  }
  held_.emplace_back(tag, std::move(m));
  return false;
}

// Samples are handed on in arrival order; in a lockstep node only at /clock
// (mayTakeNow), and a sample published in the current tick (and every one
// behind it) waits for the next. Objects handed over in this process come
// before the reader's samples: a publisher turns from objects to DDS when a
// reader outside the process matches, so what reached the reader since is
// newer; turning back, its first object moves the reader's samples ahead of it.
template <class PubSubT>
bool Subscription<PubSubT>::execute() {
  if (paused() || !mayTakeNow()) return false;
  bool any = deliverHeldAndHandedOver();
  Message m;
  eprosima::fastdds::dds::SampleInfo info;
  while (takeRaw(&m, &info)) {
    if (!info.valid_data) continue;
    any = accept(lockstepTag(info), m) || any;
  }
  return any;
}

template <class PubSubT>
bool Subscription<PubSubT>::executeIntraProcess() {
  if (paused() || !mayTakeNow()) return false;
  return deliverHeldAndHandedOver();
}

template <class PubSubT>
bool Subscription<PubSubT>::deliverHeldAndHandedOver() {
  bool any = false;
  while (!held_.empty() && deliverable(held_.front().first)) {
    Message m = std::move(held_.front().second);
    const std::int64_t tag = held_.front().first;
    held_.pop_front();
    traceDelivery(&m, tag);
    deliver([&] { callback_(m); });
    any = true;
  }
  {
    std::lock_guard<std::mutex> lock(intra_mutex_);
    intra_.swap(taking_);
  }
  for (auto& [tag, m] : taking_) any = accept(tag, m) || any;
  taking_.clear();
  return any;
}

template <class PubSubT>
void Subscription<PubSubT>::takeIntraProcess(std::int64_t stamp_ns, const void* message, bool reader_first) {
  // Taken before the queue's lock: Fast DDS calls the listener (which drains the queue) holding the reader's lock.
  std::deque<std::pair<std::int64_t, Message>> from_reader;
  if (reader_first) {
    Message m;
    eprosima::fastdds::dds::SampleInfo info;
    while (takeRaw(&m, &info))
      if (info.valid_data) from_reader.emplace_back(lockstepTag(info), std::move(m));
  }
  {
    std::lock_guard<std::mutex> lock(intra_mutex_);
    for (auto& sample : from_reader) intra_.push_back(std::move(sample));
    while (intra_.size() >= intraProcessDepth()) intra_.pop_front();  // keep last, as the reader's history would
    intra_.emplace_back(intraProcessTag(stamp_ns), *static_cast<const Message*>(message));
  }
  signalArrival();
}

}  // namespace ironflight::framework
