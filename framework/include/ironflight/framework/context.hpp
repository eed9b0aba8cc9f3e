// Context: one DDS DomainParticipant per process, hosting one or many nodes,
// as a ROS 2 context does (rmw_fastrtps: one participant per context).
//
// - USER_DATA "enclave=/;" so the ROS 2 graph cache accepts the participant.
// - Network: loopback by default. UDPv4 restricted to 127.0.0.1 plus shared
//   memory; discovery by unicast to 127.0.0.1 only (no multicast locators are
//   announced or used). ContextOptions::interfaces opens named addresses (a
//   robot network or a test's veth) and ContextOptions::peers adds unicast
//   discovery peers there. ROS_LOCALHOST_ONLY=1 forces loopback regardless.
// - ROS_DOMAIN_ID selects the domain (ports 7400 + 250 d ...).
// - The ROS graph: ros_discovery_info (rmw_dds_common ParticipantEntitiesInfo,
//   Gid of 24 bytes for humble, 16 for jazzy) is republished on every change;
//   the remote ones are cached so tools can list nodes.
#pragma once

#include <ironflight/idl/ros_distro_id.hpp>

#include "ironflight/framework/participant_security.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

namespace eprosima::fastdds::dds {
class DomainParticipant;
class Publisher;
class Subscriber;
class Topic;
class TopicDataType;
}  // namespace eprosima::fastdds::dds

namespace ironflight::framework {

class Node;

// The distro is the IDL layer's (one definition, beside the discovery types).
using idl::parseRosDistro;
using idl::RosDistro;
using idl::toString;

// 12-byte GUID prefix + 4-byte entity id of a DDS entity.
using Gid = std::array<std::uint8_t, 16>;
// Lower-case hex, '|' between the 12-byte GUID prefix and the entity id.
std::string toString(const Gid& gid);

struct ContextOptions {
  int domain_id = -1;  // -1: domain 0 (fromEnvironment() sets ROS_DOMAIN_ID's)
  RosDistro distro = RosDistro::Humble;
  std::string enclave = "/";  // the enclave asked for (SecurityOptions::enclave_override wins)
  SecurityOptions security;   // DDS-Security (off unless enabled; participant_security.hpp)
  std::string participant_name = "ironflight";
  std::vector<std::string> interfaces;  // extra IPv4 addresses to open (empty: loopback only)
  std::vector<std::string> peers;       // extra unicast discovery peers (IPv4 addresses)
  bool shared_memory = true;
  int max_participants_per_host = 32;  // discovery peers probed per address
  // A participant nobody discovers and that discovers nobody (no peers, a participant index beyond every probe):
  // a scratch graph whose nodes must not appear in the real one (policies generated from a launch config).
  bool hidden = false;

  // Defaults from the environment: ROS_DOMAIN_ID, ROS_LOCALHOST_ONLY,
  // IRONFLIGHT_ROS_DISTRO, ROS_SECURITY_*.
  static ContextOptions fromEnvironment();
};

struct NodeInfo {
  std::string name_space;
  std::string name;
  // "/ns/name" ("/name" in the root namespace).
  std::string fullyQualified() const;
};

struct TopicInfo {
  std::string name;  // ROS name (/foo), services as their base name
  std::string type;  // ROS type (pkg/msg/Name)
  bool is_service = false;
  int publishers = 0;
  int subscribers = 0;
};

// One DDS endpoint of a node of this context, as discovery reported it.
struct EndpointInfo {
  std::string dds_topic;  // e.g. "rt/imu", "rq/plant/get_stateRequest"
  std::string dds_type;
  bool is_reader = false;
};

// The QoS an endpoint announces in discovery (what `ros2 topic info -v` prints). Durations in ns, -1 for infinite.
struct EndpointQos {
  bool reliable = true;
  bool transient_local = false;
  std::int64_t lifespan_ns = -1;
  std::int64_t deadline_ns = -1;
  enum class Liveliness { Automatic, ManualByParticipant, ManualByTopic } liveliness = Liveliness::Automatic;
  std::int64_t liveliness_lease_ns = -1;
};

// One reader or writer of a ROS topic, any participant's, with the node that announced it.
struct TopicEndpoint {
  NodeInfo node;     // {"_NODE_NAMESPACE_UNKNOWN_", "_NODE_NAME_UNKNOWN_"} when no node announced it (as rmw)
  std::string type;  // ROS type
  bool is_reader = false;
  Gid gid{};
  EndpointQos qos;
};

struct AnnouncedLocator {
  std::string text;  // e.g. "UDPv4:[127.0.0.1]:7411"
  bool multicast = false;
  bool shared_memory = false;
  bool loopback = false;
};

struct ParticipantInfo {
  Gid gid{};
  std::string name;
  std::string user_data;
  std::vector<AnnouncedLocator> locators;
};

class Context {
 public:
  // Creates the participant and the ros_discovery_info endpoints. Throws std::invalid_argument (domain id above 232,
  // bad ROS_DOMAIN_ID, an interface or peer that is not IPv4), SecurityError (security asked for and not possible
  // under Enforce, or a security file that does not verify) or std::runtime_error (Fast DDS refused).
  explicit Context(ContextOptions options = ContextOptions::fromEnvironment());
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // domainId(): the domain in use (options' -1 resolved to 0).
  const ContextOptions& options() const { return options_; }
  int domainId() const { return domain_id_; }
  // How the participant runs: secured (with which enclave's files) or not.
  const ParticipantSecurity& security() const { return security_; }
  // The Fast DDS participant and its one publisher and subscriber, owned here and shared by every node's endpoints.
  eprosima::fastdds::dds::DomainParticipant* participant() const { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  // The participant's GUID as a Gid (the gid of its ros_discovery_info message).
  Gid participantGid() const;

  // Registers a type once (by name) and finds or creates its topic.
  eprosima::fastdds::dds::Topic* topic(const std::string& dds_name,
                                       std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type);

  // Graph bookkeeping for this participant's nodes; each change republishes
  // ros_discovery_info.
  void addNode(const std::string& ns, const std::string& name);
  void removeNode(const std::string& ns, const std::string& name);
  void addEndpoint(const std::string& ns, const std::string& name, const Gid& gid, bool is_reader);
  void removeEndpoint(const std::string& ns, const std::string& name, const Gid& gid, bool is_reader);

  // Lockstep in one process (docs/architecture.md): the lockstep nodes of this participant by fully qualified name,
  // so that a coordinator here can run their ticks on its own thread. Node registers and removes itself.
  void addLockstepNode(const std::string& fully_qualified_name, Node* node);
  void removeLockstepNode(const std::string& fully_qualified_name);
  // Runs f on the lockstep node of that name if this process has one (false if not), with the node pinned: a node
  // being destroyed on another thread waits until no other thread runs f on it. f may create or destroy lockstep
  // nodes; two threads may run f on different nodes at once (the coordinator's helper thread, docs/architecture.md).
  bool withLockstepNode(const std::string& fully_qualified_name, const std::function<void(Node&)>& f);

  // Acknowledgements of driven nodes without the wire: the coordinator and the mission runner of this process read
  // /lockstep/ack with a DDS reader and also listen here; a driven node whose ack writer has no other reader than
  // theirs hands its ack to these listeners instead of writing it (Node::lockstepAfterWork). A listener must not call
  // into this Context. Returns the id removeLockstepAckListener takes.
  using LockstepAckListener = std::function<void(const std::string& node, std::int64_t t_ns)>;
  int addLockstepAckListener(LockstepAckListener listener);
  void removeLockstepAckListener(int id);
  std::size_t lockstepAckListenerCount() const;
  // Calls every listener (under the listeners' lock: removal waits for it).
  void deliverLockstepAck(const std::string& node, std::int64_t t_ns);

  // The ROS graph as seen from here: every node of every participant that
  // announced itself (this one included).
  std::vector<NodeInfo> nodes() const;
  // Every ROS topic and service known from DDS discovery (and local endpoints).
  std::vector<TopicInfo> topics() const;
  // The endpoints of local node `ns`/`name` that discovery has reported so far (empty for an unknown node).
  std::vector<EndpointInfo> localEndpoints(const std::string& ns, const std::string& name) const;
  // Every reader and writer of ROS topic `topic` ("/demo/chatter") discovery knows of: writers first, by node.
  std::vector<TopicEndpoint> topicEndpoints(const std::string& topic) const;
  // How many remote (or local) readers, or writers, on this DDS topic discovery knows of.
  int endpointCount(const std::string& dds_topic, bool readers) const;

  // Remote participants discovered so far, with the locators they announce.
  std::vector<ParticipantInfo> discoveredParticipants() const;

  struct Impl;

 private:
  void publishGraph();

  ContextOptions options_;
  ParticipantSecurity security_;
  int domain_id_ = 0;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ironflight::framework
