#include "ironflight/framework/qos.hpp"

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace ironflight::framework {

namespace dds = eprosima::fastdds::dds;

namespace {
eprosima::fastrtps::Duration_t toDuration(std::chrono::nanoseconds ns) {
  if (ns.count() <= 0) return eprosima::fastrtps::c_TimeInfinite;
  const auto s = std::chrono::duration_cast<std::chrono::seconds>(ns);
  return eprosima::fastrtps::Duration_t(static_cast<int32_t>(s.count()), static_cast<uint32_t>((ns - s).count()));
}

// The policies DataWriterQos and DataReaderQos share, filled the same way.
template <class Q>
void fillCommon(const QosProfile& p, Q* q) {
  q->history().kind =
      p.history == QosProfile::History::KeepLast ? dds::KEEP_LAST_HISTORY_QOS : dds::KEEP_ALL_HISTORY_QOS;
  q->history().depth = p.history == QosProfile::History::KeepLast ? static_cast<int32_t>(p.depth) : 1;
  q->durability().kind = p.durability == QosProfile::Durability::TransientLocal ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                                                : dds::VOLATILE_DURABILITY_QOS;
  q->deadline().period = toDuration(p.deadline);
  q->lifespan().duration = toDuration(p.lifespan);
  q->liveliness().kind = p.liveliness == QosProfile::Liveliness::Automatic ? dds::AUTOMATIC_LIVELINESS_QOS
                                                                           : dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  q->liveliness().lease_duration = toDuration(p.liveliness_lease);
  // rmw_fastrtps: variable-size types need realloc-able preallocation.
  q->endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
}
}  // namespace

void toFastDds(const QosProfile& p, dds::DataWriterQos* q) {
  fillCommon(p, q);
  q->reliability().kind = p.reliability == QosProfile::Reliability::Reliable ? dds::RELIABLE_RELIABILITY_QOS
                                                                             : dds::BEST_EFFORT_RELIABILITY_QOS;
  // Synchronous publication, rmw_fastrtps' default since Iron: lower latency,
  // and a sample is on its way when publish() returns (lockstep relies on it).
  q->publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  q->data_sharing().off();
}

void toFastDds(const QosProfile& p, dds::DataReaderQos* q) {
  fillCommon(p, q);
  q->reliability().kind = p.reliability == QosProfile::Reliability::Reliable ? dds::RELIABLE_RELIABILITY_QOS
                                                                             : dds::BEST_EFFORT_RELIABILITY_QOS;
  q->data_sharing().off();
}

}  // namespace ironflight::framework
