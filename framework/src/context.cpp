#include "ironflight/framework/context.hpp"

#include "checked_type.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <rmw_dds_common/msg/ParticipantEntitiesInfoPubSubTypes.h>
#include <rmw_dds_common_jazzy/msg/ParticipantEntitiesInfoPubSubTypes.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "dds_guid.hpp"
#include "ironflight/framework/names.hpp"

namespace ironflight::framework {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

std::string toString(const Gid& gid) {
  std::ostringstream s;
  static const char* hex = "0123456789abcdef";
  for (std::size_t i = 0; i < gid.size(); ++i) {
    if (i == 12) s << '|';
    s << hex[gid[i] >> 4] << hex[gid[i] & 15];
  }
  return s.str();
}

std::string NodeInfo::fullyQualified() const { return fullyQualifiedNodeName(name_space, name); }

ContextOptions ContextOptions::fromEnvironment() {
  ContextOptions o;
  if (const char* d = std::getenv("ROS_DOMAIN_ID"); d && *d) {
    char* end = nullptr;
    const long v = std::strtol(d, &end, 10);
    if (*end != '\0' || v < 0 || v > 232)
      throw std::invalid_argument(std::string("ROS_DOMAIN_ID='") + d + "' is not a domain id (0-232)");
    o.domain_id = static_cast<int>(v);
  }
  if (const char* distro = std::getenv("IRONFLIGHT_ROS_DISTRO"); distro && *distro) {
    o.distro = parseRosDistro(distro);
  }
  o.security = SecurityOptions::fromEnvironment();
  return o;
}

using detail::gidOf;

namespace {

bool localhostOnlyForced() {
  const char* v = std::getenv("ROS_LOCALHOST_ONLY");
  return v && std::string(v) == "1";
}

std::string rosTypeFromDds(const std::string& dds_type) {
  // pkg::msg::dds_::Name_ -> pkg/msg/Name ; pkg::srv::dds_::Name_Request_ -> pkg/srv/Name
  std::string s = dds_type;
  const std::string marker = "::dds_::";
  const auto pos = s.find(marker);
  if (pos == std::string::npos) return s;
  std::string head = s.substr(0, pos);
  std::string name = s.substr(pos + marker.size());
  if (!name.empty() && name.back() == '_') name.pop_back();
  for (const char* suffix : {"_Request", "_Response"}) {
    const std::string sfx = suffix;
    if (name.size() > sfx.size() && name.compare(name.size() - sfx.size(), sfx.size(), sfx) == 0)
      name.resize(name.size() - sfx.size());
  }
  std::string out;
  for (std::size_t i = 0; i < head.size(); ++i) {
    if (head.compare(i, 2, "::") == 0) {
      out += '/';
      ++i;
    } else {
      out += head[i];
    }
  }
  return out + "/" + name;
}

struct LocalNode {
  std::string ns, name;
  std::vector<Gid> readers, writers;
};

struct RemoteEndpoint {
  std::string topic, type;
  bool is_reader;
  rtps::GuidPrefix_t participant;
  EndpointQos qos;
};

// A node as a participant's ros_discovery_info announces it, with the gids of its endpoints.
struct AnnouncedNode {
  NodeInfo node;
  std::vector<Gid> readers, writers;
};

std::int64_t durationNs(const eprosima::fastrtps::Duration_t& d) {
  return d == eprosima::fastrtps::c_TimeInfinite ? -1 : d.to_ns();
}

template <class QosT>
EndpointQos endpointQos(const QosT& q) {
  EndpointQos e;
  e.reliable = q.m_reliability.kind == dds::RELIABLE_RELIABILITY_QOS;
  e.transient_local = q.m_durability.kind != dds::VOLATILE_DURABILITY_QOS;
  e.lifespan_ns = durationNs(q.m_lifespan.duration);
  e.deadline_ns = durationNs(q.m_deadline.period);
  e.liveliness = q.m_liveliness.kind == dds::AUTOMATIC_LIVELINESS_QOS ? EndpointQos::Liveliness::Automatic
                 : q.m_liveliness.kind == dds::MANUAL_BY_TOPIC_LIVELINESS_QOS
                     ? EndpointQos::Liveliness::ManualByTopic
                     : EndpointQos::Liveliness::ManualByParticipant;
  e.liveliness_lease_ns = durationNs(q.m_liveliness.lease_duration);
  return e;
}

// Encodes/decodes ParticipantEntitiesInfo for one distro's generated type.
template <class InfoT, class PubSubT>
struct GraphCodec {
  static std::unique_ptr<dds::TopicDataType> type() { return std::make_unique<PubSubT>(); }

  template <class GidT>
  static void put(const Gid& g, GidT* out) {
    auto& data = out->data();
    std::fill(data.begin(), data.end(), 0);
    std::copy_n(reinterpret_cast<const char*>(g.data()), std::min(g.size(), data.size()), data.begin());
  }
  template <class GidT>
  static Gid get(const GidT& in) {
    Gid g{};
    const auto& data = in.data();
    std::copy_n(data.begin(), std::min(g.size(), data.size()), reinterpret_cast<char*>(g.data()));
    return g;
  }

  static bool write(dds::DataWriter* w, const Gid& participant, const std::vector<LocalNode>& nodes) {
    InfoT info;
    put(participant, &info.gid());
    for (const auto& n : nodes) {
      typename std::decay_t<decltype(info.node_entities_info_seq())>::value_type e;
      e.node_namespace(n.ns);
      e.node_name(n.name);
      for (const auto& r : n.readers) {
        e.reader_gid_seq().emplace_back();
        put(r, &e.reader_gid_seq().back());
      }
      for (const auto& wr : n.writers) {
        e.writer_gid_seq().emplace_back();
        put(wr, &e.writer_gid_seq().back());
      }
      info.node_entities_info_seq().push_back(std::move(e));
    }
    return w->write(&info);
  }

  // Takes every available sample; calls fn(participant gid, nodes) for each.
  static void take(dds::DataReader* r, const std::function<void(const Gid&, std::vector<AnnouncedNode>)>& fn) {
    InfoT info;
    dds::SampleInfo si;
    while (r->take_next_sample(&info, &si) == ReturnCode_t::RETCODE_OK) {
      if (!si.valid_data) continue;
      std::vector<AnnouncedNode> nodes;
      for (const auto& e : info.node_entities_info_seq()) {
        AnnouncedNode n{NodeInfo{std::string(e.node_namespace().c_str()), std::string(e.node_name().c_str())}, {}, {}};
        for (const auto& g : e.reader_gid_seq()) n.readers.push_back(get(g));
        for (const auto& g : e.writer_gid_seq()) n.writers.push_back(get(g));
        nodes.push_back(std::move(n));
      }
      fn(get(info.gid()), std::move(nodes));
    }
  }
};

using HumbleCodec =
    GraphCodec<rmw_dds_common::msg::ParticipantEntitiesInfo, rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType>;
using JazzyCodec = GraphCodec<rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_,
                              rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_PubSubType>;

}  // namespace

// ros_discovery_info reader's listener (the participant listener is a
// DataReaderListener too, so this one is a separate object).
struct GraphReaderListener : dds::DataReaderListener {
  std::function<void(dds::DataReader*)> on_data;
  void on_data_available(dds::DataReader* r) override { on_data(r); }
};

struct Context::Impl : dds::DomainParticipantListener {
  Context* self = nullptr;
  mutable std::mutex mutex;
  std::map<std::string, dds::Topic*> topics;
  std::vector<LocalNode> local_nodes;
  // A node a coordinator runs is pinned (withLockstepNode): its removal waits for every pin but its own thread's.
  struct LockstepEntry {
    Node* node = nullptr;
    int pins = 0;
  };
  std::mutex lockstep_mutex;
  std::condition_variable lockstep_unpinned;
  std::map<std::string, LockstepEntry> lockstep_nodes;
  mutable std::mutex ack_listeners_mutex;
  std::map<int, LockstepAckListener> ack_listeners;
  std::atomic<std::size_t> ack_listener_count{0};
  int next_ack_listener = 0;
  // Remote participants' announced nodes, by participant GUID prefix (as Gid).
  std::map<Gid, std::vector<AnnouncedNode>> remote_nodes;
  std::map<rtps::GUID_t, RemoteEndpoint> endpoints;
  std::map<Gid, ParticipantInfo> participants;
  dds::DataWriter* graph_writer = nullptr;
  dds::DataReader* graph_reader = nullptr;

  LocalNode* find(const std::string& ns, const std::string& name) {
    for (auto& n : local_nodes)
      if (n.ns == ns && n.name == name) return &n;
    return nullptr;
  }

  void on_participant_discovery(dds::DomainParticipant*, rtps::ParticipantDiscoveryInfo&& info) override {
    using S = rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    if (info.status == S::DISCOVERED_PARTICIPANT || info.status == S::CHANGED_QOS_PARTICIPANT) {
      std::lock_guard<std::mutex> lock(mutex);
      ParticipantInfo p;
      p.gid = gidOf(info.info.m_guid);
      p.name = info.info.m_participantName.to_string();
      const auto& ud = info.info.m_userData;
      p.user_data.assign(ud.begin(), ud.end());
      auto add = [&p](const rtps::Locator_t& l, bool multicast) {
        std::ostringstream s;
        s << l;
        p.locators.push_back({s.str(), multicast, l.kind == LOCATOR_KIND_SHM,
                              l.kind == LOCATOR_KIND_UDPv4 && rtps::IPLocator::isLocal(l)});
      };
      for (const auto& l : info.info.metatraffic_locators.unicast) add(l, false);
      for (const auto& l : info.info.metatraffic_locators.multicast) add(l, true);
      for (const auto& l : info.info.default_locators.unicast) add(l, false);
      for (const auto& l : info.info.default_locators.multicast) add(l, true);
      participants[p.gid] = std::move(p);
    }
    if (info.status == S::REMOVED_PARTICIPANT || info.status == S::DROPPED_PARTICIPANT) {
      std::lock_guard<std::mutex> lock(mutex);
      rtps::GUID_t g = info.info.m_guid;
      g.entityId = rtps::c_EntityId_RTPSParticipant;
      remote_nodes.erase(gidOf(g));
      participants.erase(gidOf(info.info.m_guid));
      for (auto it = endpoints.begin(); it != endpoints.end();) {
        it = it->second.participant == info.info.m_guid.guidPrefix ? endpoints.erase(it) : std::next(it);
      }
    }
  }

  template <class Info>
  void track(const Info& info, bool is_reader, bool discovered) {
    std::lock_guard<std::mutex> lock(mutex);
    const rtps::GUID_t guid = info.guid();
    if (discovered) {
      endpoints[guid] = {info.topicName().to_string(), info.typeName().to_string(), is_reader, guid.guidPrefix,
                         endpointQos(info.m_qos)};
    } else {
      endpoints.erase(guid);
    }
  }

  void on_subscriber_discovery(dds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override {
    using S = rtps::ReaderDiscoveryInfo::DISCOVERY_STATUS;
    track(info.info, true, info.status == S::DISCOVERED_READER || info.status == S::CHANGED_QOS_READER);
  }
  void on_publisher_discovery(dds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    using S = rtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
    track(info.info, false, info.status == S::DISCOVERED_WRITER || info.status == S::CHANGED_QOS_WRITER);
  }

  GraphReaderListener graph_listener;

  void takeGraph(dds::DataReader* reader) {
    auto store = [this](const Gid& participant, std::vector<AnnouncedNode> nodes) {
      std::lock_guard<std::mutex> lock(mutex);
      remote_nodes[participant] = std::move(nodes);
    };
    if (self->options_.distro == RosDistro::Humble) HumbleCodec::take(reader, store);
    else JazzyCodec::take(reader, store);
  }
};

Context::Context(ContextOptions options) : options_(std::move(options)), impl_(std::make_unique<Impl>()) {
  impl_->self = this;
  domain_id_ = options_.domain_id >= 0 ? options_.domain_id : 0;
  if (domain_id_ > 232) throw std::invalid_argument("domain id " + std::to_string(domain_id_) + " is out of range");

  security_ = resolveParticipantSecurity(options_.security, options_.enclave);
  if (!security_.warning.empty()) std::cerr << "[" << options_.participant_name << "] " << security_.warning << "\n";

  dds::DomainParticipantQos pqos;
  pqos.name(options_.participant_name);
  for (const auto& [name, value] : securityProperties(security_))
    pqos.properties().properties().emplace_back(name, value);
  // The enclave asked for, as rcl writes it (an override only picks the files).
  const std::string user_data = "enclave=" + options_.enclave + ";";
  pqos.user_data().data_vec(std::vector<rtps::octet>(user_data.begin(), user_data.end()));

  // Transports: UDPv4 limited to loopback (+ opened interfaces), shared memory.
  std::vector<std::string> addresses = {"127.0.0.1"};
  if (!localhostOnlyForced()) {
    for (const auto& a : options_.interfaces) {
      if (!rtps::IPLocator::isIPv4(a)) throw std::invalid_argument("interface '" + a + "' is not an IPv4 address");
      addresses.push_back(a);
    }
  }
  pqos.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  for (const auto& a : addresses) udp->interfaceWhiteList.push_back(a);
  // Unicast discovery probes this many participant indices on every peer.
  udp->maxInitialPeersRange = static_cast<uint32_t>(std::max(1, options_.max_participants_per_host));
  pqos.transport().user_transports.push_back(udp);
  if (options_.shared_memory) {
    pqos.transport().user_transports.push_back(
        std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  }

  // Discovery: unicast only. Explicit metatraffic unicast locators (port 0 is
  // filled with the well-known port of the participant index) keep Fast DDS
  // from adding its default multicast group; peers are probed by unicast.
  auto& builtin = pqos.wire_protocol().builtin;
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.initialPeersList.clear();
  for (const auto& a : addresses) {
    rtps::Locator_t loc;
    loc.kind = LOCATOR_KIND_UDPv4;
    rtps::IPLocator::setIPv4(loc, a);
    loc.port = 0;
    builtin.metatrafficUnicastLocatorList.push_back(loc);
    rtps::Locator_t user = loc;
    pqos.wire_protocol().default_unicast_locator_list.push_back(user);
  }
  std::vector<std::string> peers = {"127.0.0.1"};
  if (!localhostOnlyForced()) peers.insert(peers.end(), options_.peers.begin(), options_.peers.end());
  if (options_.hidden) peers.clear();
  for (const auto& a : peers) {
    if (!rtps::IPLocator::isIPv4(a)) throw std::invalid_argument("peer '" + a + "' is not an IPv4 address");
    rtps::Locator_t loc;
    loc.kind = LOCATOR_KIND_UDPv4;
    rtps::IPLocator::setIPv4(loc, a);
    builtin.initialPeersList.push_back(loc);
  }
  builtin.avoid_builtin_multicast = true;
  builtin.discovery_config.leaseDuration = eprosima::fastrtps::Duration_t(10, 0);
  builtin.discovery_config.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(1, 0);
  // Hidden: index 60, beyond the 32 every peer probes, and still a valid port on domain 232.
  pqos.wire_protocol().participant_id = options_.hidden ? 60 : -1;
  pqos.wire_protocol().builtin.discovery_config.initial_announcements.count = 5;
  pqos.wire_protocol().builtin.discovery_config.initial_announcements.period =
      eprosima::fastrtps::Duration_t(0, 100000000);
  pqos.transport().listen_socket_buffer_size = 1 << 21;
  pqos.transport().send_socket_buffer_size = 1 << 21;

  // Discovery callbacks only; data events stay with each reader's own listener.
  dds::StatusMask participant_mask = dds::StatusMask::all();
  participant_mask >> dds::StatusMask::data_on_readers();
  participant_mask >> dds::StatusMask::data_available();
  participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(
      static_cast<dds::DomainId_t>(domain_id_), pqos, impl_.get(), participant_mask);
  if (!participant_ && security_.secured)
    throw SecurityError("Fast DDS refused the secured participant of enclave '" + security_.enclave + "' (files in " +
                        security_.dir.string() + "; its log above says why)");
  if (!participant_)
    throw std::runtime_error("could not create the DDS participant (domain " + std::to_string(domain_id_) + ")");
  publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);

  // ros_discovery_info: writer reliable + transient local + keep last 1,
  // reader keep all (rmw_dds_common's graph cache).
  auto type = options_.distro == RosDistro::Humble ? HumbleCodec::type() : JazzyCodec::type();
  dds::Topic* graph_topic = topic("ros_discovery_info", std::move(type));
  dds::DataWriterQos wq = publisher_->get_default_datawriter_qos();
  wq.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  wq.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  wq.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  wq.history().depth = 1;
  wq.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  impl_->graph_writer = publisher_->create_datawriter(graph_topic, wq);
  dds::DataReaderQos rq = subscriber_->get_default_datareader_qos();
  rq.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  rq.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  rq.history().kind = dds::KEEP_ALL_HISTORY_QOS;
  rq.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  impl_->graph_listener.on_data = [this](dds::DataReader* r) { impl_->takeGraph(r); };
  impl_->graph_reader = subscriber_->create_datareader(graph_topic, rq, &impl_->graph_listener);
  if (!impl_->graph_writer || !impl_->graph_reader)
    throw std::runtime_error("could not create the ros_discovery_info endpoints");
  publishGraph();
}

Context::~Context() {
  if (participant_) {
    participant_->set_listener(nullptr);
    if (impl_->graph_reader) impl_->graph_reader->set_listener(nullptr);
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

Gid Context::participantGid() const { return gidOf(participant_->guid()); }

dds::Topic* Context::topic(const std::string& dds_name, std::unique_ptr<dds::TopicDataType> type) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  auto it = impl_->topics.find(dds_name);
  if (it != impl_->topics.end()) {
    if (it->second->get_type_name() != type->getName())
      throw std::invalid_argument("topic '" + dds_name + "' already has type '" + it->second->get_type_name() +
                                  "', not '" + type->getName() + "'");
    return it->second;
  }
  const std::string type_name = type->getName();
  if (!participant_->find_type(type_name).get()) {
    // Counts the samples that fail to deserialize (checked_type.hpp).
    dds::TypeSupport ts(new detail::CheckedType(std::move(type)));
    if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("could not register type " + type_name);
  }
  dds::Topic* t = participant_->create_topic(dds_name, type_name, dds::TOPIC_QOS_DEFAULT);
  if (!t) throw std::runtime_error("could not create topic " + dds_name);
  impl_->topics[dds_name] = t;
  return t;
}

namespace {
// The lockstep nodes this thread runs through withLockstepNode (nested calls run more than one).
thread_local std::vector<const Node*> t_pinned_nodes;
}  // namespace

void Context::addLockstepNode(const std::string& fully_qualified_name, Node* node) {
  std::lock_guard<std::mutex> lock(impl_->lockstep_mutex);
  impl_->lockstep_nodes[fully_qualified_name] = Impl::LockstepEntry{node, 0};
}

void Context::removeLockstepNode(const std::string& fully_qualified_name) {
  std::unique_lock<std::mutex> lock(impl_->lockstep_mutex);
  auto it = impl_->lockstep_nodes.find(fully_qualified_name);
  if (it == impl_->lockstep_nodes.end()) return;
  const Node* node = it->second.node;
  const auto own = static_cast<int>(std::count(t_pinned_nodes.begin(), t_pinned_nodes.end(), node));
  impl_->lockstep_unpinned.wait(lock, [&] {
    auto at = impl_->lockstep_nodes.find(fully_qualified_name);
    return at == impl_->lockstep_nodes.end() || at->second.node != node || at->second.pins <= own;
  });
  it = impl_->lockstep_nodes.find(fully_qualified_name);
  if (it != impl_->lockstep_nodes.end() && it->second.node == node) impl_->lockstep_nodes.erase(it);
}

bool Context::withLockstepNode(const std::string& fully_qualified_name, const std::function<void(Node&)>& f) {
  Node* node = nullptr;
  {
    std::lock_guard<std::mutex> lock(impl_->lockstep_mutex);
    auto it = impl_->lockstep_nodes.find(fully_qualified_name);
    if (it == impl_->lockstep_nodes.end()) return false;
    node = it->second.node;
    ++it->second.pins;
  }
  t_pinned_nodes.push_back(node);
  struct Unpin {
    Impl& impl;
    const std::string& name;
    const Node* node;
    ~Unpin() {
      t_pinned_nodes.pop_back();
      std::lock_guard<std::mutex> lock(impl.lockstep_mutex);
      auto it = impl.lockstep_nodes.find(name);
      if (it != impl.lockstep_nodes.end() && it->second.node == node) --it->second.pins;
      impl.lockstep_unpinned.notify_all();
    }
  } unpin{*impl_, fully_qualified_name, node};
  f(*node);
  return true;
}

int Context::addLockstepAckListener(LockstepAckListener listener) {
  std::lock_guard<std::mutex> lock(impl_->ack_listeners_mutex);
  const int id = impl_->next_ack_listener++;
  impl_->ack_listeners[id] = std::move(listener);
  impl_->ack_listener_count = impl_->ack_listeners.size();
  return id;
}

void Context::removeLockstepAckListener(int id) {
  std::lock_guard<std::mutex> lock(impl_->ack_listeners_mutex);
  impl_->ack_listeners.erase(id);
  impl_->ack_listener_count = impl_->ack_listeners.size();
}

std::size_t Context::lockstepAckListenerCount() const { return impl_->ack_listener_count.load(); }

void Context::deliverLockstepAck(const std::string& node, std::int64_t t_ns) {
  std::lock_guard<std::mutex> lock(impl_->ack_listeners_mutex);
  for (const auto& [id, listener] : impl_->ack_listeners) listener(node, t_ns);
}

void Context::addNode(const std::string& ns, const std::string& name) {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (impl_->find(ns, name))
      throw std::invalid_argument("a node named '" + fullyQualifiedNodeName(ns, name) +
                                  "' already exists in this process");
    impl_->local_nodes.push_back({ns, name, {}, {}});
  }
  publishGraph();
}

void Context::removeNode(const std::string& ns, const std::string& name) {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    auto& v = impl_->local_nodes;
    v.erase(std::remove_if(v.begin(), v.end(), [&](const LocalNode& n) { return n.ns == ns && n.name == name; }),
            v.end());
  }
  publishGraph();
}

void Context::addEndpoint(const std::string& ns, const std::string& name, const Gid& gid, bool is_reader) {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    LocalNode* n = impl_->find(ns, name);
    if (!n) return;
    (is_reader ? n->readers : n->writers).push_back(gid);
  }
  publishGraph();
}

void Context::removeEndpoint(const std::string& ns, const std::string& name, const Gid& gid, bool is_reader) {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    LocalNode* n = impl_->find(ns, name);
    if (!n) return;
    auto& v = is_reader ? n->readers : n->writers;
    v.erase(std::remove(v.begin(), v.end(), gid), v.end());
  }
  publishGraph();
}

void Context::publishGraph() {
  std::vector<LocalNode> snapshot;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    snapshot = impl_->local_nodes;
  }
  if (!impl_->graph_writer) return;
  if (options_.distro == RosDistro::Humble) HumbleCodec::write(impl_->graph_writer, participantGid(), snapshot);
  else JazzyCodec::write(impl_->graph_writer, participantGid(), snapshot);
}

std::vector<NodeInfo> Context::nodes() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::vector<NodeInfo> out;
  for (const auto& n : impl_->local_nodes) out.push_back({n.ns, n.name});
  const Gid self = gidOf(participant_->guid());
  for (const auto& [gid, nodes] : impl_->remote_nodes) {
    if (gid == self) continue;
    for (const auto& n : nodes) out.push_back(n.node);
  }
  std::sort(out.begin(), out.end(),
            [](const NodeInfo& a, const NodeInfo& b) { return a.fullyQualified() < b.fullyQualified(); });
  return out;
}

std::vector<TopicInfo> Context::topics() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::map<std::string, TopicInfo> by_name;
  for (const auto& [guid, e] : impl_->endpoints) {
    std::string ros;
    bool is_service = false;
    if (!rosTopicFromDds(e.topic, &ros, &is_service)) continue;
    TopicInfo& t = by_name[ros + (is_service ? "#srv" : "")];
    t.name = ros;
    t.type = rosTypeFromDds(e.type);
    t.is_service = is_service;
    (e.is_reader ? t.subscribers : t.publishers)++;
  }
  std::vector<TopicInfo> out;
  for (auto& [k, t] : by_name) out.push_back(t);
  return out;
}

std::vector<EndpointInfo> Context::localEndpoints(const std::string& ns, const std::string& name) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const LocalNode* node = impl_->find(ns, name);
  std::vector<EndpointInfo> out;
  if (!node) return out;
  for (const auto& [guid, e] : impl_->endpoints) {
    const Gid gid = gidOf(guid);
    const auto& mine = e.is_reader ? node->readers : node->writers;
    if (std::find(mine.begin(), mine.end(), gid) != mine.end()) out.push_back({e.topic, e.type, e.is_reader});
  }
  return out;
}

std::vector<TopicEndpoint> Context::topicEndpoints(const std::string& topic) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::vector<TopicEndpoint> out;
  for (const auto& entry : impl_->endpoints) {
    const RemoteEndpoint& e = entry.second;  // a named reference: the lambda below captures it (C++17)
    std::string ros;
    bool is_service = false;
    if (!rosTopicFromDds(e.topic, &ros, &is_service) || is_service || ros != topic) continue;
    TopicEndpoint t;
    t.type = rosTypeFromDds(e.type);
    t.is_reader = e.is_reader;
    t.gid = gidOf(entry.first);
    t.qos = e.qos;
    // As rmw_dds_common's graph cache: the node whose announcement lists the gid, else "unknown".
    t.node = {"_NODE_NAMESPACE_UNKNOWN_", "_NODE_NAME_UNKNOWN_"};
    auto owns = [&](const std::vector<Gid>& readers, const std::vector<Gid>& writers) {
      const auto& v = e.is_reader ? readers : writers;
      return std::find(v.begin(), v.end(), t.gid) != v.end();
    };
    for (const auto& n : impl_->local_nodes)
      if (owns(n.readers, n.writers)) t.node = {n.ns, n.name};
    for (const auto& [participant, nodes] : impl_->remote_nodes)
      for (const auto& n : nodes)
        if (owns(n.readers, n.writers)) t.node = n.node;
    out.push_back(std::move(t));
  }
  // Publishers first, then subscriptions, each by node as ros2 lists them.
  std::sort(out.begin(), out.end(), [](const TopicEndpoint& a, const TopicEndpoint& b) {
    if (a.is_reader != b.is_reader) return !a.is_reader;
    return a.node.fullyQualified() < b.node.fullyQualified();
  });
  return out;
}

int Context::endpointCount(const std::string& dds_topic, bool readers) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  int n = 0;
  for (const auto& [guid, e] : impl_->endpoints) {
    if (e.topic == dds_topic && e.is_reader == readers) ++n;
  }
  return n;
}

std::vector<ParticipantInfo> Context::discoveredParticipants() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::vector<ParticipantInfo> out;
  for (const auto& [gid, p] : impl_->participants) out.push_back(p);
  return out;
}

}  // namespace ironflight::framework
