// bench_transport: two-process transport figures for the ironflight node
// runtime, next to raw Fast DDS with the same type, QoS and transports.
//
//   bench_transport [--rounds N] [--big-rounds N] [--stream N] [--window W] [--security]
//
// The program re-runs itself as a child echo process (--echo). In one run:
// - latency: ping-pong round trips (parent publishes, child echoes, parent
//   receives), N rounds after 100 warm-up rounds, median and p99 of the
//   round-trip time in microseconds, for
//     small = std_msgs/Header with a 12-character frame_id,
//     64k   = sensor_msgs/JointState with 8192 doubles in `position` (64 KiB);
// - throughput: 64 KiB samples streamed to the child, which acknowledges each
//   with a small Header; at most W (default 2) unacknowledged, so reliable
//   keep-last 10 never overwrites; messages per second over --stream samples;
// - service round trip: framework Client -> framework Service in the child.
// Framework: ironflight::framework Context/Node/Publisher/Subscription,
// callbacks on an Executor. Raw: a DomainParticipant configured as
// framework/src/context.cpp configures its own (UDPv4 on 127.0.0.1 + shared
// memory, unicast discovery), DataWriter/DataReader QoS from the same
// toFastDds(QosProfile::defaults()) (reliable, volatile, keep last 10,
// synchronous publication). The raw parent waits with
// wait_for_unread_message(); the raw echo answers
//   _raw         from the DataReader listener (the fastest raw echo), and
//   _raw_thread  from a thread waiting on the reader, as an executor does.
// --security: then the framework figures again, unsecured and secured side by
// side (DDS-Security as sros2's default governance sets it: authenticated,
// discovery, liveliness and data encrypted, RTPS signed; a temporary keystore
// with an enclave for the parent and one for a second, secured echo child on
// domain D + 2), printed as *_secure and *_framework_paired keys and
// secure_*_ratio = secured / unsecured.
// Output: one "name: value" line per figure.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <lifecycle_msgs/srv/ChangeStatePubSubTypes.h>
#include <sensor_msgs/msg/JointStatePubSubTypes.h>
#include <std_msgs/msg/HeaderPubSubTypes.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "ironflight/framework/node.hpp"
#include "ironflight/security/keystore.hpp"

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using namespace ironflight::framework;
using namespace std::chrono_literals;
using Steady = std::chrono::steady_clock;

namespace {

constexpr std::size_t kBigDoubles = 8192;  // 64 KiB of payload
std::int64_t kWindow = 2;                  // --window: unacknowledged 64 KiB samples in flight

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

// ---- raw Fast DDS with the framework's participant settings ------------------

fdds::DomainParticipant* makeRawParticipant(int domain) {
  fdds::DomainParticipantQos pqos;
  pqos.name("bench_raw");
  pqos.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  udp->maxInitialPeersRange = 32;
  pqos.transport().user_transports.push_back(udp);
  pqos.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  auto& builtin = pqos.wire_protocol().builtin;
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.initialPeersList.clear();
  rtps::Locator_t loc;
  loc.kind = LOCATOR_KIND_UDPv4;
  rtps::IPLocator::setIPv4(loc, "127.0.0.1");
  loc.port = 0;
  builtin.metatrafficUnicastLocatorList.push_back(loc);
  pqos.wire_protocol().default_unicast_locator_list.push_back(loc);
  rtps::Locator_t peer;
  peer.kind = LOCATOR_KIND_UDPv4;
  rtps::IPLocator::setIPv4(peer, "127.0.0.1");
  builtin.initialPeersList.push_back(peer);
  builtin.avoid_builtin_multicast = true;
  builtin.discovery_config.leaseDuration = eprosima::fastrtps::Duration_t(10, 0);
  builtin.discovery_config.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(1, 0);
  builtin.discovery_config.initial_announcements.count = 5;
  builtin.discovery_config.initial_announcements.period = eprosima::fastrtps::Duration_t(0, 100000000);
  pqos.wire_protocol().participant_id = -1;
  pqos.transport().listen_socket_buffer_size = 1 << 21;
  pqos.transport().send_socket_buffer_size = 1 << 21;
  auto* p = fdds::DomainParticipantFactory::get_instance()->create_participant(domain, pqos);
  if (!p) throw std::runtime_error("could not create the raw participant");
  return p;
}

struct Raw {
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* pub = nullptr;
  fdds::Subscriber* sub = nullptr;
  explicit Raw(int domain) : participant(makeRawParticipant(domain)) {
    pub = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    sub = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  }
  ~Raw() {
    participant->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
  template <class PubSubT>
  fdds::Topic* topic(const std::string& name) {
    fdds::TypeSupport ts(new PubSubT());
    if (!participant->find_type(ts.get_type_name()).get()) ts.register_type(participant);
    return participant->create_topic(name, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  }
  template <class PubSubT>
  fdds::DataWriter* writer(const std::string& name) {
    fdds::DataWriterQos q = pub->get_default_datawriter_qos();
    toFastDds(QosProfile::defaults(), &q);
    return pub->create_datawriter(topic<PubSubT>(name), q);
  }
  template <class PubSubT>
  fdds::DataReader* reader(const std::string& name, fdds::DataReaderListener* l = nullptr) {
    fdds::DataReaderQos q = sub->get_default_datareader_qos();
    toFastDds(QosProfile::defaults(), &q);
    return sub->create_datareader(topic<PubSubT>(name), q, l);
  }
};

// Raw echo: takes in the listener and writes the answer at once.
template <class In, class Out>
struct RawEcho : fdds::DataReaderListener {
  fdds::DataWriter* out = nullptr;
  std::function<Out(const In&)> map;
  void on_data_available(fdds::DataReader* r) override {
    In m;
    fdds::SampleInfo info;
    while (r->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      Out o = map(m);
      out->write(&o);
    }
  }
};

// Raw echo on a thread of its own that waits for data, as an executor does
// (the same threading as the framework, without the framework).
template <class In, class Out>
struct RawThreadEcho {
  fdds::DataReader* in = nullptr;
  fdds::DataWriter* out = nullptr;
  std::function<Out(const In&)> map;
  std::atomic<bool> stop{false};
  std::thread thread;
  void start() {
    thread = std::thread([this] {
      In m;
      fdds::SampleInfo info;
      while (!stop) {
        if (!in->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 100000000))) continue;
        while (in->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
          if (!info.valid_data) continue;
          Out o = map(m);
          out->write(&o);
        }
      }
    });
  }
  ~RawThreadEcho() {
    stop = true;
    if (thread.joinable()) thread.join();
  }
};

// ---- child: the echo process ----------------------------------------------------

// Secured (Enforce) options of enclave `enclave` in `keystore`.
void secure(ContextOptions& o, const std::string& keystore, const std::string& enclave) {
  o.enclave = enclave;
  o.security.enabled = true;
  o.security.strategy = SecurityStrategy::Enforce;
  o.security.keystore = keystore;
}

// keystore: empty for an unsecured echo, else the echo's participant uses enclave /bench_echo of it.
int runEcho(int domain, int raw_domain, const std::string& keystore) {
  std::signal(SIGTERM, onSignal);
  std::signal(SIGINT, onSignal);
  ContextOptions o;
  o.domain_id = domain;
  o.participant_name = "bench_echo";
  if (!keystore.empty()) secure(o, keystore, "/bench_echo");
  Context ctx(o);
  Node node(ctx, "bench_echo");
  auto pong_small = node.createPublisher<std_msgs::msg::HeaderPubSubType>("/bench/pong_small");
  auto pong_big = node.createPublisher<sensor_msgs::msg::JointStatePubSubType>("/bench/pong_big");
  auto ack = node.createPublisher<std_msgs::msg::HeaderPubSubType>("/bench/ack");
  auto s1 = node.createSubscription<std_msgs::msg::HeaderPubSubType>(
      "/bench/ping_small", QosProfile::defaults(), [&](const std_msgs::msg::Header& m) { pong_small->publish(m); });
  auto s2 = node.createSubscription<sensor_msgs::msg::JointStatePubSubType>(
      "/bench/ping_big", QosProfile::defaults(), [&](const sensor_msgs::msg::JointState& m) { pong_big->publish(m); });
  auto s3 = node.createSubscription<sensor_msgs::msg::JointStatePubSubType>(
      "/bench/stream_big", QosProfile::defaults(),
      [&](const sensor_msgs::msg::JointState& m) { ack->publish(m.header()); });
  // The same echo with callbacks in the middleware thread: the framework's
  // like-for-like counterpart of the raw listener echo.
  auto pong_small_mw = node.createPublisher<std_msgs::msg::HeaderPubSubType>("/bench_mw/pong_small");
  auto s4 = node.createSubscription<std_msgs::msg::HeaderPubSubType>(
      "/bench_mw/ping_small", QosProfile::defaults(),
      [&](const std_msgs::msg::Header& m) { pong_small_mw->publish(m); }, CallbackThread::Middleware);
  auto srv = node.createService<lifecycle_msgs::srv::ChangeState_RequestPubSubType,
                                lifecycle_msgs::srv::ChangeState_ResponsePubSubType>(
      "/bench/echo_service",
      [](const lifecycle_msgs::srv::ChangeState_Request& req, lifecycle_msgs::srv::ChangeState_Response& resp) {
        resp.success(req.transition().id() % 2 == 1);
      });

  Raw raw(raw_domain);
  RawEcho<std_msgs::msg::Header, std_msgs::msg::Header> e1;
  e1.out = raw.writer<std_msgs::msg::HeaderPubSubType>("rt/bench/pong_small");
  e1.map = [](const std_msgs::msg::Header& m) { return m; };
  RawEcho<sensor_msgs::msg::JointState, sensor_msgs::msg::JointState> e2;
  e2.out = raw.writer<sensor_msgs::msg::JointStatePubSubType>("rt/bench/pong_big");
  e2.map = [](const sensor_msgs::msg::JointState& m) { return m; };
  RawEcho<sensor_msgs::msg::JointState, std_msgs::msg::Header> e3;
  e3.out = raw.writer<std_msgs::msg::HeaderPubSubType>("rt/bench/ack");
  e3.map = [](const sensor_msgs::msg::JointState& m) { return m.header(); };
  auto* r1 = raw.reader<std_msgs::msg::HeaderPubSubType>("rt/bench/ping_small", &e1);
  auto* r2 = raw.reader<sensor_msgs::msg::JointStatePubSubType>("rt/bench/ping_big", &e2);
  auto* r3 = raw.reader<sensor_msgs::msg::JointStatePubSubType>("rt/bench/stream_big", &e3);
  RawThreadEcho<std_msgs::msg::Header, std_msgs::msg::Header> t1;
  t1.in = raw.reader<std_msgs::msg::HeaderPubSubType>("rt/bench_t/ping_small");
  t1.out = raw.writer<std_msgs::msg::HeaderPubSubType>("rt/bench_t/pong_small");
  t1.map = [](const std_msgs::msg::Header& m) { return m; };
  t1.start();
  RawThreadEcho<sensor_msgs::msg::JointState, std_msgs::msg::Header> t3;
  t3.in = raw.reader<sensor_msgs::msg::JointStatePubSubType>("rt/bench_t/stream_big");
  t3.out = raw.writer<std_msgs::msg::HeaderPubSubType>("rt/bench_t/ack");
  t3.map = [](const sensor_msgs::msg::JointState& m) { return m.header(); };
  t3.start();

  Executor exec;
  exec.add(node);
  std::cout << "ready" << std::endl;
  while (!g_stop) exec.spinUntil([] { return g_stop.load(); }, 100ms);
  for (auto* r : {r1, r2, r3}) r->set_listener(nullptr);
  return 0;
}

// ---- parent: measurements --------------------------------------------------------

struct Stats {
  double median_us = 0, p99_us = 0;
  int lost = 0;
};

Stats summarize(std::vector<double> us, int lost) {
  Stats s;
  s.lost = lost;
  if (us.empty()) return s;
  std::sort(us.begin(), us.end());
  s.median_us = us[us.size() / 2];
  s.p99_us = us[std::min(us.size() - 1, static_cast<std::size_t>(us.size() * 0.99))];
  return s;
}

double usSince(Steady::time_point t0) { return std::chrono::duration<double, std::micro>(Steady::now() - t0).count(); }

sensor_msgs::msg::JointState bigMessage() {
  sensor_msgs::msg::JointState m;
  m.header().frame_id("bench_64k");
  std::vector<double> v(kBigDoubles);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = 0.001 * static_cast<double>(i);
  m.position(std::move(v));
  return m;
}

// One round trip: publish sample number i, wait for its echo; the elapsed
// microseconds, or nullopt when no echo came within a second.
using RoundTrip = std::function<std::optional<double>(int)>;

// Framework publisher/subscription pair; the stamp's sec field carries the
// round number.
template <class PubSubT, class GetSeq, class SetSeq>
RoundTrip frameworkPingPong(Node& node, Executor& exec, const std::string& ping, const std::string& pong,
                            typename PubSubT::type msg, GetSeq get_seq, SetSeq set_seq) {
  // Shared, not a local reference: the node keeps the subscription after
  // this phase.
  auto last = std::make_shared<std::atomic<std::int32_t>>(-1);
  auto sub = node.createSubscription<PubSubT>(pong, QosProfile::defaults(),
                                              [last, get_seq](const typename PubSubT::type& m) { *last = get_seq(m); });
  auto pub = node.createPublisher<PubSubT>(ping);
  if (!exec.spinUntil([&] { return pub->matchedSubscriptions() > 0 && sub->matchedPublishers() > 0; }, 15s))
    throw std::runtime_error("framework endpoints on " + ping + " did not match");
  auto m = std::make_shared<typename PubSubT::type>(std::move(msg));
  return [&exec, last, pub, m, set_seq](int i) -> std::optional<double> {
    set_seq(*m, i);
    const auto t0 = Steady::now();
    pub->publish(*m);
    if (!exec.spinUntil([&] { return last->load() == i; }, 1s)) return std::nullopt;
    return usSince(t0);
  };
}

template <class PubSubT, class GetSeq, class SetSeq>
RoundTrip rawPingPong(Raw& raw, const std::string& ping, const std::string& pong, typename PubSubT::type msg,
                      GetSeq get_seq, SetSeq set_seq) {
  auto* w = raw.writer<PubSubT>(ping);
  auto* r = raw.reader<PubSubT>(pong);
  const auto deadline = Steady::now() + 15s;
  fdds::PublicationMatchedStatus pm;
  fdds::SubscriptionMatchedStatus sm;
  for (;;) {
    w->get_publication_matched_status(pm);
    r->get_subscription_matched_status(sm);
    if (pm.current_count > 0 && sm.current_count > 0) break;
    if (Steady::now() > deadline) throw std::runtime_error("raw endpoints on " + ping + " did not match");
    std::this_thread::sleep_for(10ms);
  }
  auto m = std::make_shared<typename PubSubT::type>(std::move(msg));
  auto in = std::make_shared<typename PubSubT::type>();
  return [w, r, m, in, get_seq, set_seq](int i) -> std::optional<double> {
    set_seq(*m, i);
    fdds::SampleInfo info;
    const auto t0 = Steady::now();
    w->write(m.get());
    const auto round_deadline = t0 + 1s;
    while (Steady::now() < round_deadline) {
      if (!r->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 100000000))) continue;
      bool got = false;
      while (r->take_next_sample(in.get(), &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data && get_seq(*in) == i) got = true;
      }
      if (got) return usSince(t0);
    }
    return std::nullopt;
  };
}

// Runs the round trips interleaved (round i of each, then round i + 1), so
// that changes in machine load touch every variant alike.
std::vector<Stats> interleaved(const std::vector<RoundTrip>& variants, int warmup, int rounds) {
  std::this_thread::sleep_for(200ms);
  std::vector<std::vector<double>> us(variants.size());
  std::vector<int> lost(variants.size(), 0);
  for (int i = 0; i < warmup + rounds; ++i) {
    for (std::size_t v = 0; v < variants.size(); ++v) {
      const auto t = variants[v](i);
      if (!t) ++lost[v];
      else if (i >= warmup) us[v].push_back(*t);
    }
  }
  std::vector<Stats> out;
  for (std::size_t v = 0; v < variants.size(); ++v) out.push_back(summarize(std::move(us[v]), lost[v]));
  return out;
}

// Windowed stream of 64 KiB samples, each acknowledged by the echo.
double frameworkThroughput(Node& node, Executor& exec, int count) {
  auto acked_ptr = std::make_shared<std::atomic<std::int64_t>>(0);
  auto& acked = *acked_ptr;
  auto ack = node.createSubscription<std_msgs::msg::HeaderPubSubType>(
      "/bench/ack", QosProfile::defaults(), [acked_ptr](const std_msgs::msg::Header& h) {
        *acked_ptr = std::max<std::int64_t>(acked_ptr->load(), h.stamp().sec() + 1);
      });
  auto pub = node.createPublisher<sensor_msgs::msg::JointStatePubSubType>("/bench/stream_big");
  if (!exec.spinUntil([&] { return pub->matchedSubscriptions() > 0 && ack->matchedPublishers() > 0; }, 15s))
    throw std::runtime_error("framework stream endpoints did not match");
  std::this_thread::sleep_for(200ms);
  auto msg = bigMessage();
  std::int64_t sent = 0;
  const auto t0 = Steady::now();
  while (acked.load() < count) {
    while (sent < count && sent - acked.load() < kWindow) {
      msg.header().stamp().sec(static_cast<std::int32_t>(sent++));
      pub->publish(msg);
    }
    const std::int64_t seen = acked.load();
    if (!exec.spinUntil([&] { return acked.load() > seen; }, 2s)) throw std::runtime_error("framework stream stalled");
  }
  return count / (usSince(t0) * 1e-6);
}

double rawThroughput(Raw& raw, int count, const std::string& prefix = "rt/bench/") {
  auto* w = raw.writer<sensor_msgs::msg::JointStatePubSubType>(prefix + "stream_big");
  auto* r = raw.reader<std_msgs::msg::HeaderPubSubType>(prefix + "ack");
  const auto deadline = Steady::now() + 15s;
  fdds::PublicationMatchedStatus pm;
  fdds::SubscriptionMatchedStatus sm;
  for (;;) {
    w->get_publication_matched_status(pm);
    r->get_subscription_matched_status(sm);
    if (pm.current_count > 0 && sm.current_count > 0) break;
    if (Steady::now() > deadline) throw std::runtime_error("raw stream endpoints did not match");
    std::this_thread::sleep_for(10ms);
  }
  std::this_thread::sleep_for(200ms);
  auto msg = bigMessage();
  std::int64_t sent = 0, acked = 0;
  std_msgs::msg::Header h;
  fdds::SampleInfo info;
  const auto t0 = Steady::now();
  while (acked < count) {
    while (sent < count && sent - acked < kWindow) {
      msg.header().stamp().sec(static_cast<std::int32_t>(sent++));
      w->write(&msg);
    }
    if (!r->wait_for_unread_message(eprosima::fastrtps::Duration_t(2, 0)))
      throw std::runtime_error("raw stream stalled");
    while (r->take_next_sample(&h, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) acked = std::max<std::int64_t>(acked, h.stamp().sec() + 1);
    }
  }
  return count / (usSince(t0) * 1e-6);
}

Stats serviceRoundTrips(Node& node, Executor& exec, int warmup, int rounds) {
  auto client = node.createClient<lifecycle_msgs::srv::ChangeState_RequestPubSubType,
                                  lifecycle_msgs::srv::ChangeState_ResponsePubSubType>("/bench/echo_service");
  std::thread spinner([&] { exec.spin(); });
  struct Join {
    Executor& e;
    std::thread& t;
    ~Join() {
      e.cancel();
      t.join();
    }
  } join{exec, spinner};
  if (!client->waitForService(15s)) throw std::runtime_error("no /bench/echo_service");
  std::this_thread::sleep_for(200ms);
  std::vector<double> us;
  int lost = 0;
  for (int i = 0; i < warmup + rounds; ++i) {
    lifecycle_msgs::srv::ChangeState_Request req;
    req.transition().id(static_cast<std::uint8_t>(i % 200));
    const auto t0 = Steady::now();
    auto resp = client->call(req, 1s);
    if (!resp || resp->success() != (i % 200 % 2 == 1)) {
      ++lost;
      continue;
    }
    if (i >= warmup) us.push_back(usSince(t0));
  }
  return summarize(std::move(us), lost);
}

void print(const std::string& name, double v) { std::printf("%s: %.1f\n", name.c_str(), v); }
void printStats(const std::string& what, const std::string& who, const Stats& s) {
  print(what + "_median_us_" + who, s.median_us);
  print(what + "_p99_us_" + who, s.p99_us);
  std::printf("%s_lost_%s: %d\n", what.c_str(), who.c_str(), s.lost);
}

int intFlag(const std::vector<std::string>& args, const std::string& name, int fallback) {
  for (std::size_t i = 0; i + 1 < args.size(); ++i)
    if (args[i] == name) return std::stoi(args[i + 1]);
  return fallback;
}

std::string stringFlag(const std::vector<std::string>& args, const std::string& name) {
  for (std::size_t i = 0; i + 1 < args.size(); ++i)
    if (args[i] == name) return args[i + 1];
  return "";
}

double ratio(double a, double b) { return b > 0 ? a / b : 0.0; }

// A temporary keystore (sros2's default governance: sign and encrypt) with
// enclaves /bench_parent and /bench_echo allowing everything; removed at the end.
struct TempKeystore {
  std::filesystem::path dir;
  std::filesystem::path keystore;
  TempKeystore() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "bench_transport_keystore_XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("cannot make a temporary directory");
    dir = tmpl;
    keystore = dir / "keystore";
    ironflight::security::createKeystore(keystore);
    ironflight::security::createEnclave(keystore, "/bench_parent");
    ironflight::security::createEnclave(keystore, "/bench_echo");
  }
  ~TempKeystore() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  TempKeystore(const TempKeystore&) = delete;
  TempKeystore& operator=(const TempKeystore&) = delete;
};

}  // namespace

constexpr const char* kUsage =
    "usage: bench_transport [--rounds N] [--big-rounds N] [--stream N] [--window W] [--domain D] [--security]\n"
    "  Two-process transport figures of the ironflight node runtime next to raw Fast DDS (loopback):\n"
    "  ping-pong latency (small and 64 KiB), 64 KiB stream throughput, service round trip.\n"
    "  --rounds N      small-message round trips (default 2000)\n"
    "  --big-rounds N  64 KiB round trips (default 2000)\n"
    "  --stream N      64 KiB samples streamed (default 2000)\n"
    "  --window W      unacknowledged samples allowed in the stream (default 2)\n"
    "  --domain D      DDS domain (default 100 + pid % 120; D + 1 for the raw pair)\n"
    "  --security      also the framework figures unsecured and secured (DDS-Security, sign and encrypt,\n"
    "                  temporary keystore; the secured pair on domain D + 2), as *_secure keys and ratios\n";

// Every argument is "--flag value" with a known flag, or --security (or --echo [--keystore K], the child).
bool validArguments(const std::vector<std::string>& args) {
  static const std::vector<std::string> flags = {"--rounds", "--big-rounds", "--stream", "--window", "--domain"};
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--echo" || args[i] == "--security") continue;
    if (args[i] == "--keystore" && i + 1 < args.size()) {
      ++i;
      continue;
    }
    if (std::find(flags.begin(), flags.end(), args[i]) == flags.end() || i + 1 >= args.size()) return false;
    const std::string& v = args[++i];
    if (v.empty() || v.find_first_not_of("0123456789") != std::string::npos) return false;
  }
  return true;
}

int main(int argc, char** argv) {
  try {
    const std::vector<std::string> args(argv + 1, argv + argc);
    if (std::find(args.begin(), args.end(), "--help") != args.end() ||
        std::find(args.begin(), args.end(), "-h") != args.end()) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (!validArguments(args)) {
      std::fprintf(stderr, "bench_transport: bad arguments (every option takes a non-negative integer)\n%s", kUsage);
      return 2;
    }
    const int domain = intFlag(args, "--domain", 100 + static_cast<int>(getpid() % 120));
    const int raw_domain = domain + 1;
    if (std::find(args.begin(), args.end(), "--echo") != args.end())
      return runEcho(domain, raw_domain, stringFlag(args, "--keystore"));
    const bool with_security = std::find(args.begin(), args.end(), "--security") != args.end();

    const int rounds = intFlag(args, "--rounds", 2000);
    const int big_rounds = intFlag(args, "--big-rounds", 2000);
    const int stream = intFlag(args, "--stream", 2000);
    const int warmup = 100;
    kWindow = intFlag(args, "--window", 2);
    const auto t_start = Steady::now();

    char self[4096];
    const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) throw std::runtime_error("cannot find /proc/self/exe");
    self[n] = '\0';
    ironflight::interop::ChildProcess echo({self, "--echo", "--domain", std::to_string(domain)});
    if (!echo.waitForLine("ready", 20s)) throw std::runtime_error("echo process did not start");

    std::printf("rounds: %d\nbig_rounds: %d\nstream_msgs: %d\npayload_64k_bytes: %zu\n", rounds, big_rounds, stream,
                kBigDoubles * sizeof(double));
    std::fflush(stdout);

    auto header_seq = [](const std_msgs::msg::Header& m) { return m.stamp().sec(); };
    auto header_set = [](std_msgs::msg::Header& m, int i) { m.stamp().sec(i); };
    auto joint_seq = [](const sensor_msgs::msg::JointState& m) { return m.header().stamp().sec(); };
    auto joint_set = [](sensor_msgs::msg::JointState& m, int i) { m.header().stamp().sec(i); };
    std_msgs::msg::Header small;
    small.frame_id("base_link_01");

    ContextOptions o;
    o.domain_id = domain;
    o.participant_name = "bench_parent";
    Context ctx(o);
    Node node(ctx, "bench_parent");
    Executor exec;
    exec.add(node);
    Raw raw(raw_domain);

    // Interleaved: framework, raw, framework ... so drift in machine load
    // touches both alike.
    const auto small_stats =
        interleaved({frameworkPingPong<std_msgs::msg::HeaderPubSubType>(
                         node, exec, "/bench/ping_small", "/bench/pong_small", small, header_seq, header_set),
                     rawPingPong<std_msgs::msg::HeaderPubSubType>(raw, "rt/bench/ping_small", "rt/bench/pong_small",
                                                                  small, header_seq, header_set),
                     rawPingPong<std_msgs::msg::HeaderPubSubType>(raw, "rt/bench_t/ping_small", "rt/bench_t/pong_small",
                                                                  small, header_seq, header_set),
                     frameworkPingPong<std_msgs::msg::HeaderPubSubType>(
                         node, exec, "/bench_mw/ping_small", "/bench_mw/pong_small", small, header_seq, header_set)},
                    warmup, rounds);
    const Stats& fw_small = small_stats[0];
    const Stats& raw_small = small_stats[1];
    const Stats& raw_t_small = small_stats[2];
    const Stats& fw_mw_small = small_stats[3];
    const auto big_stats =
        interleaved({frameworkPingPong<sensor_msgs::msg::JointStatePubSubType>(
                         node, exec, "/bench/ping_big", "/bench/pong_big", bigMessage(), joint_seq, joint_set),
                     rawPingPong<sensor_msgs::msg::JointStatePubSubType>(raw, "rt/bench/ping_big", "rt/bench/pong_big",
                                                                         bigMessage(), joint_seq, joint_set)},
                    warmup, big_rounds);
    const Stats& fw_big = big_stats[0];
    const Stats& raw_big = big_stats[1];
    const double fw_tp = frameworkThroughput(node, exec, stream);
    const double raw_tp = rawThroughput(raw, stream);
    const double raw_t_tp = rawThroughput(raw, stream, "rt/bench_t/");
    const Stats fw_srv = serviceRoundTrips(node, exec, warmup, rounds);

    printStats("latency_small", "framework", fw_small);
    printStats("latency_small", "raw", raw_small);
    printStats("latency_small", "raw_thread", raw_t_small);
    printStats("latency_small", "framework_middleware_callbacks", fw_mw_small);
    printStats("latency_64k", "framework", fw_big);
    printStats("latency_64k", "raw", raw_big);
    print("throughput_64k_msgs_per_s_framework", fw_tp);
    print("throughput_64k_msgs_per_s_raw", raw_tp);
    print("throughput_64k_msgs_per_s_raw_thread", raw_t_tp);
    print("throughput_64k_MiB_per_s_framework", fw_tp * kBigDoubles * sizeof(double) / (1024.0 * 1024.0));
    print("throughput_64k_MiB_per_s_raw", raw_tp * kBigDoubles * sizeof(double) / (1024.0 * 1024.0));
    printStats("service_rtt", "framework", fw_srv);
    // Like for like: the echo's callback runs in the middleware thread on both
    // sides (framework CallbackThread::Middleware vs a raw DataReaderListener),
    // and on a waiting thread on both sides (framework executor vs raw thread).
    std::printf("latency_ratio_vs_raw: %.3f\n",
                raw_small.median_us > 0 ? fw_mw_small.median_us / raw_small.median_us : 0.0);
    std::printf("latency_ratio_vs_raw_thread: %.3f\n",
                raw_t_small.median_us > 0 ? fw_small.median_us / raw_t_small.median_us : 0.0);
    std::printf("latency_ratio_executor_vs_raw_listener: %.3f\n",
                raw_small.median_us > 0 ? fw_small.median_us / raw_small.median_us : 0.0);
    std::printf("latency_64k_ratio_vs_raw: %.3f\n", raw_big.median_us > 0 ? fw_big.median_us / raw_big.median_us : 0.0);
    std::printf("throughput_64k_ratio_vs_raw: %.3f\n", raw_tp > 0 ? fw_tp / raw_tp : 0.0);
    if (with_security) {
      // Unsecured (the echo above) and secured (a second echo, enclaves of a
      // temporary keystore) framework pairs, interleaved round by round.
      const auto t_secure = Steady::now();
      TempKeystore keys;
      const int secure_domain = domain + 2;
      ironflight::interop::ChildProcess secure_echo(
          {self, "--echo", "--domain", std::to_string(secure_domain), "--keystore", keys.keystore.string()});
      if (!secure_echo.waitForLine("ready", 30s)) throw std::runtime_error("secured echo process did not start");
      ContextOptions so;
      so.domain_id = secure_domain;
      so.participant_name = "bench_parent_secure";
      secure(so, keys.keystore.string(), "/bench_parent");
      Context sctx(so);
      if (!sctx.security().secured) throw std::runtime_error("the secured parent is not secured");
      Node snode(sctx, "bench_parent_secure");
      Executor sexec;
      sexec.add(snode);
      const auto s_small =
          interleaved({frameworkPingPong<std_msgs::msg::HeaderPubSubType>(
                           node, exec, "/bench/ping_small", "/bench/pong_small", small, header_seq, header_set),
                       frameworkPingPong<std_msgs::msg::HeaderPubSubType>(
                           snode, sexec, "/bench/ping_small", "/bench/pong_small", small, header_seq, header_set)},
                      warmup, rounds);
      const auto s_big =
          interleaved({frameworkPingPong<sensor_msgs::msg::JointStatePubSubType>(
                           node, exec, "/bench/ping_big", "/bench/pong_big", bigMessage(), joint_seq, joint_set),
                       frameworkPingPong<sensor_msgs::msg::JointStatePubSubType>(
                           snode, sexec, "/bench/ping_big", "/bench/pong_big", bigMessage(), joint_seq, joint_set)},
                      warmup, big_rounds);
      const double p_tp = frameworkThroughput(node, exec, stream);
      const double s_tp = frameworkThroughput(snode, sexec, stream);
      const Stats p_srv = serviceRoundTrips(node, exec, warmup, rounds);
      const Stats s_srv = serviceRoundTrips(snode, sexec, warmup, rounds);
      printStats("latency_small", "framework_paired", s_small[0]);
      printStats("latency_small", "secure", s_small[1]);
      printStats("latency_64k", "framework_paired", s_big[0]);
      printStats("latency_64k", "secure", s_big[1]);
      print("throughput_64k_msgs_per_s_framework_paired", p_tp);
      print("throughput_64k_msgs_per_s_secure", s_tp);
      printStats("service_rtt", "framework_paired", p_srv);
      printStats("service_rtt", "secure", s_srv);
      std::printf("secure_latency_ratio: %.3f\n", ratio(s_small[1].median_us, s_small[0].median_us));
      std::printf("secure_latency_p99_ratio: %.3f\n", ratio(s_small[1].p99_us, s_small[0].p99_us));
      std::printf("secure_latency_64k_ratio: %.3f\n", ratio(s_big[1].median_us, s_big[0].median_us));
      std::printf("secure_throughput_64k_ratio: %.3f\n", ratio(s_tp, p_tp));
      std::printf("secure_service_rtt_ratio: %.3f\n", ratio(s_srv.median_us, p_srv.median_us));
      print("secure_run_s", usSince(t_secure) * 1e-6);
      secure_echo.stop();
    }
    print("total_run_s", usSince(t_start) * 1e-6);
    echo.stop();
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_transport: %s\n", e.what());
    return 1;
  }
}
