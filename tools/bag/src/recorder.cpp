#include "ironflight/bag/recorder.hpp"

#include <fastdds/dds/core/status/IncompatibleQosStatus.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <regex>
#include <set>
#include <thread>

#include "ironflight/framework/generic.hpp"
#include "ironflight/framework/idl_reflection.hpp"
#include "ironflight/framework/internal_topics.hpp"
#include "ironflight/framework/names.hpp"
#include "ironflight/framework/node.hpp"

namespace ironflight::bag {

using framework::QosProfile;
using framework::SerializedMessage;

namespace {

bool isHidden(const std::string& topic) { return topic.find("/_") != std::string::npos; }

// The framework's type-erased subscription, plus which QoS policies the
// writers it met were incompatible with (the recorder's QoS probe).
class RecordingSubscription : public framework::GenericSubscription {
 public:
  using GenericSubscription::GenericSubscription;

  struct Incompatible {
    std::uint32_t writers = 0, reliability = 0, durability = 0;
  };
  Incompatible incompatible() const {
    eprosima::fastdds::dds::RequestedIncompatibleQosStatus s;
    reader()->get_requested_incompatible_qos_status(s);
    Incompatible out;
    out.writers = s.total_count;
    out.reliability = s.policies[eprosima::fastdds::dds::RELIABILITY_QOS_POLICY_ID].count;
    out.durability = s.policies[eprosima::fastdds::dds::DURABILITY_QOS_POLICY_ID].count;
    return out;
  }
};

}  // namespace

bool recorderSelects(const RecorderOptions& o, const std::string& topic) {
  if (!o.topics.empty()) {
    if (std::find(o.topics.begin(), o.topics.end(), topic) == o.topics.end()) return false;
  } else if ((!o.include_hidden_topics && isHidden(topic)) ||
             (!o.include_internal_topics && framework::isInternalTopic(topic))) {
    return false;
  }
  if (!o.exclude_regex.empty() && std::regex_search(topic, std::regex(o.exclude_regex, std::regex::ECMAScript)))
    return false;
  return true;
}

struct Recorder::Impl {
  RecorderOptions options;
  std::unique_ptr<framework::Context> context;
  std::unique_ptr<framework::Node> node;
  // use_sim_time: the clock's node lives in a participant of its own, because
  // its typed /clock reader would give the recording participant the
  // generated Clock type, and /clock must be recorded type-erased.
  std::unique_ptr<framework::Context> clock_context;
  std::unique_ptr<framework::Node> clock_node;
  const framework::Clock& clock() const { return clock_node ? clock_node->clock() : node->clock(); }
  std::unique_ptr<framework::Executor> executor;
  std::unique_ptr<BagWriter> writer;

  struct Entry {
    RecordedTopic info;
    std::shared_ptr<RecordingSubscription> subscription;
    std::shared_ptr<std::atomic<std::uint64_t>> count;
    QosProfile qos;
    std::string dds_type;
  };
  mutable std::mutex entries_mutex;
  std::map<std::string, Entry> entries;
  std::set<std::string> skipped;  // topics seen with more than one type

  std::mutex pending_mutex;
  std::vector<BagMessage> pending;

  std::mutex wake_mutex;
  std::condition_variable wake;
  std::atomic<bool> running{false};
  std::atomic<bool> spin_finished{false};
  bool stopped = false;
  std::thread discovery_thread, writer_thread, spin_thread;
  BagMetadata result;

  std::shared_ptr<RecordingSubscription> subscribe(const std::string& topic, const std::string& dds_type,
                                                   const QosProfile& qos,
                                                   const std::shared_ptr<std::atomic<std::uint64_t>>& count) {
    auto cb = [this, topic, count](const SerializedMessage& m) {
      const std::int64_t stamp = clock().nowNs();
      std::lock_guard<std::mutex> lock(pending_mutex);
      pending.push_back({topic, stamp, m.data});
      ++*count;
    };
    auto sub = std::make_shared<RecordingSubscription>(*node, topic, dds_type, qos, cb);
    // Not adopted by the node: the recorder owns it and may replace it.
    // Executor thread, not Middleware: start() with CallbackThread::Middleware
    // takes the entity's execution mutex, then the reader's, while Fast DDS
    // delivers (transient-local history at match) holding the reader's, then
    // the listener's: a lock-order inversion seen here as a deadlock.
    sub->start(sub, framework::CallbackThread::Executor);
    return sub;
  }

  void addTopic(const framework::TopicInfo& t) {
    const std::string dds_type = framework::ddsTypeName(t.type);
    auto count = std::make_shared<std::atomic<std::uint64_t>>(0);
    // Probe with the strictest request; weaken what some writer does not offer.
    QosProfile qos = QosProfile{}.keepAll().reliable().transientLocal();
    auto sub = subscribe(t.name, dds_type, qos, count);
    RecordingSubscription::Incompatible inc;
    const auto deadline = std::chrono::steady_clock::now() + options.qos_probe_timeout;
    while (running) {
      inc = sub->incompatible();
      if (sub->matchedPublishers() + static_cast<int>(inc.writers) >= t.publishers) break;
      if (std::chrono::steady_clock::now() > deadline) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    inc = sub->incompatible();
    if (std::getenv("IRONFLIGHT_RECORDER_DEBUG"))
      std::fprintf(stderr, "[recorder] probe %s: publishers %d matched %d incompatible %u (rel %u dur %u)\n",
                   t.name.c_str(), t.publishers, sub->matchedPublishers(), inc.writers, inc.reliability,
                   inc.durability);
    if (inc.reliability > 0 || inc.durability > 0) {
      if (inc.reliability > 0) qos.bestEffort();
      if (inc.durability > 0) qos.durabilityVolatile();
      sub.reset();
      sub = subscribe(t.name, dds_type, qos, count);
    }
    TopicMetadata meta{t.name, t.type, "cdr", offersYaml(qos, t.publishers)};
    writer->createTopic(meta);
    Entry e;
    e.info = {t.name, t.type, qos.reliability == QosProfile::Reliability::Reliable,
              qos.durability == QosProfile::Durability::TransientLocal, t.publishers};
    e.subscription = std::move(sub);
    e.count = count;
    e.qos = qos;
    e.dds_type = dds_type;
    std::lock_guard<std::mutex> lock(entries_mutex);
    entries[t.name] = std::move(e);
  }

  // A writer that joins later (or answered the probe late) and offers less
  // than a topic's subscription requests never matches it: weaken the
  // subscription. The new one starts before the old one goes, so nothing of
  // the writers already matched is lost (at worst a message is stored twice).
  static std::string offersYaml(const QosProfile& qos, int publishers) {
    OfferedQos offer;
    offer.reliability = qos.reliability == QosProfile::Reliability::Reliable ? 1 : 2;
    offer.durability = qos.durability == QosProfile::Durability::TransientLocal ? 1 : 2;
    return offeredQosToYaml(std::vector<OfferedQos>(std::max(1, publishers), offer));
  }

  void adaptToNewWriters() {
    std::map<std::string, int> publishers;
    for (const auto& t : context->topics())
      if (!t.is_service) publishers[t.name] = t.publishers;
    std::vector<std::string> names;
    {
      std::lock_guard<std::mutex> lock(entries_mutex);
      for (const auto& [name, e] : entries) names.push_back(name);
    }
    for (const auto& name : names) {
      std::shared_ptr<RecordingSubscription> old;
      QosProfile qos;
      std::string dds_type;
      std::shared_ptr<std::atomic<std::uint64_t>> count;
      {
        std::lock_guard<std::mutex> lock(entries_mutex);
        const Entry& e = entries[name];
        old = e.subscription;
        qos = e.qos;
        dds_type = e.dds_type;
        count = e.count;
      }
      if (!old) continue;
      const auto inc = old->incompatible();
      bool changed = false;
      if (inc.reliability > 0 && qos.reliability == QosProfile::Reliability::Reliable) {
        qos.bestEffort();
        changed = true;
      }
      if (inc.durability > 0 && qos.durability == QosProfile::Durability::TransientLocal) {
        qos.durabilityVolatile();
        changed = true;
      }
      if (!changed) continue;
      auto replacement = subscribe(name, dds_type, qos, count);
      writer->updateTopicQos(name, offersYaml(qos, publishers[name]));
      std::lock_guard<std::mutex> lock(entries_mutex);
      Entry& e = entries[name];
      e.info.publishers = publishers[name];
      e.subscription = std::move(replacement);
      e.qos = qos;
      e.info.reliable = qos.reliability == QosProfile::Reliability::Reliable;
      e.info.transient_local = qos.durability == QosProfile::Durability::TransientLocal;
    }
  }

  std::optional<std::regex> exclude;  // compiled once
  bool selects(const std::string& topic) const {
    RecorderOptions o = options;
    o.exclude_regex.clear();
    if (!recorderSelects(o, topic)) return false;
    return !(exclude && std::regex_search(topic, *exclude));
  }

  std::map<std::string, std::vector<framework::TopicInfo>> selectedTopics() const {
    std::map<std::string, std::vector<framework::TopicInfo>> by_name;
    for (const auto& t : context->topics())
      if (!t.is_service && t.publishers > 0 && selects(t.name)) by_name[t.name].push_back(t);
    return by_name;
  }

  void discoverOnce() {
    adaptToNewWriters();
    const auto by_name = selectedTopics();
    for (const auto& [name, infos] : by_name) {
      {
        std::lock_guard<std::mutex> lock(entries_mutex);
        if (entries.count(name) || skipped.count(name)) continue;
      }
      if (infos.size() != 1) {
        std::lock_guard<std::mutex> lock(entries_mutex);
        skipped.insert(name);
        continue;
      }
      addTopic(infos[0]);
      if (!running) return;
    }
  }

  // Messages can arrive before their topic is in the bag (the subscription
  // starts before the QoS probe has decided): they wait for the next round.
  void writePending() {
    std::vector<BagMessage> batch, waiting;
    {
      std::lock_guard<std::mutex> lock(pending_mutex);
      batch.swap(pending);
    }
    for (auto& m : batch) {
      if (writer->hasTopic(m.topic)) writer->write(m.topic, m.timestamp_ns, std::move(m.data));
      else waiting.push_back(std::move(m));
    }
    writer->flush();
    if (!waiting.empty()) {
      std::lock_guard<std::mutex> lock(pending_mutex);
      pending.insert(pending.begin(), std::make_move_iterator(waiting.begin()), std::make_move_iterator(waiting.end()));
    }
  }

  std::mutex error_mutex;
  std::string error;  // first failure of a background thread, reported by stop()
  template <class F>
  void guarded(F&& f) {
    try {
      f();
    } catch (const std::exception& e) {
      if (std::getenv("IRONFLIGHT_RECORDER_DEBUG")) std::fprintf(stderr, "[recorder] error: %s\n", e.what());
      std::lock_guard<std::mutex> lock(error_mutex);
      if (error.empty()) error = e.what();
    }
  }

  template <class F>
  void loop(std::chrono::milliseconds period, F&& f) {
    while (running) {
      f();
      std::unique_lock<std::mutex> lock(wake_mutex);
      wake.wait_for(lock, period, [this] { return !running; });
    }
  }
};

Recorder::Recorder(framework::ContextOptions context, RecorderOptions options) : impl_(std::make_unique<Impl>()) {
  if (options.output_dir.empty()) throw BagError("recorder: no output directory");
  if (!options.exclude_regex.empty()) {
    try {
      std::regex check(options.exclude_regex, std::regex::ECMAScript);
    } catch (const std::regex_error& e) {
      throw BagError("recorder: exclude regex '" + options.exclude_regex + "' is invalid: " + e.what());
    }
  }
  for (const auto& t : options.topics) {
    try {
      framework::validateFullyQualifiedName(t);
    } catch (const std::exception& e) {
      throw BagError("recorder: topic '" + t + "': " + e.what());
    }
  }
  impl_->options = std::move(options);
  if (!impl_->options.exclude_regex.empty())
    impl_->exclude.emplace(impl_->options.exclude_regex, std::regex::ECMAScript);
  if (context.participant_name == "ironflight") context.participant_name = "ironflight_recorder";
  impl_->writer = std::make_unique<BagWriter>(impl_->options.output_dir);
  impl_->context = std::make_unique<framework::Context>(context);
  impl_->node =
      std::make_unique<framework::Node>(*impl_->context, impl_->options.node_name, framework::toolNodeOptions());
  impl_->executor = std::make_unique<framework::Executor>();
  impl_->executor->add(*impl_->node);
  if (impl_->options.use_sim_time) {
    framework::ContextOptions cc = context;
    cc.participant_name = context.participant_name + "_clock";
    impl_->clock_context = std::make_unique<framework::Context>(cc);
    framework::NodeOptions no = framework::toolNodeOptions();
    no.use_sim_time = true;
    impl_->clock_node =
        std::make_unique<framework::Node>(*impl_->clock_context, impl_->options.node_name + "_clock", no);
    impl_->executor->add(*impl_->clock_node);
  }
}

Recorder::~Recorder() {
  try {
    stop();
  } catch (...) {}
}

void Recorder::start() {
  Impl& s = *impl_;
  if (s.running || s.stopped) return;
  s.running = true;
  s.spin_thread = std::thread([&s] {
    s.executor->spin();
    s.spin_finished = true;
  });
  s.discovery_thread =
      std::thread([&s] { s.loop(s.options.discovery_period, [&s] { s.guarded([&s] { s.discoverOnce(); }); }); });
  s.writer_thread =
      std::thread([&s] { s.loop(s.options.flush_period, [&s] { s.guarded([&s] { s.writePending(); }); }); });
}

BagMetadata Recorder::stop() {
  Impl& s = *impl_;
  if (s.stopped) return s.result;
  s.stopped = true;
  {
    std::lock_guard<std::mutex> lock(s.wake_mutex);
    s.running = false;
  }
  s.wake.notify_all();
  if (s.discovery_thread.joinable()) s.discovery_thread.join();
  if (s.writer_thread.joinable()) s.writer_thread.join();
  {
    // No callback can run once the subscriptions are gone.
    std::lock_guard<std::mutex> lock(s.entries_mutex);
    for (auto& [name, e] : s.entries) e.subscription.reset();
  }
  if (s.spin_thread.joinable()) {
    // spin() forgets a cancel() that came before it started: repeat it.
    while (!s.spin_finished) {
      s.executor->cancel();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    s.spin_thread.join();
  }
  s.writePending();
  {
    // Whatever never got a topic (stopped mid-probe) cannot be stored.
    std::lock_guard<std::mutex> lock(s.pending_mutex);
    s.pending.clear();
  }
  s.result = s.writer->close();
  std::lock_guard<std::mutex> lock(s.error_mutex);
  if (!s.error.empty()) throw BagError("recorder: " + s.error + " (the bag was closed: " + s.writer->directory() + ")");
  return s.result;
}

bool Recorder::waitUntilSubscribed(std::chrono::milliseconds timeout, std::chrono::milliseconds settle) const {
  const auto start = std::chrono::steady_clock::now();
  const auto deadline = start + timeout;
  std::set<std::string> last;
  auto last_change = start;
  while (true) {
    bool all = true;
    const auto topics = impl_->selectedTopics();
    std::set<std::string> names;
    {
      std::lock_guard<std::mutex> lock(impl_->entries_mutex);
      for (const auto& [name, infos] : topics) {
        names.insert(name);
        if (!impl_->entries.count(name) && !impl_->skipped.count(name)) all = false;
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (names != last) {
      last = names;
      last_change = now;
    }
    if (all && now - last_change >= settle) return true;
    if (std::chrono::steady_clock::now() > deadline || !impl_->running) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

const std::string& Recorder::path() const { return impl_->writer->directory(); }

std::vector<Recorder::RecordedTopic> Recorder::recordedTopics() const {
  std::lock_guard<std::mutex> lock(impl_->entries_mutex);
  std::vector<RecordedTopic> out;
  for (const auto& [name, e] : impl_->entries) out.push_back(e.info);
  return out;
}

std::uint64_t Recorder::messageCount(const std::string& topic) const {
  std::lock_guard<std::mutex> lock(impl_->entries_mutex);
  auto it = impl_->entries.find(topic);
  return it == impl_->entries.end() ? 0 : it->second.count->load();
}

std::uint64_t Recorder::messageCount() const {
  std::lock_guard<std::mutex> lock(impl_->entries_mutex);
  std::uint64_t n = 0;
  for (const auto& [name, e] : impl_->entries) n += e.count->load();
  return n;
}

}  // namespace ironflight::bag
