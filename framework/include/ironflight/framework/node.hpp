// Node: a named participant of the ROS graph (not a DDS entity), with typed
// publishers, subscriptions, service servers and clients, timers and
// parameters. Topic and service names follow ROS 2 rules (names.hpp); types
// are fastddsgen -typeros2 PubSubTypes, e.g. sensor_msgs::msg::ImuPubSubType.
//
//   Context ctx;                       // one per process
//   Node node(ctx, "estimator", {.name_space = "/robot"});
//   auto pub = node.createPublisher<nav_msgs::msg::OdometryPubSubType>("odom", QosProfile::defaults());
//   auto sub = node.createSubscription<sensor_msgs::msg::ImuPubSubType>("imu", QosProfile::sensorData(),
//       [](const sensor_msgs::msg::Imu& m) { ... });
//   Executor exec; exec.add(node); exec.spin();
#pragma once

#include <chrono>
#include <deque>
#include <functional>
#include <future>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <typeinfo>
#include <vector>

#include "ironflight/framework/clock.hpp"
#include "ironflight/framework/context.hpp"
#include "ironflight/framework/executor.hpp"
#include "ironflight/framework/input_checks.hpp"
#include "ironflight/framework/logging.hpp"
#include "ironflight/framework/names.hpp"
#include "ironflight/framework/parameters.hpp"
#include "ironflight/framework/qos.hpp"

namespace eprosima::fastdds::dds {
class DataWriter;
class DataReader;
class SampleInfo;
}  // namespace eprosima::fastdds::dds

namespace ironflight::framework {

class Node;

// Where a subscription's callback runs. Executor (default): on the node's
// executor, serialised with its timers, as rclcpp does. Middleware: directly in
// Fast DDS's receive thread, as a raw DataReaderListener does — no thread hop,
// lowest latency, but the callback runs concurrently with the node's timers
// (guard shared state) and outside lockstep's per-tick bookkeeping.
enum class CallbackThread { Executor, Middleware };

// Which kind of callback threw (Node::onCallbackException).
enum class CallbackKind { Timer, Subscription, Service };

// ---- untyped cores (node.cpp) ---------------------------------------------

class SubscriptionBase;
class WriterMatches;  // the readers a DataWriter is matched with

class PublisherBase {
 public:
  // Creates the DataWriter on the node's resolved (expanded, remapped) topic and announces it in the ROS graph. Throws
  // NameError (bad name), std::invalid_argument (topic has another type), std::runtime_error (Fast DDS refused).
  // message_type: the C++ type writeRaw's samples have, for typed delivery in one process; null for CDR (generic).
  PublisherBase(Node& node, const std::string& topic, std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type,
                const QosProfile& qos, const std::type_info* message_type = nullptr);
  virtual ~PublisherBase();
  // The resolved topic name (absolute, after remapping) and the DataWriter's GID as announced in ros_discovery_info.
  const std::string& topicName() const { return topic_; }
  Gid gid() const { return gid_; }
  // Readers (local and remote) currently matched with the writer.
  int matchedSubscriptions() const;
  // Samples handed over as objects to typed subscriptions of this process, without DDS (docs/architecture.md, "Typed
  // delivery in one process"); each one counts once, whatever the number of readers.
  std::uint64_t intraProcessSamples() const { return intra_process_samples_.load(); }
  // Managed publishers (lifecycle nodes) drop data while the node is inactive.
  void setEnabled(bool on) { enabled_ = on; }
  bool enabled() const { return enabled_; }

 protected:
  // Writes one sample, stamped with the simulated tick in lockstep; false when the node is stalled or the write fails.
  // When every reader matched with the writer is a typed subscription of this process, the sample is handed to them
  // as an object instead (docs/architecture.md, "Typed delivery in one process").
  bool writeRaw(void* sample);

 private:
  friend class Node;
  struct IntraProcessTargets {
    std::vector<std::weak_ptr<SubscriptionBase>> objects;     // typed subscriptions of the same C++ type
    std::vector<std::weak_ptr<SubscriptionBase>> serialized;  // generic ones (CDR)
  };
  // The subscriptions of this process that are every reader matched with the writer, or null when a reader is of
  // another process or cannot take the sample (another C++ type, not started yet). Rebuilt when the matches or the
  // process's subscriptions change.
  std::shared_ptr<const IntraProcessTargets> intraProcessTargets();

  Node& node_;
  std::string topic_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::unique_ptr<WriterMatches> matches_;
  Gid gid_{};
  // Typed delivery: the samples' type (null: CDR), and whether the QoS allows it (volatile, automatic liveliness,
  // no deadline or lifespan: nothing a reader could observe of the writer's DDS traffic is lost).
  const std::type_info* message_type_ = nullptr;
  bool intra_process_qos_ = false;
  std::atomic<std::uint64_t> intra_process_samples_{0};
  std::atomic<bool> wrote_through_dds_{false};  // since the last objects handed over
  std::mutex targets_mutex_;
  std::shared_ptr<const IntraProcessTargets> targets_;
  std::uint64_t targets_matches_generation_ = ~0ULL, targets_registry_generation_ = ~0ULL;
  std::atomic<bool> enabled_{true};
  bool runs_while_stalled_ = false;  // the lockstep ack (Node::setStalled)
  // Lockstep: samples carry the simulated tick as source timestamp; not /rosout's, whose lifespan (10 s) would then
  // expire every sample at once.
  bool lockstep_stamped_ = true;
  // Volatile durability: a sample nobody is matched to reach now is never delivered, so it is not written at all
  // (saves its serialisation; the plant's 1 kHz ground truth often has no reader).
  bool durability_volatile_ = true;
};

class ReaderCore;  // listener that marks an Executable ready

class SubscriptionBase : public Executable {
 public:
  // Creates the DataReader on the resolved topic (no callback before start()); throws as PublisherBase's constructor.
  SubscriptionBase(Node& node, const std::string& topic, std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type,
                   const QosProfile& qos);
  ~SubscriptionBase() override;
  // The resolved topic name (absolute, after remapping) and the DataReader's GID as announced in ros_discovery_info.
  const std::string& topicName() const { return topic_; }
  Gid gid() const { return gid_; }
  // Writers (local and remote) currently matched with the reader.
  int matchedPublishers() const;
  // Samples lost by DDS or dropped while held (for health).
  std::uint64_t lostSamples() const;
  // Samples refused: malformed CDR (failed to deserialize) or rejected by the
  // callback (it threw, e.g. InputRejected from input_checks.hpp).
  std::uint64_t malformedSamples() const { return malformed_.load(); }
  std::uint64_t rejectedSamples() const { return rejected_.load(); }
  // Attaches the listener once the object is owned by a shared_ptr (and, for a typed subscription, registers it for
  // typed delivery in one process).
  void start(const std::shared_ptr<Executable>& self, CallbackThread where = CallbackThread::Executor);
  // Typed delivery in one process (docs/architecture.md): the C++ type of message the subscription takes as an object
  // (SerializedMessage: CDR, for a generic one), or null.
  virtual const std::type_info* intraProcessType() const { return nullptr; }
  // Queues a copy of *message (of intraProcessType()), published at simulated time stamp_ns (0: unstamped), and
  // signals it as the reader's listener signals a DDS sample. Called on the publisher's thread. reader_first: the
  // publisher wrote through DDS before, so samples still in the reader are queued ahead (they are older).
  virtual void takeIntraProcess(std::int64_t stamp_ns, const void* message, bool reader_first);

 protected:
  // Derived classes call this first in their destructor: no callback may
  // reach members that are already destroyed.
  void detachListener();
  // Takes one sample into `sample`; returns false when none is left.
  bool takeRaw(void* sample, eprosima::fastdds::dds::SampleInfo* info);
  // The Fast DDS reader, owned by this subscription: for status queries (the recorder's incompatible-QoS count).
  eprosima::fastdds::dds::DataReader* reader() const { return reader_; }
  // Lockstep delivery (docs/architecture.md): the simulated tick a sample was
  // published in (its source timestamp, set by lockstep publishers), or -1
  // for a sample from outside the loop (the plant, tools, wall-clock time).
  std::int64_t lockstepTag(const eprosima::fastdds::dds::SampleInfo& info) const;
  // Whether a sample of that tag may reach the callback now: a lockstep node
  // sees what other nodes published in tick t only from tick t + 1 on.
  bool deliverable(std::int64_t tag) const;
  bool paused() const;  // the node is stalled (fault injection): take nothing
  // A lockstep node takes samples only at /clock, in its own thread's drain
  // (Node::deliverInputs), one subscription after the other in a fixed
  // order: executor threads racing for samples as they arrive would hand
  // them on in a different order each run. Before the first /clock: always.
  bool mayTakeNow() const;
  // A held lockstep sample dropped because kMaxHeldSamples were held; counted in lostSamples().
  void countHeldDropped() { ++held_dropped_; }
  // Runs the callback on one sample; an exception rejects the sample (counted
  // and logged via the node) instead of reaching the executor. Anything but
  // InputRejected (the way a component refuses a sample) is also a fault of the
  // callback: the node hears of it (Node::onCallbackException; a lifecycle node
  // goes through error processing).
  template <class F>
  void deliver(F&& callback) {
    try {
      callback();
    } catch (const InputRejected& e) {
      reject(e.what());
    } catch (const std::exception& e) {
      reject(e.what());
      callbackFailed(e.what());
    } catch (...) {
      reject("unknown exception");
      callbackFailed("unknown exception");
    }
  }
  // Reports a callback's exception to the node (Node::onCallbackException, CallbackKind::Subscription).
  void callbackFailed(const std::string& what);
  // Counts one rejected sample and reports it to the node (Node::noteRejectedInput logs it).
  void reject(const std::string& reason);
  static constexpr std::size_t kMaxHeldSamples = 10000;
  // Records a sample handed to the callback when IRONFLIGHT_LOCKSTEP_TRACE is set.
  void traceDelivery(void* sample, std::int64_t tag) const;
  // Typed delivery: the lockstep tag of an object published at stamp_ns (as lockstepTag for its DDS sample), the most
  // objects kept waiting (the reader's history depth), and the signal of an arrival (the reader listener's).
  std::int64_t intraProcessTag(std::int64_t stamp_ns) const;
  std::size_t intraProcessDepth() const { return intra_process_depth_; }
  // Wakes the subscription for objects queued by takeIntraProcess: queued on the executor, or, for a Middleware
  // callback, executeIntraProcess() at once (never the reader: Fast DDS takes its lock before the listener's, the
  // publisher's thread would take them the other way round).
  void signalArrival();
  // Hands the queued objects (and held samples that became deliverable) to the callback, without the reader.
  virtual bool executeIntraProcess() { return false; }

 private:
  friend class Node;
  Node& node_;
  std::string topic_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::size_t intra_process_depth_ = kMaxHeldSamples;
  bool intra_process_registered_ = false;
  std::unique_ptr<ReaderCore> listener_;
  Gid gid_{};
  bool runs_while_stalled_ = false;  // the lockstep /clock (Node::setStalled)
  std::atomic<std::uint64_t> held_dropped_{0};
  std::atomic<std::uint64_t> malformed_{0};
  std::atomic<std::uint64_t> rejected_{0};
};

// ---- typed endpoints -------------------------------------------------------

template <class PubSubT>
class Publisher : public PublisherBase {
 public:
  using Message = typename PubSubT::type;
  // Use Node::createPublisher instead: it registers the publisher with the node (a lifecycle node manages it).
  Publisher(Node& node, const std::string& topic, const QosProfile& qos)
      : PublisherBase(node, topic, std::make_unique<PubSubT>(), qos, &typeid(Message)) {}
  // Returns false when dropped (inactive managed publisher) or not written.
  bool publish(const Message& m) { return enabled() && writeRaw(const_cast<Message*>(&m)); }
};

template <class PubSubT>
class Subscription : public SubscriptionBase {
 public:
  using Message = typename PubSubT::type;
  using Callback = std::function<void(const Message&)>;
  // Use Node::createSubscription instead: it keeps the subscription in the node and start()s it.
  Subscription(Node& node, const std::string& topic, const QosProfile& qos, Callback cb)
      : SubscriptionBase(node, topic, std::make_unique<PubSubT>(), qos), callback_(std::move(cb)) {}
  ~Subscription() override { detachListener(); }
  // Hands every sample available (lockstep: every deliverable one, holding the rest) to the callback, on the caller's
  // thread; returns whether the callback ran (subscription_impl.hpp).
  bool execute() override;
  const std::type_info* intraProcessType() const override { return &typeid(Message); }
  void takeIntraProcess(std::int64_t stamp_ns, const void* message, bool reader_first) override;

 private:
  bool executeIntraProcess() override;
  // A sample's way to the callback (in arrival order, once taken): now, or held behind the earlier ones.
  bool accept(std::int64_t tag, Message& m);
  // The held samples that became deliverable, then the objects handed over (execute's first part).
  bool deliverHeldAndHandedOver();

  Callback callback_;
  // Samples published in the current tick of a lockstep loop, held for the next one.
  std::deque<std::pair<std::int64_t, Message>> held_;
  // Objects handed over in this process (takeIntraProcess), not taken yet; execute() swaps them into taking_.
  std::mutex intra_mutex_;
  std::deque<std::pair<std::int64_t, Message>> intra_, taking_;
};

// A request's identity as rmw_fastrtps builds it (writer GUID + sequence number).
struct RequestId {
  std::array<std::uint8_t, 16> writer_guid{};
  std::int64_t sequence = 0;
};

class ServiceBase : public Executable {
 public:
  // Creates the request reader and reply writer on rq/<service>Request and rr/<service>Reply, as rmw_fastrtps names
  // them; throws as PublisherBase's constructor.
  ServiceBase(Node& node, const std::string& service, std::unique_ptr<eprosima::fastdds::dds::TopicDataType> req,
              std::unique_ptr<eprosima::fastdds::dds::TopicDataType> resp, const QosProfile& qos);
  ~ServiceBase() override;
  // The resolved service name (absolute, after remapping).
  const std::string& serviceName() const { return service_; }
  // Attaches the request listener (requests are answered on the node's executor) and queues a first pass.
  void start(const std::shared_ptr<Executable>& self);

 protected:
  // As SubscriptionBase's: the derived destructor calls it first.
  void detachListener();
  // Takes the next valid request and its id; false when none is left or the node is stalled (requests wait).
  bool takeRequest(void* request, RequestId* id);
  // Writes the reply for `id`, first waiting up to 500 ms for the client's reply reader to match; false if not written.
  bool sendReply(void* response, const RequestId& id);

 private:
  Node& node_;
  std::string service_;
  eprosima::fastdds::dds::DataReader* request_reader_ = nullptr;
  eprosima::fastdds::dds::DataWriter* reply_writer_ = nullptr;
  std::unique_ptr<ReaderCore> listener_;
  std::unique_ptr<WriterMatches> reply_matches_;
  Gid reader_gid_{}, writer_gid_{};
};

template <class RequestPubSubT, class ResponsePubSubT>
class Service : public ServiceBase {
 public:
  using Request = typename RequestPubSubT::type;
  using Response = typename ResponsePubSubT::type;
  using Callback = std::function<void(const Request&, Response&)>;
  // Use Node::createService instead: it keeps the service in the node and start()s it.
  Service(Node& node, const std::string& name, Callback cb, const QosProfile& qos = QosProfile::services())
      : ServiceBase(node, name, std::make_unique<RequestPubSubT>(), std::make_unique<ResponsePubSubT>(), qos),
        callback_(std::move(cb)) {}
  ~Service() override { detachListener(); }
  // Answers every waiting request: the callback fills the response, which is sent back to the requester. An exception
  // from the callback propagates to the executor, which reports it (Node::onCallbackException): that request gets no
  // reply, the next ones are answered.
  bool execute() override {
    bool any = false;
    Request req;
    RequestId id;
    while (takeRequest(&req, &id)) {
      Response resp;
      callback_(req, resp);
      sendReply(&resp, id);
      any = true;
    }
    return any;
  }

 private:
  Callback callback_;
};

class ClientBase : public Executable {
 public:
  // Creates the request writer and reply reader (rmw_fastrtps's rq/...Request, rr/...Reply); throws as ServiceBase's.
  ClientBase(Node& node, const std::string& service, std::unique_ptr<eprosima::fastdds::dds::TopicDataType> req,
             std::unique_ptr<eprosima::fastdds::dds::TopicDataType> resp, const QosProfile& qos);
  ~ClientBase() override;
  // The resolved service name (absolute, after remapping).
  const std::string& serviceName() const { return service_; }
  // A server is there: its request reader and reply writer are matched.
  bool serviceIsReady() const;
  // Polls serviceIsReady() every 10 ms on the calling thread until it holds or `timeout` (wall time) passes.
  bool waitForService(std::chrono::nanoseconds timeout) const;
  // Attaches the reply listener: replies are matched in Fast DDS's receive thread, no executor needed.
  void start(const std::shared_ptr<Executable>& self);

 protected:
  // As SubscriptionBase's: the derived destructor calls it first.
  void detachListener();
  // Sends a request; returns its sequence number (or -1).
  std::int64_t sendRequest(void* request);
  // Takes one reply addressed to this client; returns its sequence number or -1.
  std::int64_t takeReply(void* response);

 private:
  Node& node_;
  std::string service_;
  eprosima::fastdds::dds::DataWriter* request_writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* reply_reader_ = nullptr;
  std::unique_ptr<ReaderCore> listener_;
  Gid reader_gid_{}, writer_gid_{};
};

template <class RequestPubSubT, class ResponsePubSubT>
class Client : public ClientBase {
 public:
  using Request = typename RequestPubSubT::type;
  using Response = typename ResponsePubSubT::type;
  // Use Node::createClient instead: it keeps the client in the node and start()s it.
  Client(Node& node, const std::string& name, const QosProfile& qos = QosProfile::services())
      : ClientBase(node, name, std::make_unique<RequestPubSubT>(), std::make_unique<ResponsePubSubT>(), qos) {}
  ~Client() override { detachListener(); }

  // Replies are matched to requests here, not in an executor: call() works
  // from any thread, including a callback of another entity.
  std::shared_future<Response> asyncSend(const Request& req) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::int64_t seq = sendRequest(const_cast<Request*>(&req));
    std::promise<Response> p;
    auto f = p.get_future().share();
    if (seq < 0) {
      p.set_exception(std::make_exception_ptr(std::runtime_error("request to " + serviceName() + " not sent")));
      return f;
    }
    pending_.emplace(seq, std::move(p));
    return f;
  }
  // Sends and waits for the reply; nullopt on timeout.
  std::optional<Response> call(const Request& req, std::chrono::nanoseconds timeout) {
    auto f = asyncSend(req);
    if (f.wait_for(timeout) != std::future_status::ready) return std::nullopt;
    try {
      return f.get();
    } catch (...) {
      return std::nullopt;
    }
  }
  // Fulfils the pending future of every reply taken (in Fast DDS's thread); replies to no pending request are dropped.
  bool execute() override {
    bool any = false;
    Response resp;
    std::int64_t seq;
    while ((seq = takeReply(&resp)) >= 0) {
      std::lock_guard<std::mutex> lock(mutex_);
      auto it = pending_.find(seq);
      if (it != pending_.end()) {
        it->second.set_value(resp);
        pending_.erase(it);
      }
      any = true;
    }
    return any;
  }

 private:
  std::mutex mutex_;
  std::map<std::int64_t, std::promise<Response>> pending_;
};

// When a timer first fires: one period after it is armed (rclcpp's
// behaviour), or at the next multiple of its period on its clock, so that
// timers of different nodes with the same period tick together (jet control
// and the flight controller's 10 Hz throttle grid, whatever their start time).
enum class TimerPhase { FromStart, AlignedToPeriod };

class Timer : public Executable {
 public:
  // Use Node::createTimer or createWallTimer instead (they tie the timer to the node's stall flag and executor).
  // Throws std::invalid_argument unless period > 0.
  Timer(Clock clock, std::chrono::nanoseconds period, std::function<void()> cb,
        TimerPhase phase = TimerPhase::FromStart);
  // The first call arms the timer (no callback); later ones run the callback when due, skipping missed periods.
  // Never due on a simulated clock before the first /clock, nor while cancelled or the node is stalled.
  bool execute() override;
  // Whether execute() would do something now: the timer is not armed yet, or its next run is due.
  bool isDue() const override;
  // Steady-clock time of the next run (now if not armed); false for simulated-time, cancelled or stalled timers.
  bool nextWallDeadline(std::chrono::steady_clock::time_point* t) const override;
  // No run after this one (a run in progress finishes); a cancelled timer cannot be restarted.
  void cancel() { cancelled_ = true; }
  // As created: a late run does not shift the grid of due times.
  std::chrono::nanoseconds period() const { return period_; }
  // The time the run in progress (or the last one) was due [ns, the timer's
  // clock]: a late run started after it.
  std::int64_t dueNs() const;

 private:
  friend class Node;
  bool stalled() const { return stalled_ && stalled_->load(); }
  std::shared_ptr<const std::atomic<bool>> stalled_;  // the owning node's Node::setStalled flag
  Clock clock_;
  std::chrono::nanoseconds period_;
  std::function<void()> callback_;
  TimerPhase phase_ = TimerPhase::FromStart;
  std::int64_t next_ns_ = 0;
  std::int64_t due_ns_ = 0;
  bool started_ = false;
  std::atomic<bool> cancelled_{false};
  mutable std::mutex mutex_;
};

// ---- the node ----------------------------------------------------------------

struct NodeOptions {
  std::string name_space = "/";
  std::vector<std::string> remappings;  // "from:=to" rules
  ParameterOverrides parameter_overrides;
  bool use_sim_time = false;
  // Lockstep (docs/architecture.md): simulated time from a reliable /clock,
  // and an acknowledgement on /lockstep/ack once the node's work for each
  // tick is done. Implies use_sim_time. Also set by the parameter "lockstep".
  bool lockstep = false;
  // The six rcl_interfaces parameter services and the /parameter_events publisher (rclcpp's
  // start_parameter_services and start_parameter_event_publisher). Off for the tools' and the launcher's own hidden
  // nodes: they declare nothing, and a secured tool's enclave then needs no grant for them.
  bool start_parameter_services = true;
  // Every log line at or above the threshold also published as rcl_interfaces/msg/Log on /rosout (rclcpp's
  // enable_rosout). Off for the tools' and the launcher's own hidden nodes.
  bool enable_rosout = true;
  // The logger's threshold; unset: configuredLogLevel() of the node's logger name (setLogLevels, IRONFLIGHT_LOG_LEVEL).
  std::optional<LogLevel> log_level;
};

// Options of a tool's or the launcher's own hidden node (CLI verbs, lifecycle manager, mission runner, recorder):
// it declares nothing, so it serves no parameter services, and its lines reach the console only (no /rosout).
inline NodeOptions toolNodeOptions() {
  NodeOptions o;
  o.start_parameter_services = false;
  o.enable_rosout = false;
  return o;
}

class Node {
 public:
  // Registers the node in the context (throws std::invalid_argument if the name is taken in this process, NameError if
  // invalid); parameter overrides use_sim_time/lockstep win over options; either one subscribes the node to /clock.
  Node(Context& context, const std::string& name, const NodeOptions& options = {});
  virtual ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  // Name and namespace after __node/__ns remapping; fullyQualifiedName() joins them ("/ns/name", "/name").
  const std::string& name() const { return name_; }
  const std::string& nameSpace() const { return namespace_; }
  std::string fullyQualifiedName() const { return fullyQualifiedNodeName(namespace_, name_); }
  // The context (DDS participant) the node lives in; it must outlive the node.
  Context& context() { return context_; }
  // The node's ready entities, drained by the executor it is added to; queuePtr() for listeners that share it.
  CallbackQueue& queue() { return *queue_; }
  const std::shared_ptr<CallbackQueue>& queuePtr() const { return queue_; }
  // ROS time: simulated (from /clock) with use_sim_time or lockstep, else system time; 0 before the first /clock.
  const Clock& clock() const { return clock_; }
  // The node's logger, named as rclcpp names it (nodeLoggerName: "robot.fc"), stamped with clock(); its lines are
  // published on /rosout unless NodeOptions::enable_rosout is off.
  Logger& logger() const { return *logger_; }
  // A timer, subscription or service callback of this node threw (an InputRejected excepted): Node logs it at ERROR
  // (a subscription's is already logged as a rejected sample) and the callback's run is skipped; LifecycleNode also
  // takes the node through error processing. Called on the thread that ran the callback.
  virtual void onCallbackException(CallbackKind kind, const std::string& where, const std::string& what);
  // The node's parameters, seeded from NodeOptions::parameter_overrides, served as rclcpp serves them:
  // ~/list_parameters, ~/get_parameters, ~/set_parameters, ~/set_parameters_atomically, ~/describe_parameters,
  // ~/get_parameter_types (rcl_interfaces/srv/*), each change announced on /parameter_events.
  Parameters& parameters() { return parameters_; }
  // As ~/set_parameters: each assignment on its own, checked (Parameters::check), offered to onSetParameter, then
  // stored; one result per assignment. Every value stored is announced on /parameter_events. Thread-safe.
  std::vector<ParameterSetResult> setParameters(const std::vector<ParameterAssignment>& assignments);
  // As ~/set_parameters_atomically: all or none; the first refusal is the result and nothing is stored.
  ParameterSetResult setParametersAtomically(const std::vector<ParameterAssignment>& assignments);

  // Expands (~, relative, substitutions) and remaps a topic or service name.
  std::string resolveName(const std::string& name) const;

  // The caller owns the publisher (the node keeps it weakly); a lifecycle node's publish only while it is active.
  template <class PubSubT>
  std::shared_ptr<Publisher<PubSubT>> createPublisher(const std::string& topic, const QosProfile& qos = {}) {
    auto p = std::make_shared<Publisher<PubSubT>>(*this, topic, qos);
    registerPublisher(p);
    return p;
  }
  // The callback runs on the node's executor, or in Fast DDS's thread with CallbackThread::Middleware; an exception it
  // throws rejects the sample (rejectedSamples) and does not reach the executor.
  template <class PubSubT>
  std::shared_ptr<Subscription<PubSubT>> createSubscription(const std::string& topic, const QosProfile& qos,
                                                            typename Subscription<PubSubT>::Callback cb,
                                                            CallbackThread where = CallbackThread::Executor) {
    auto s = std::make_shared<Subscription<PubSubT>>(*this, topic, qos, std::move(cb));
    keep(s);
    s->start(s, where);
    return s;
  }
  // The callback runs on the node's executor and fills the response, which is sent back to the requester.
  template <class ReqT, class RespT>
  std::shared_ptr<Service<ReqT, RespT>> createService(const std::string& name,
                                                      typename Service<ReqT, RespT>::Callback cb,
                                                      const QosProfile& qos = QosProfile::services()) {
    auto s = std::make_shared<Service<ReqT, RespT>>(*this, name, std::move(cb), qos);
    keep(s);
    s->start(s);
    return s;
  }
  // Replies are matched in Fast DDS's thread: Client::call() may block in any thread, a callback of this node included.
  template <class ReqT, class RespT>
  std::shared_ptr<Client<ReqT, RespT>> createClient(const std::string& name,
                                                    const QosProfile& qos = QosProfile::services()) {
    auto c = std::make_shared<Client<ReqT, RespT>>(*this, name, qos);
    keep(c);
    c->start(c);
    return c;
  }
  // A timer on the node's ROS clock (simulated time when use_sim_time is set).
  std::shared_ptr<Timer> createTimer(std::chrono::nanoseconds period, std::function<void()> cb,
                                     TimerPhase phase = TimerPhase::FromStart);
  // A timer on the steady wall clock, whatever use_sim_time says.
  std::shared_ptr<Timer> createWallTimer(std::chrono::nanoseconds period, std::function<void()> cb);

  // Keeps an entity created outside the create* helpers (generic endpoints).
  void adopt(const std::shared_ptr<Executable>& e) { keep(e); }
  // Lets go of an entity the node keeps (created by a create* helper or adopted): a timer is no longer polled, and the
  // entity is destroyed with the caller's last reference (reset it too: a subscription still held keeps taking
  // samples). What a component's on_cleanup does with what on_configure created, so that the next configure's
  // endpoints are the only ones.
  void release(const std::shared_ptr<Executable>& e);

  // Every timer and entity of the node, for executors.
  // A snapshot, rebuilt only when the set changes (executors read it on
  // every pass: no copy, no allocation on the hot path).
  using ExecutableList = std::vector<std::shared_ptr<Executable>>;
  std::shared_ptr<const ExecutableList> executables();

  // Lockstep: called by the executor after each pass; acknowledges the
  // current tick once nothing of this node is due, queued or running any
  // more (with several executor threads another one may still be running
  // the node's callback for the tick: its outputs must be out first).
  void lockstepAfterWork();
  // Counts a callback of this node running on an executor thread (scope).
  class WorkInFlight {
   public:
    explicit WorkInFlight(Node& n) : n_(n) { n_.work_in_flight_.fetch_add(1); }
    ~WorkInFlight() { n_.work_in_flight_.fetch_sub(1); }
    WorkInFlight(const WorkInFlight&) = delete;
    WorkInFlight& operator=(const WorkInFlight&) = delete;

   private:
    Node& n_;
  };
  // Whether the node runs in lockstep (NodeOptions::lockstep or the "lockstep" parameter override).
  bool lockstep() const { return lockstep_ack_ != nullptr; }
  // Held by the executor while it runs a callback of a lockstep node.
  std::mutex& lockstepCallbackMutex() { return lockstep_callback_mutex_; }
  // In-process fast path (docs/architecture.md, "Lockstep in one process"): a lockstep coordinator of this process
  // runs the node's ticks on its own thread. While driven, executors leave the node alone and a sample, request or
  // resumption queued for it wakes `wake` (the coordinator) instead of the executor; null hands it back to its
  // executor. Called by LockstepCoordinator.
  void setDriven(std::shared_ptr<Notifier> wake);
  bool driven() const { return driven_.load(); }
  // Runs every queued entity and due timer of the node on the calling thread, pass after pass as an executor does,
  // until nothing is left, then acknowledges the tick if it is done (lockstepAfterWork).
  void runDrivenWork();
  // Executor::add/remove: the executor's notifier (null: none); a driven node keeps it for setDriven(nullptr).
  void attachExecutorNotifier(std::shared_ptr<Notifier> n);
  // Lockstep: samples of other lockstep nodes tagged (published) before this
  // simulated time reach the callbacks; later ones are held (docs/architecture.md).
  std::int64_t deliveryHorizon() const { return delivery_horizon_.load(); }
  // The resolved topics of the node's live publishers, and a count that changes whenever the node gains or lets go of
  // an entity or publisher (LockstepCoordinator: which participants publish to the coordinator's own node).
  std::vector<std::string> publishedTopics();
  std::uint64_t entityGeneration() const { return entity_generation_.load(); }

  // Fault injection: a hung component in a live process. While stalled, the
  // node's timers do not fire, its subscriptions and services take nothing
  // (samples and requests wait in their readers, up to their history depth),
  // and its publishers publish nothing (a lifecycle node's heartbeat stops
  // too). The lockstep /clock subscription and ack keep working, so
  // simulated time goes on. setStalled(false) resumes: due timers fire on the
  // next pass (missed periods skipped), waiting samples are taken. Clients
  // are not affected. Do not stall a lockstep coordinator's node.
  // stalled(): whether it is stalled now, by setStalled or by a stallDuring window.
  void setStalled(bool stalled);
  bool stalled() const { return stalled_->load(); }
  // The same, deterministic in simulated time (use_sim_time or lockstep
  // nodes; throws std::logic_error otherwise): stalled for every tick t with
  // from_ns <= t < until_ns, decided as each /clock tick arrives and before
  // the node's work for it. Inputs published before /clock(from_ns) are
  // still taken; at /clock(until_ns) the node resumes. Replaces any earlier
  // window; setStalled() is overridden at the next tick while one is set.
  void stallDuring(std::int64_t from_ns, std::int64_t until_ns = std::numeric_limits<std::int64_t>::max());

  // Inputs refused by this node's subscriptions (malformed CDR, rejected by
  // a callback), since the node was created; reported in lifecycle heartbeats.
  std::uint64_t rejectedInputs() const { return rejected_inputs_.load(); }
  // Counts `count` refused samples on `topic`; logs the first of each kind of
  // refusal on the topic and each time the topic's count reaches a power of ten.
  void noteRejectedInput(const std::string& topic, const std::string& reason, std::uint64_t count = 1);

  // Entity bookkeeping for the graph (called by endpoints).
  void announceEndpoint(const Gid& gid, bool is_reader);
  void withdrawEndpoint(const Gid& gid, bool is_reader);

 protected:
  // Called by createPublisher; LifecycleNode overrides it to manage the publisher (enabled only while active).
  virtual void registerPublisher(const std::shared_ptr<PublisherBase>& p) { keepPublisher(p); }
  // Records the publisher weakly: its owner (the caller of createPublisher) keeps it alive.
  void keepPublisher(const std::shared_ptr<PublisherBase>& p);
  // Offered each checked value of a set before it is stored; a refusal (successful = false) carries the reason the
  // client sees. Node accepts everything; LifecycleNode refuses while active. Runs on the thread serving the request.
  virtual ParameterSetResult onSetParameter(const std::string& name, const YAML::Node& value);

 private:
  void keep(const std::shared_ptr<Executable>& e);
  // The entity set changed: both snapshots are rebuilt on their next use. Caller holds mutex_.
  void entitiesChanged();
  // Lockstep, at /clock(t) before the node's time moves: every subscription
  // takes what is in its reader and hands on what was published before the
  // delivery horizon (t).
  void deliverInputs();
  // Notifies the executor if a timer of the node is due (simulated time moved on).
  void wakeIfTimerDue();
  // The six rcl_interfaces services and the /parameter_events publisher (node.cpp).
  struct ParameterServices;
  // The set lock always; the services and /parameter_events only when `serve`.
  void createParameterServices(bool serve);
  // Stores checked and accepted assignments and announces them on /parameter_events.
  void storeParameters(const std::vector<ParameterAssignment>& assignments);

  Context& context_;
  std::string name_;
  std::string namespace_;
  Remapper remapper_;
  std::shared_ptr<CallbackQueue> queue_;
  Clock clock_;
  std::unique_ptr<Logger> logger_;
  std::shared_ptr<PublisherBase> rosout_;  // rcl_interfaces/msg/Log on /rosout, or null
  Parameters parameters_;
  std::shared_ptr<ParameterServices> parameter_services_;  // shared_ptr: complete only in node_parameters.cpp
  std::mutex mutex_;
  std::vector<std::shared_ptr<Executable>> executables_;
  std::shared_ptr<const ExecutableList> snapshot_;
  std::shared_ptr<const ExecutableList> input_snapshot_;  // the subscriptions deliverInputs drains, rebuilt with it
  std::vector<std::weak_ptr<PublisherBase>> publishers_;
  std::atomic<std::uint64_t> entity_generation_{0};
  std::shared_ptr<SubscriptionBase> clock_subscription_;
  std::shared_ptr<PublisherBase> lockstep_ack_;
  std::atomic<std::int64_t> tick_to_ack_{-1};
  std::atomic<std::int64_t> delivery_horizon_{0};
  std::atomic<int> work_in_flight_{0};
  std::mutex lockstep_callback_mutex_;
  std::atomic<bool> driven_{false};
  std::mutex notifier_mutex_;                    // setDriven against attachExecutorNotifier
  std::shared_ptr<Notifier> executor_notifier_;  // the executor's, kept while driven
  std::shared_ptr<std::atomic<bool>> stalled_ = std::make_shared<std::atomic<bool>>(false);
  std::atomic<std::uint64_t> rejected_inputs_{0};
  std::mutex rejected_mutex_;
  std::map<std::string, std::uint64_t> rejected_by_topic_;
  std::set<std::string> rejected_kinds_;  // topic + reason without numbers: logged once each
  static constexpr std::size_t kMaxRejectedKinds = 256;
  std::atomic<std::int64_t> stall_from_{-1}, stall_until_{-1};  // stallDuring window, -1: none
  std::atomic<std::uint64_t> tick_index_{0};
};

}  // namespace ironflight::framework

#include "ironflight/framework/detail/subscription_impl.hpp"
