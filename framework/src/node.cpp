#include "ironflight/framework/node.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastrtps/rtps/common/WriteParams.h>

#include <ironflight_msgs/msg/HeartbeatPubSubTypes.h>
#include <rcl_interfaces/msg/LogPubSubTypes.h>
#include <rosgraph_msgs/msg/ClockPubSubTypes.h>

#include "checked_type.hpp"
#include "dds_guid.hpp"
#include "ironflight/framework/generic.hpp"
#include "ironflight/framework/internal_topics.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <condition_variable>
#include <cstring>
#include <set>
#include <thread>

namespace ironflight::framework {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

using detail::gidOf;
using detail::guidOf;

namespace {
std::int64_t toInt64(const rtps::SequenceNumber_t& s) { return (static_cast<std::int64_t>(s.high) << 32) | s.low; }
rtps::SequenceNumber_t fromInt64(std::int64_t v) {
  return rtps::SequenceNumber_t(static_cast<int32_t>(v >> 32), static_cast<uint32_t>(v & 0xffffffff));
}
}  // namespace

// ---- clock -------------------------------------------------------------------

void SimTime::set(std::int64_t ns) {
  now_ns_ = ns;
  started_ = true;
  std::vector<std::shared_ptr<Notifier>> wake;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& w : waiters_)
      if (auto n = w.lock()) wake.push_back(n);
  }
  for (auto& n : wake) n->notify();
}

void SimTime::addWaiter(const std::weak_ptr<Notifier>& n) {
  std::lock_guard<std::mutex> lock(mutex_);
  waiters_.push_back(n);
}

std::int64_t Clock::systemNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}
std::int64_t Clock::steadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
std::int64_t Clock::nowNs() const {
  switch (kind_) {
    case Kind::Steady: return steadyNowNs();
    case Kind::Ros: return sim_ ? sim_->nowNs() : systemNowNs();
    case Kind::System: break;
  }
  return systemNowNs();
}

// ---- listener ----------------------------------------------------------------

// Marks an entity ready (or, for clients, runs it) from Fast DDS's thread.
// It never owns the entity: an entity destroyed from inside a Fast DDS
// callback deadlocks Fast DDS, so destructors detach() first, which waits for
// a callback in flight.
class ReaderCore : public dds::DataReaderListener {
 public:
  ReaderCore(const std::shared_ptr<Executable>& e, std::shared_ptr<CallbackQueue> q, bool direct)
      : raw_(e.get()), weak_(e), queue_(std::move(q)), direct_(direct) {}
  void on_data_available(dds::DataReader*) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!raw_) return;
    if (direct_) {
      std::lock_guard<std::mutex> exec_lock(raw_->execution_mutex);
      raw_->execute();
    } else {
      queue_->push(weak_, raw_);
    }
  }
  // Objects handed over in this process (SubscriptionBase::signalArrival): as a sample's arrival, but a Middleware
  // callback runs only `intra` (the objects), never touching the reader.
  void onIntraProcess(const std::function<bool()>& intra) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!raw_) return;
    if (direct_) {
      std::lock_guard<std::mutex> exec_lock(raw_->execution_mutex);
      intra();
    } else {
      queue_->push(weak_, raw_);
    }
  }
  void on_sample_lost(dds::DataReader*, const dds::SampleLostStatus& s) override { lost_ = s.total_count; }
  std::uint64_t lost() const { return lost_; }
  void detach() {
    std::lock_guard<std::mutex> lock(mutex_);
    raw_ = nullptr;
  }

 private:
  std::mutex mutex_;
  Executable* raw_;
  std::weak_ptr<Executable> weak_;
  std::shared_ptr<CallbackQueue> queue_;
  bool direct_;
  std::atomic<std::uint64_t> lost_{0};
};

// The readers a DataWriter is matched with (Fast DDS 2.9 has no working
// get_matched_subscriptions): a service's reply waits for its client, and a
// publisher finds out whether all its readers are typed subscriptions of this
// process (typed delivery). generation() changes with every match or unmatch.
class WriterMatches : public dds::DataWriterListener {
 public:
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
    rtps::GUID_t g;
    rtps::iHandle2GUID(g, s.last_subscription_handle);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (s.current_count_change > 0) matched_.insert(g);
      else if (s.current_count_change < 0) matched_.erase(g);
      ++generation_;
    }
    cv_.notify_all();
  }
  void waitFor(const rtps::GUID_t& reader, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, timeout, [&] { return matched_.count(reader) > 0; });
  }
  std::uint64_t generation() const { return generation_.load(); }
  // The matched readers and the generation they belong to.
  std::vector<rtps::GUID_t> matched(std::uint64_t* generation) const {
    std::lock_guard<std::mutex> lock(mutex_);
    *generation = generation_.load();
    return {matched_.begin(), matched_.end()};
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::set<rtps::GUID_t> matched_;
  std::atomic<std::uint64_t> generation_{0};
};

// ---- typed delivery in one process ---------------------------------------------

namespace {
// The started subscriptions of every participant of this process that can take samples as objects, by their
// reader's GID (docs/architecture.md, "Typed delivery in one process"). The generation changes with each change.
struct IntraProcessRegistry {
  std::mutex mutex;
  std::map<Gid, std::weak_ptr<SubscriptionBase>> subscriptions;
  std::atomic<std::uint64_t> generation{0};
  static IntraProcessRegistry& instance() {
    static IntraProcessRegistry* registry = new IntraProcessRegistry;  // never destroyed: endpoints outlive statics
    return *registry;
  }
  void add(const Gid& reader, std::weak_ptr<SubscriptionBase> s) {
    std::lock_guard<std::mutex> lock(mutex);
    subscriptions[reader] = std::move(s);
    ++generation;
  }
  void remove(const Gid& reader) {
    std::lock_guard<std::mutex> lock(mutex);
    subscriptions.erase(reader);
    ++generation;
  }
  std::shared_ptr<SubscriptionBase> find(const Gid& reader) {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = subscriptions.find(reader);
    return it == subscriptions.end() ? nullptr : it->second.lock();
  }
};
}  // namespace

// ---- publisher -----------------------------------------------------------------

PublisherBase::PublisherBase(Node& node, const std::string& topic, std::unique_ptr<dds::TopicDataType> type,
                             const QosProfile& qos, const std::type_info* message_type)
    : node_(node), topic_(node.resolveName(topic)), message_type_(message_type) {
  Context& ctx = node.context();
  dds::Topic* t = ctx.topic(ddsTopicName(topic_), std::move(type));
  dds::DataWriterQos wq = ctx.publisher()->get_default_datawriter_qos();
  toFastDds(qos, &wq);
  durability_volatile_ = qos.durability == QosProfile::Durability::Volatile;
  intra_process_qos_ = durability_volatile_ && qos.liveliness == QosProfile::Liveliness::Automatic &&
                       qos.deadline.count() == 0 && qos.lifespan.count() == 0;
  // The listener from the start: readers of this participant match at creation.
  matches_ = std::make_unique<WriterMatches>();
  writer_ = ctx.publisher()->create_datawriter(t, wq, matches_.get(), dds::StatusMask::publication_matched());
  if (!writer_) throw std::runtime_error("could not create a publisher on " + topic_);
  gid_ = gidOf(writer_->guid());
  node_.announceEndpoint(gid_, false);
}

PublisherBase::~PublisherBase() {
  node_.withdrawEndpoint(gid_, false);
  writer_->set_listener(nullptr);
  node_.context().publisher()->delete_datawriter(writer_);
}

int PublisherBase::matchedSubscriptions() const {
  dds::PublicationMatchedStatus s;
  writer_->get_publication_matched_status(s);
  return s.current_count;
}

namespace {
// Debugging aid for lockstep reproducibility: IRONFLIGHT_LOCKSTEP_TRACE=<dir>
// makes every node append, to <dir>/<node>.trace, one line per sample it
// publishes (P) or hands to a callback (D): node time [ns], topic, lockstep
// tag, FNV-1a hash of the CDR payload. Two runs that should be identical are
// compared with diff; the first differing line says where they part.
class SampleTrace {
 public:
  static SampleTrace* instance() {
    static SampleTrace* trace = [] {
      const char* dir = std::getenv("IRONFLIGHT_LOCKSTEP_TRACE");
      return dir && *dir ? new SampleTrace(dir) : nullptr;
    }();
    return trace;
  }
  void record(const std::string& node, char kind, const std::string& topic, std::int64_t now, std::int64_t tag,
              dds::TypeSupport type, void* sample) {
    std::uint32_t size = type->getSerializedSizeProvider(sample)();
    rtps::SerializedPayload_t payload(size);
    std::uint64_t hash = 1469598103934665603ULL;
    if (type.serialize(sample, &payload))
      for (std::uint32_t i = 0; i < payload.length; ++i) hash = (hash ^ payload.data[i]) * 1099511628211ULL;
    std::lock_guard<std::mutex> lock(mutex_);
    auto& f = files_[node];
    if (!f) {
      std::string name = node;
      std::replace(name.begin(), name.end(), '/', '_');
      f = std::make_unique<std::ofstream>(dir_ + "/" + name + ".trace");
    }
    // Flushed per line: a process that is killed (fault injection) or never
    // destroys this singleton must not lose its last samples.
    *f << now << ' ' << kind << ' ' << topic << ' ' << tag << ' ' << std::hex << hash << std::dec << std::endl;
  }

 private:
  explicit SampleTrace(std::string dir) : dir_(std::move(dir)) {}
  std::string dir_;
  std::mutex mutex_;
  std::map<std::string, std::unique_ptr<std::ofstream>> files_;
};
}  // namespace

void SubscriptionBase::traceDelivery(void* sample, std::int64_t tag) const {
  if (auto* trace = SampleTrace::instance())
    trace->record(node_.fullyQualifiedName(), 'D', topic_, node_.clock().nowNs(), tag, reader_->type(), sample);
}

bool PublisherBase::writeRaw(void* sample) {
  if (!runs_while_stalled_ && node_.stalled()) return false;
  if (auto* trace = SampleTrace::instance())
    trace->record(node_.fullyQualifiedName(), 'P', topic_, node_.clock().nowNs(), 0, writer_->get_type(), sample);
  // Lockstep: the source timestamp carries the simulated tick of publication
  // (SubscriptionBase::lockstepTag); before the first /clock there is none.
  const std::int64_t now = node_.lockstep() && lockstep_stamped_ ? node_.clock().nowNs() : 0;
  auto targets = intraProcessTargets();
  // Fast DDS's count of matched readers, asked once for both uses below.
  const int matched = targets || durability_volatile_ ? std::max(0, matchedSubscriptions()) : 0;
  // The listener's set must be the writer's: a reader matched (or gone) an instant ago is in Fast DDS's count before
  // the listener hears of it, and nothing may be skipped for it. Empty (no reader): the check below, as ever.
  if (targets && (targets->objects.size() + targets->serialized.size() != static_cast<std::size_t>(matched) ||
                  (targets->objects.empty() && targets->serialized.empty())))
    targets.reset();
  if (targets) {
    // Every matched reader is a subscription of this process: hand each one the object, synchronously, as Fast DDS
    // delivers within a process.
    const bool after_dds = wrote_through_dds_.load(std::memory_order_relaxed) && wrote_through_dds_.exchange(false);
    for (const auto& weak : targets->objects)
      if (auto target = weak.lock()) target->takeIntraProcess(now, sample, after_dds);
    if (!targets->serialized.empty()) {
      // Readers of CDR (the recorder, `ironflight topic echo`): serialised once for all of them, stamped as Fast DDS
      // stamps a sample (the simulated tick, else the wall clock).
      SerializedMessage cdr;
      dds::TypeSupport type = writer_->get_type();
      rtps::SerializedPayload_t payload(type->getSerializedSizeProvider(sample)());
      if (!type.serialize(sample, &payload)) return false;
      cdr.data.assign(payload.data, payload.data + payload.length);
      cdr.source_timestamp_ns = now > 0 ? now
                                        : std::chrono::duration_cast<std::chrono::nanoseconds>(
                                              std::chrono::system_clock::now().time_since_epoch())
                                              .count();
      for (const auto& weak : targets->serialized)
        if (auto target = weak.lock()) target->takeIntraProcess(now, &cdr, after_dds);
    }
    if (!targets->objects.empty() || !targets->serialized.empty())
      intra_process_samples_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  if (durability_volatile_ && matched == 0) return true;  // would reach nobody, now or later
  if (message_type_) wrote_through_dds_.store(true, std::memory_order_relaxed);
  if (now <= 0) return writer_->write(sample);
  const eprosima::fastrtps::Time_t stamp(static_cast<std::int32_t>(now / 1000000000),
                                         static_cast<std::uint32_t>(now % 1000000000));
  return writer_->write_w_timestamp(sample, dds::HANDLE_NIL, stamp) == ReturnCode_t::RETCODE_OK;
}

std::shared_ptr<const PublisherBase::IntraProcessTargets> PublisherBase::intraProcessTargets() {
  if (!message_type_ || !intra_process_qos_) return nullptr;
  auto& registry = IntraProcessRegistry::instance();
  std::lock_guard<std::mutex> lock(targets_mutex_);
  const std::uint64_t registry_generation = registry.generation.load();
  if (matches_->generation() == targets_matches_generation_ && registry_generation == targets_registry_generation_)
    return targets_;
  std::uint64_t generation = 0;
  const auto readers = matches_->matched(&generation);
  auto targets = std::make_shared<IntraProcessTargets>();
  for (const auto& reader : readers) {
    auto sub = registry.find(gidOf(reader));
    const std::type_info* type = sub ? sub->intraProcessType() : nullptr;
    if (type && *type == *message_type_) {
      targets->objects.push_back(sub);
    } else if (type && *type == typeid(SerializedMessage)) {
      targets->serialized.push_back(sub);
    } else {
      targets.reset();
      break;
    }
  }
  targets_ = std::move(targets);
  targets_matches_generation_ = generation;
  targets_registry_generation_ = registry_generation;
  return targets_;
}

// ---- subscription ----------------------------------------------------------------

SubscriptionBase::SubscriptionBase(Node& node, const std::string& topic, std::unique_ptr<dds::TopicDataType> type,
                                   const QosProfile& qos)
    : node_(node), topic_(node.resolveName(topic)) {
  Context& ctx = node.context();
  dds::Topic* t = ctx.topic(ddsTopicName(topic_), std::move(type));
  dds::DataReaderQos rq = ctx.subscriber()->get_default_datareader_qos();
  toFastDds(qos, &rq);
  reader_ = ctx.subscriber()->create_datareader(t, rq);
  if (!reader_) throw std::runtime_error("could not create a subscription on " + topic_);
  if (qos.history == QosProfile::History::KeepLast)
    intra_process_depth_ = std::max<std::size_t>(1, std::min(qos.depth, kMaxHeldSamples));
  gid_ = gidOf(reader_->guid());
  node_.announceEndpoint(gid_, true);
}

void SubscriptionBase::start(const std::shared_ptr<Executable>& self, CallbackThread where) {
  const bool direct = where == CallbackThread::Middleware;
  listener_ = std::make_unique<ReaderCore>(self, node_.queuePtr(), direct);
  if (direct) {
    // Samples that arrived before the listener, taken before it is set: no
    // middleware thread can run the callback yet, so no lock is needed. (Taking
    // them under execution_mutex after set_listener deadlocked: Fast DDS calls
    // the listener holding the reader's lock, which take() needs, in the
    // opposite order.) A sample landing between this drain and set_listener
    // waits for the next arrival.
    self->execute();
    reader_->set_listener(listener_.get());
  } else {
    reader_->set_listener(listener_.get());
    node_.queue().push(self);
  }
  // Typed delivery from now on, once the listener can signal the objects.
  if (intraProcessType()) {
    IntraProcessRegistry::instance().add(gid_, std::dynamic_pointer_cast<SubscriptionBase>(self));
    intra_process_registered_ = true;
  }
}

void SubscriptionBase::takeIntraProcess(std::int64_t, const void*, bool) {
  throw std::logic_error("subscription on " + topic_ + " takes no objects");
}

std::int64_t SubscriptionBase::intraProcessTag(std::int64_t stamp_ns) const {
  return node_.lockstep() && stamp_ns > 0 ? stamp_ns : -1;
}

void SubscriptionBase::signalArrival() {
  if (listener_) listener_->onIntraProcess([this] { return executeIntraProcess(); });
}

void SubscriptionBase::detachListener() {
  if (listener_) listener_->detach();
}

SubscriptionBase::~SubscriptionBase() {
  if (intra_process_registered_) IntraProcessRegistry::instance().remove(gid_);
  detachListener();
  reader_->set_listener(nullptr);
  node_.withdrawEndpoint(gid_, true);
  node_.context().subscriber()->delete_datareader(reader_);
}

int SubscriptionBase::matchedPublishers() const {
  dds::SubscriptionMatchedStatus s;
  reader_->get_subscription_matched_status(s);
  return s.current_count;
}

std::uint64_t SubscriptionBase::lostSamples() const {
  return (listener_ ? listener_->lost() : 0) + held_dropped_.load();
}

bool SubscriptionBase::takeRaw(void* sample, dds::SampleInfo* info) {
  if (paused()) return false;  // samples wait in the reader
  const std::uint64_t malformed_before = malformed_.load();
  bool ok = false;
  {
    detail::TakeScope scope(&malformed_);  // a sample that fails to deserialize is skipped inside take
    ok = reader_->take_next_sample(sample, info) == ReturnCode_t::RETCODE_OK;
  }
  if (const std::uint64_t skipped = malformed_.load() - malformed_before)
    node_.noteRejectedInput(topic_, "malformed CDR (does not deserialize as the topic's type)", skipped);
  return ok;
}

void SubscriptionBase::callbackFailed(const std::string& what) {
  node_.onCallbackException(CallbackKind::Subscription, "subscription on " + topic_, what);
}

void SubscriptionBase::reject(const std::string& reason) {
  ++rejected_;
  node_.noteRejectedInput(topic_, reason);
}

bool SubscriptionBase::paused() const { return !runs_while_stalled_ && node_.stalled(); }

namespace {
thread_local const Node* t_draining_node = nullptr;  // the node whose /clock drain runs on this thread
}  // namespace

bool SubscriptionBase::mayTakeNow() const {
  return runs_while_stalled_ || !node_.lockstep() || node_.deliveryHorizon() == 0 || t_draining_node == &node_;
}

namespace {
// Source timestamps below this are simulated ticks set by lockstep publishers
// (PublisherBase::writeRaw); a wall-clock stamp is far above it (2001-09-09).
constexpr std::int64_t kSimulatedTagLimitNs = 1000000000LL * 1000000000LL;
// RTPS carries time in 2^-32 s fractions: a tick comes back within a few ns.
constexpr std::int64_t kTagToleranceNs = 1000;
}  // namespace

std::int64_t SubscriptionBase::lockstepTag(const dds::SampleInfo& info) const {
  if (!node_.lockstep()) return -1;
  const std::int64_t ns = info.source_timestamp.to_ns();
  return ns > 0 && ns < kSimulatedTagLimitNs ? ns : -1;
}

bool SubscriptionBase::deliverable(std::int64_t tag) const {
  return tag < 0 || tag + kTagToleranceNs < node_.deliveryHorizon();
}

// ---- service --------------------------------------------------------------------

ServiceBase::ServiceBase(Node& node, const std::string& service, std::unique_ptr<dds::TopicDataType> req,
                         std::unique_ptr<dds::TopicDataType> resp, const QosProfile& qos)
    : node_(node), service_(node.resolveName(service)) {
  Context& ctx = node.context();
  dds::Topic* rq_topic = ctx.topic(ddsRequestTopicName(service_), std::move(req));
  dds::Topic* rr_topic = ctx.topic(ddsReplyTopicName(service_), std::move(resp));
  dds::DataReaderQos rq = ctx.subscriber()->get_default_datareader_qos();
  toFastDds(qos, &rq);
  dds::DataWriterQos wq = ctx.publisher()->get_default_datawriter_qos();
  toFastDds(qos, &wq);
  request_reader_ = ctx.subscriber()->create_datareader(rq_topic, rq);
  reply_matches_ = std::make_unique<WriterMatches>();
  auto writer_mask = dds::StatusMask::publication_matched();
  reply_writer_ = ctx.publisher()->create_datawriter(rr_topic, wq, reply_matches_.get(), writer_mask);
  if (!request_reader_ || !reply_writer_) throw std::runtime_error("could not create service " + service_);
  reader_gid_ = gidOf(request_reader_->guid());
  writer_gid_ = gidOf(reply_writer_->guid());
  node_.announceEndpoint(reader_gid_, true);
  node_.announceEndpoint(writer_gid_, false);
}

void ServiceBase::start(const std::shared_ptr<Executable>& self) {
  listener_ = std::make_unique<ReaderCore>(self, node_.queuePtr(), false);
  request_reader_->set_listener(listener_.get());
  node_.queue().push(self);
}

void ServiceBase::detachListener() {
  if (listener_) listener_->detach();
}

ServiceBase::~ServiceBase() {
  detachListener();
  request_reader_->set_listener(nullptr);
  node_.withdrawEndpoint(reader_gid_, true);
  node_.withdrawEndpoint(writer_gid_, false);
  node_.context().subscriber()->delete_datareader(request_reader_);
  reply_writer_->set_listener(nullptr);
  node_.context().publisher()->delete_datawriter(reply_writer_);
}

bool ServiceBase::takeRequest(void* request, RequestId* id) {
  if (node_.stalled()) return false;  // requests wait in the reader
  dds::SampleInfo info;
  while (request_reader_->take_next_sample(request, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    // rmw_fastrtps: the client names its reply reader in related_sample_identity.
    rtps::GUID_t writer = info.sample_identity.writer_guid();
    if (info.related_sample_identity.writer_guid() != rtps::GUID_t::unknown())
      writer = info.related_sample_identity.writer_guid();
    id->writer_guid = gidOf(writer);
    id->sequence = toInt64(info.sample_identity.sequence_number());
    return true;
  }
  return false;
}

bool ServiceBase::sendReply(void* response, const RequestId& id) {
  // A client may see this service before this reply writer has matched the
  // client's reply reader; a reply written then would be lost (volatile).
  // Wait a bounded time for the match, as rmw_fastrtps' server does.
  const rtps::GUID_t client = guidOf(id.writer_guid);
  const auto kind = client.entityId.value[3];
  // Clients that name their request writer instead (not a reader's entity
  // kind 0x04/0x07) give nothing to wait for.
  if (kind == 0x04 || kind == 0x07) reply_matches_->waitFor(client, std::chrono::milliseconds(500));
  rtps::WriteParams wp;  // fresh for every write: Fast DDS fills it in
  wp.related_sample_identity().writer_guid(guidOf(id.writer_guid));
  wp.related_sample_identity().sequence_number(fromInt64(id.sequence));
  return reply_writer_->write(response, wp);
}

// ---- client ----------------------------------------------------------------------

ClientBase::ClientBase(Node& node, const std::string& service, std::unique_ptr<dds::TopicDataType> req,
                       std::unique_ptr<dds::TopicDataType> resp, const QosProfile& qos)
    : node_(node), service_(node.resolveName(service)) {
  Context& ctx = node.context();
  dds::Topic* rq_topic = ctx.topic(ddsRequestTopicName(service_), std::move(req));
  dds::Topic* rr_topic = ctx.topic(ddsReplyTopicName(service_), std::move(resp));
  dds::DataWriterQos wq = ctx.publisher()->get_default_datawriter_qos();
  toFastDds(qos, &wq);
  dds::DataReaderQos rq = ctx.subscriber()->get_default_datareader_qos();
  toFastDds(qos, &rq);
  request_writer_ = ctx.publisher()->create_datawriter(rq_topic, wq);
  reply_reader_ = ctx.subscriber()->create_datareader(rr_topic, rq);
  if (!request_writer_ || !reply_reader_) throw std::runtime_error("could not create client for " + service_);
  reader_gid_ = gidOf(reply_reader_->guid());
  writer_gid_ = gidOf(request_writer_->guid());
  node_.announceEndpoint(reader_gid_, true);
  node_.announceEndpoint(writer_gid_, false);
}

void ClientBase::start(const std::shared_ptr<Executable>& self) {
  listener_ = std::make_unique<ReaderCore>(self, node_.queuePtr(), true);
  reply_reader_->set_listener(listener_.get());
}

void ClientBase::detachListener() {
  if (listener_) listener_->detach();
}

ClientBase::~ClientBase() {
  detachListener();
  reply_reader_->set_listener(nullptr);
  node_.withdrawEndpoint(reader_gid_, true);
  node_.withdrawEndpoint(writer_gid_, false);
  node_.context().publisher()->delete_datawriter(request_writer_);
  node_.context().subscriber()->delete_datareader(reply_reader_);
}

bool ClientBase::serviceIsReady() const {
  dds::PublicationMatchedStatus ps;
  request_writer_->get_publication_matched_status(ps);
  dds::SubscriptionMatchedStatus ss;
  reply_reader_->get_subscription_matched_status(ss);
  return ps.current_count > 0 && ss.current_count > 0;
}

bool ClientBase::waitForService(std::chrono::nanoseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!serviceIsReady()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

std::int64_t ClientBase::sendRequest(void* request) {
  rtps::WriteParams wp;  // fresh for every write: Fast DDS fills it in
  wp.related_sample_identity().writer_guid(reply_reader_->guid());
  if (!request_writer_->write(request, wp)) return -1;
  return toInt64(wp.sample_identity().sequence_number());
}

std::int64_t ClientBase::takeReply(void* response) {
  dds::SampleInfo info;
  while (reply_reader_->take_next_sample(response, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    const auto& to = info.related_sample_identity.writer_guid();
    if (to != reply_reader_->guid() && to != request_writer_->guid()) continue;  // another client's
    return toInt64(info.related_sample_identity.sequence_number());
  }
  return -1;
}

// ---- timer -----------------------------------------------------------------------

Timer::Timer(Clock clock, std::chrono::nanoseconds period, std::function<void()> cb, TimerPhase phase)
    : clock_(std::move(clock)), period_(period), callback_(std::move(cb)), phase_(phase) {
  if (period_.count() <= 0) throw std::invalid_argument("timer period must be positive");
}

bool Timer::isDue() const {
  if (cancelled_ || stalled()) return false;
  std::lock_guard<std::mutex> lock(mutex_);
  const std::int64_t now = clock_.nowNs();
  if (clock_.isSimulated() && now == 0) return false;  // no /clock yet
  if (!started_) return true;                          // first call arms the timer
  return now >= next_ns_;
}

bool Timer::execute() {
  std::int64_t now;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (cancelled_ || stalled()) return false;
    now = clock_.nowNs();
    if (clock_.isSimulated() && now == 0) return false;
    if (!started_) {
      started_ = true;
      next_ns_ =
          phase_ == TimerPhase::AlignedToPeriod ? (now / period_.count() + 1) * period_.count() : now + period_.count();
      return true;  // armed: first run after one period (as rclcpp) or at the next multiple of it
    }
    if (now < next_ns_) return false;
    due_ns_ = next_ns_;
    // Missed periods are skipped and the phase kept, as rclcpp's timers do:
    // the next run is the first multiple of the period after now.
    next_ns_ += ((now - next_ns_) / period_.count() + 1) * period_.count();
  }
  callback_();
  return true;
}

std::int64_t Timer::dueNs() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return due_ns_;
}

bool Timer::nextWallDeadline(std::chrono::steady_clock::time_point* t) const {
  if (cancelled_ || stalled() || clock_.isSimulated()) return false;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!started_) {
    *t = std::chrono::steady_clock::now();
    return true;
  }
  const std::int64_t wait = next_ns_ - clock_.nowNs();
  *t = std::chrono::steady_clock::now() + std::chrono::nanoseconds(std::max<std::int64_t>(0, wait));
  return true;
}

// ---- node --------------------------------------------------------------------------

namespace {
Remapper remapperFrom(const std::vector<std::string>& rules) {
  Remapper r;
  for (const auto& s : rules) r.add(parseRemapRule(s));
  return r;
}
}  // namespace

Node::Node(Context& context, const std::string& name, const NodeOptions& options)
    : context_(context),
      remapper_(remapperFrom(options.remappings)),
      queue_(std::make_shared<CallbackQueue>()),
      parameters_(options.parameter_overrides) {
  name_ = remapper_.nodeName(name);
  namespace_ = remapper_.nodeNamespace(name, options.name_space);
  validateNodeName(name_);
  validateNamespace(namespace_);
  bool use_sim_time = options.use_sim_time;
  auto it = options.parameter_overrides.find("use_sim_time");
  if (it != options.parameter_overrides.end()) use_sim_time = convertParameter<bool>("use_sim_time", it->second);
  bool lockstep = options.lockstep;
  auto ls = options.parameter_overrides.find("lockstep");
  if (ls != options.parameter_overrides.end()) lockstep = convertParameter<bool>("lockstep", ls->second);
  context_.addNode(namespace_, name_);
  if (use_sim_time || lockstep) {
    auto sim = std::make_shared<SimTime>();
    clock_ = Clock(Clock::Kind::Ros, sim);
    // Lockstep needs every tick: a reliable /clock (a reliable writer still
    // serves ROS 2's best-effort /clock readers).
    const QosProfile clock_qos = lockstep ? QosProfile{}.reliable().keepLast(100) : QosProfile::clock();
    if (lockstep) {
      lockstep_ack_ = std::make_shared<Publisher<ironflight_msgs::msg::HeartbeatPubSubType>>(
          *this, kLockstepAckTopic, QosProfile{}.reliable().keepLast(100));
      lockstep_ack_->runs_while_stalled_ = true;
    }
    clock_subscription_ = createSubscription<rosgraph_msgs::msg::ClockPubSubType>(
        "/clock", clock_qos,
        [this, sim](const rosgraph_msgs::msg::Clock& c) {
          const std::int64_t t = static_cast<std::int64_t>(c.clock().sec()) * 1000000000LL + c.clock().nanosec();
          // The stall window, decided before this tick's work (the executor runs
          // timers after ready entities): a node resuming at t takes the inputs
          // that waited; one stalling at t still takes those published before t.
          const std::int64_t from = stall_from_.load();
          const bool stall = from >= 0 && t >= from && t < stall_until_.load();
          if (from >= 0 && !stall) setStalled(false);
          // Lockstep: the inputs of tick t are exactly what other nodes published
          // before t, whichever thread or process got there first; handed on
          // before the time moves, so that no timer of t runs without them.
          if (lockstep_ack_ && t > delivery_horizon_.load()) {
            delivery_horizon_ = t;
            deliverInputs();
          }
          if (stall) setStalled(true);
          if (t >= sim->nowNs()) sim->set(t);
          if (lockstep_ack_) {
            tick_to_ack_ = t;
          } else {
            wakeIfTimerDue();
          }
        },
        // Off the lockstep, /clock is taken in the middleware's thread and the
        // executor woken only when the new time makes a timer due: at 1 kHz a
        // wake-up per tick for each such node (the plant's, the launcher's) cost
        // more than their work.
        lockstep ? CallbackThread::Executor : CallbackThread::Middleware);
    clock_subscription_->runs_while_stalled_ = true;
  } else {
    clock_ = Clock(Clock::Kind::Ros, nullptr);
  }
  logger_ = std::make_unique<Logger>(nodeLoggerName(namespace_, name_), clock_, options.log_level);
  if (options.enable_rosout) {
    // As rcl's logging_rosout: one /rosout writer per node, every line the logger emits, the publisher's name field
    // the logger's. Not managed (a lifecycle node logs in every state).
    auto rosout =
        std::make_shared<Publisher<rcl_interfaces::msg::LogPubSubType>>(*this, "/rosout", QosProfile::rosout());
    rosout->lockstep_stamped_ = false;
    keepPublisher(rosout);
    rosout_ = rosout;
    std::weak_ptr<Publisher<rcl_interfaces::msg::LogPubSubType>> weak = rosout;
    logger_->setSink([weak](const LogRecord& r) {
      auto p = weak.lock();
      if (!p) return;
      rcl_interfaces::msg::Log m;
      m.stamp().sec(static_cast<std::int32_t>(r.stamp_ns / 1000000000LL));
      m.stamp().nanosec(static_cast<std::uint32_t>(r.stamp_ns % 1000000000LL));
      m.level(static_cast<std::uint8_t>(r.level));
      m.name(r.name);
      m.msg(r.msg);
      m.file(r.file);
      m.function(r.function);
      m.line(r.line);
      p->publish(m);
    });
  }
  createParameterServices(options.start_parameter_services);
  if (lockstep_ack_) context_.addLockstepNode(fullyQualifiedName(), this);
}

Node::~Node() {
  if (lockstep_ack_) context_.removeLockstepNode(fullyQualifiedName());  // waits for a coordinator running it
  logger_->setSink({});  // lines logged while the node goes reach the console only
  {
    std::lock_guard<std::mutex> lock(mutex_);
    executables_.clear();
    entitiesChanged();
  }
  parameter_services_.reset();
  clock_subscription_.reset();
  context_.removeNode(namespace_, name_);
}

std::string Node::resolveName(const std::string& name) const {
  return remapper_.remapTopic(expandTopicName(name, name_, namespace_), name_, namespace_);
}

void Node::entitiesChanged() {
  snapshot_.reset();
  input_snapshot_.reset();
  ++entity_generation_;
}

void Node::keep(const std::shared_ptr<Executable>& e) {
  std::lock_guard<std::mutex> lock(mutex_);
  executables_.push_back(e);
  entitiesChanged();
}

void Node::release(const std::shared_ptr<Executable>& e) {
  if (!e) return;
  std::lock_guard<std::mutex> lock(mutex_);
  executables_.erase(std::remove(executables_.begin(), executables_.end(), e), executables_.end());
  entitiesChanged();
}

void Node::keepPublisher(const std::shared_ptr<PublisherBase>& p) {
  std::lock_guard<std::mutex> lock(mutex_);
  publishers_.push_back(p);
  ++entity_generation_;
}

std::vector<std::string> Node::publishedTopics() {
  std::vector<std::weak_ptr<PublisherBase>> publishers;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    publishers = publishers_;
  }
  // Outside the lock: the last reference to a publisher may go here, and its destructor calls into the node.
  std::vector<std::string> topics;
  for (const auto& weak : publishers)
    if (auto p = weak.lock()) topics.push_back(p->topicName());
  return topics;
}

std::shared_ptr<const Node::ExecutableList> Node::executables() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!snapshot_) snapshot_ = std::make_shared<const ExecutableList>(executables_);
  return snapshot_;
}

std::shared_ptr<Timer> Node::createTimer(std::chrono::nanoseconds period, std::function<void()> cb, TimerPhase phase) {
  auto t = std::make_shared<Timer>(clock_, period, std::move(cb), phase);
  t->stalled_ = stalled_;
  keep(t);
  if (auto n = queue_->notifier()) n->notify();
  return t;
}

std::shared_ptr<Timer> Node::createWallTimer(std::chrono::nanoseconds period, std::function<void()> cb) {
  auto t = std::make_shared<Timer>(Clock(Clock::Kind::Steady, nullptr), period, std::move(cb));
  t->stalled_ = stalled_;
  keep(t);
  if (auto n = queue_->notifier()) n->notify();
  return t;
}

void Node::deliverInputs() {
  std::shared_ptr<const ExecutableList> inputs;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!input_snapshot_) {
      auto list = std::make_shared<ExecutableList>();
      for (const auto& e : executables_)
        if (e.get() != clock_subscription_.get() && dynamic_cast<SubscriptionBase*>(e.get())) list->push_back(e);
      input_snapshot_ = std::move(list);
    }
    inputs = input_snapshot_;
  }
  t_draining_node = this;
  for (const auto& e : *inputs) {
    std::lock_guard<std::mutex> lock(e->execution_mutex);
    e->execute();
  }
  t_draining_node = nullptr;
}

void Node::wakeIfTimerDue() {
  for (const auto& e : *executables())
    if (e->isDue()) {
      if (auto n = queue_->notifier()) n->notify();
      return;
    }
}

void Node::setDriven(std::shared_ptr<Notifier> wake) {
  std::lock_guard<std::mutex> lock(notifier_mutex_);
  const bool drive = wake != nullptr;
  if (drive && !driven_) executor_notifier_ = queue_->notifier();
  driven_ = drive;
  queue_->setNotifier(drive ? std::move(wake) : executor_notifier_);
}

void Node::attachExecutorNotifier(std::shared_ptr<Notifier> n) {
  std::lock_guard<std::mutex> lock(notifier_mutex_);
  if (driven_) {
    executor_notifier_ = std::move(n);
  } else {
    queue_->setNotifier(std::move(n));
  }
}

void Node::runDrivenWork() {
  // As Executor::runOne for this node alone, repeated while it finds work (a
  // timer's callback may queue more; a service's transition may create timers).
  for (int pass = 0; pass < 10000; ++pass) {
    const bool ready = runReadyEntities(*this);
    const bool timers = runDueTimers(*this);
    if (!ready && !timers) break;
  }
  lockstepAfterWork();
}

void Node::lockstepAfterWork() {
  if (!lockstep_ack_) return;
  const std::int64_t t = tick_to_ack_.load();
  if (t < 0) return;
  // Queued or due work first, work in flight last: the executor counts work
  // before it pops it or finds it due, so a callback taken between these
  // checks is seen by the last one (the other order acked while a timer that
  // had just started ran on another thread).
  if (!queue_->empty()) return;  // queued work for this tick
  const auto entities = executables();
  for (const auto& e : *entities)
    if (e->isDue()) return;                // work left for this tick
  if (work_in_flight_.load() > 0) return;  // running on another thread
  std::int64_t expected = t;
  if (!tick_to_ack_.compare_exchange_strong(expected, -1)) return;  // a newer tick came in
  // Driven, and every reader of the acks listens in this process too: no write.
  const std::size_t listeners = context_.lockstepAckListenerCount();
  if (driven_ && listeners > 0 && static_cast<std::size_t>(lockstep_ack_->matchedSubscriptions()) == listeners) {
    ++tick_index_;
    context_.deliverLockstepAck(fullyQualifiedName(), t);
    return;
  }
  ironflight_msgs::msg::Heartbeat ack;
  ack.header().stamp().sec(static_cast<std::int32_t>(t / 1000000000));
  ack.header().stamp().nanosec(static_cast<std::uint32_t>(t % 1000000000));
  ack.node_name(fullyQualifiedName());
  ack.sequence_number(++tick_index_);
  static_cast<Publisher<ironflight_msgs::msg::HeartbeatPubSubType>*>(lockstep_ack_.get())->publish(ack);
}

void Node::setStalled(bool stalled) {
  if (stalled_->exchange(stalled) == stalled || stalled) return;
  // Resuming: samples and requests that waited in the readers raised no new
  // event, so every entity is queued once; due timers run on the next pass.
  for (const auto& e : *executables()) queue_->push(e);
  if (auto n = queue_->notifier()) n->notify();
}

void Node::stallDuring(std::int64_t from_ns, std::int64_t until_ns) {
  if (!clock_subscription_)
    throw std::logic_error("stallDuring: node " + fullyQualifiedName() +
                           " has no simulated time (use_sim_time/lockstep)");
  if (from_ns < 0 || until_ns < from_ns)
    throw std::invalid_argument("stallDuring: window [" + std::to_string(from_ns) + ", " + std::to_string(until_ns) +
                                ") ns is not an interval of non-negative times");
  stall_until_ = until_ns;
  stall_from_ = from_ns;
}

void Node::noteRejectedInput(const std::string& topic, const std::string& reason, std::uint64_t count) {
  rejected_inputs_.fetch_add(count);
  // The first of each kind of refusal on a topic (the reason with its numbers
  // left out), then each power of ten of the topic's count: a flood costs a
  // few lines, and every kind of bad input is named once.
  std::string kind = topic + " ";
  for (char c : reason)
    if (!std::isdigit(static_cast<unsigned char>(c)) && c != '.' && c != '-') kind += c;
  std::uint64_t before = 0, after = 0;
  bool new_kind = false;
  {
    std::lock_guard<std::mutex> lock(rejected_mutex_);
    before = rejected_by_topic_[topic];
    after = rejected_by_topic_[topic] = before + count;
    if (rejected_kinds_.size() < kMaxRejectedKinds) new_kind = rejected_kinds_.insert(kind).second;
  }
  std::uint64_t mark = 1;
  while (mark <= before) mark *= 10;
  if (after < mark && !new_kind) return;
  logger_->warn() << "rejected input on " << topic << " (" << after << (after == 1 ? " sample" : " samples")
                  << " so far): " << reason;
}

void Node::onCallbackException(CallbackKind kind, const std::string& where, const std::string& what) {
  if (kind == CallbackKind::Subscription) return;  // logged as a rejected sample (noteRejectedInput)
  logger_->error() << where << " threw: " << what << "; that run is skipped";
}

void Node::announceEndpoint(const Gid& gid, bool is_reader) { context_.addEndpoint(namespace_, name_, gid, is_reader); }
void Node::withdrawEndpoint(const Gid& gid, bool is_reader) {
  context_.removeEndpoint(namespace_, name_, gid, is_reader);
}

}  // namespace ironflight::framework
