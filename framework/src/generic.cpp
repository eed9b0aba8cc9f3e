#include "ironflight/framework/generic.hpp"

#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <cstring>

namespace ironflight::framework {

namespace rtps = eprosima::fastrtps::rtps;

SerializedPubSubType::SerializedPubSubType(const std::string& name) {
  setName(name.c_str());
  m_typeSize = 4096;  // preallocation hint; larger samples reallocate
  m_isGetKeyDefined = false;
}

bool SerializedPubSubType::serialize(void* data, rtps::SerializedPayload_t* payload) {
  auto* m = static_cast<SerializedMessage*>(data);
  if (m->data.size() < 4) return false;
  if (payload->max_size < m->data.size()) payload->reserve(static_cast<uint32_t>(m->data.size()));
  std::memcpy(payload->data, m->data.data(), m->data.size());
  payload->length = static_cast<uint32_t>(m->data.size());
  payload->encapsulation = m->data[1] == 1 ? CDR_LE : CDR_BE;
  return true;
}

bool SerializedPubSubType::deserialize(rtps::SerializedPayload_t* payload, void* data) {
  auto* m = static_cast<SerializedMessage*>(data);
  m->data.assign(payload->data, payload->data + payload->length);
  return true;
}

std::function<uint32_t()> SerializedPubSubType::getSerializedSizeProvider(void* data) {
  return [data] { return static_cast<uint32_t>(static_cast<SerializedMessage*>(data)->data.size()); };
}

void* SerializedPubSubType::createData() { return new SerializedMessage(); }
void SerializedPubSubType::deleteData(void* data) { delete static_cast<SerializedMessage*>(data); }

GenericSubscription::GenericSubscription(Node& node, const std::string& topic, const std::string& type,
                                         const QosProfile& qos, Callback cb)
    : SubscriptionBase(node, topic, std::make_unique<SerializedPubSubType>(type), qos), callback_(std::move(cb)) {}

bool GenericSubscription::execute() {
  if (paused()) return false;
  // Handed over before what is in the reader (Subscription::execute says why).
  bool any = executeIntraProcess();
  SerializedMessage m;
  eprosima::fastdds::dds::SampleInfo info;
  while (takeRaw(&m, &info)) {
    if (!info.valid_data) continue;
    m.source_timestamp_ns = info.source_timestamp.to_ns();
    deliver([&] { callback_(m); });
    any = true;
  }
  return any;
}

bool GenericSubscription::executeIntraProcess() {
  if (paused()) return false;
  {
    std::lock_guard<std::mutex> lock(intra_mutex_);
    intra_.swap(taking_);
  }
  bool any = false;
  for (auto& m : taking_) {
    deliver([&] { callback_(m); });
    any = true;
  }
  taking_.clear();
  return any;
}

void GenericSubscription::takeIntraProcess(std::int64_t, const void* message, bool reader_first) {
  // Taken before the queue's lock (Subscription::takeIntraProcess says why).
  std::deque<SerializedMessage> from_reader;
  if (reader_first) {
    SerializedMessage m;
    eprosima::fastdds::dds::SampleInfo info;
    while (takeRaw(&m, &info)) {
      if (!info.valid_data) continue;
      m.source_timestamp_ns = info.source_timestamp.to_ns();
      from_reader.push_back(std::move(m));
    }
  }
  {
    std::lock_guard<std::mutex> lock(intra_mutex_);
    for (auto& m : from_reader) intra_.push_back(std::move(m));
    while (intra_.size() >= intraProcessDepth()) intra_.pop_front();  // keep last, as the reader's history would
    intra_.push_back(*static_cast<const SerializedMessage*>(message));
  }
  signalArrival();
}

GenericPublisher::GenericPublisher(Node& node, const std::string& topic, const std::string& type, const QosProfile& qos)
    : PublisherBase(node, topic, std::make_unique<SerializedPubSubType>(type), qos) {}

bool GenericPublisher::publish(const SerializedMessage& m) {
  return enabled() && writeRaw(const_cast<SerializedMessage*>(&m));
}

GenericClient::GenericClient(Node& node, const std::string& service, const std::string& request_type,
                             const std::string& response_type, const QosProfile& qos)
    : ClientBase(node, service, std::make_unique<SerializedPubSubType>(request_type),
                 std::make_unique<SerializedPubSubType>(response_type), qos) {}

std::optional<SerializedMessage> GenericClient::call(const SerializedMessage& request,
                                                     std::chrono::nanoseconds timeout) {
  std::shared_future<SerializedMessage> reply;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::int64_t seq = sendRequest(const_cast<SerializedMessage*>(&request));
    if (seq < 0) return std::nullopt;
    reply = pending_[seq].get_future().share();
  }
  if (reply.wait_for(timeout) != std::future_status::ready) return std::nullopt;
  return reply.get();
}

bool GenericClient::execute() {
  bool any = false;
  SerializedMessage m;
  std::int64_t seq;
  while ((seq = takeReply(&m)) >= 0) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = pending_.find(seq);
    if (it != pending_.end()) {
      it->second.set_value(m);
      pending_.erase(it);
    }
    any = true;
  }
  return any;
}

std::shared_ptr<GenericClient> createGenericClient(Node& node, const std::string& service,
                                                   const std::string& request_type, const std::string& response_type,
                                                   const QosProfile& qos) {
  auto c = std::make_shared<GenericClient>(node, service, request_type, response_type, qos);
  node.adopt(c);
  c->start(c);
  return c;
}

std::shared_ptr<GenericSubscription> createGenericSubscription(Node& node, const std::string& topic,
                                                               const std::string& type, const QosProfile& qos,
                                                               GenericSubscription::Callback cb) {
  auto s = std::make_shared<GenericSubscription>(node, topic, type, qos, std::move(cb));
  node.adopt(s);
  s->start(s);
  return s;
}

}  // namespace ironflight::framework
