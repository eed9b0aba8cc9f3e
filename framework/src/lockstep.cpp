#include "ironflight/framework/lockstep.hpp"
#include "ironflight/framework/internal_topics.hpp"

#include <ironflight_msgs/msg/HeartbeatPubSubTypes.h>
#include <rosgraph_msgs/msg/ClockPubSubTypes.h>

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <iostream>
#include <set>
#include <stdexcept>
#include <thread>

namespace ironflight::framework {

LockstepTimeoutPolicy parseLockstepTimeoutPolicy(const std::string& text) {
  if (text == "stop") return LockstepTimeoutPolicy::Stop;
  if (text == "drop") return LockstepTimeoutPolicy::Drop;
  throw std::invalid_argument("lockstep timeout policy '" + text + "' is not one of: stop, drop");
}

const char* toString(LockstepTimeoutPolicy policy) { return policy == LockstepTimeoutPolicy::Stop ? "stop" : "drop"; }

const char* toString(LockstepLoss::Reason reason) {
  return reason == LockstepLoss::Reason::LeftGraph ? "left the graph" : "ack timeout";
}

namespace {
std::string seconds(std::int64_t t_ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f s", static_cast<double>(t_ns) * 1e-9);
  return buf;
}
// Whether `name` is one of `names` (the participants a wait leaves out).
bool listed(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}
}  // namespace

// The second thread of the overlap: runs the rest of a tick of the participants handed to it, one after the other.
// Both sides poll for a while before they block: a tick's hand-over comes every few hundred microseconds, and waking
// a sleeping thread on another vCPU cost more than the work handed over (the overlapped mission ran slower than the
// serial one with a condition variable alone).
class LockstepCoordinator::Helper {
 public:
  Helper(Context& context, std::shared_ptr<Notifier> wake)
      : context_(context), wake_(std::move(wake)), thread_([this] { run(); }) {}
  ~Helper() {
    {
      std::lock_guard<std::mutex> lock(mutex_);  // set under the lock: run() may be between its check and its wait
      quit_ = true;
    }
    work_ready_.notify_one();
    thread_.join();
  }
  void post(std::vector<std::string> names) {
    bool sleeping = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      work_ = std::move(names);
      sleeping = sleeping_;
      posted_.fetch_add(1);
    }
    if (sleeping) work_ready_.notify_one();
  }
  bool busy() const { return done_.load() != posted_.load(); }
  void waitIdle() {
    if (!busy()) return;
    const auto spin_until = std::chrono::steady_clock::now() + kSpin;
    while (busy() && std::chrono::steady_clock::now() < spin_until) pause();
    std::unique_lock<std::mutex> lock(mutex_);
    idle_.wait(lock, [&] { return !busy(); });
  }

 private:
  // How long either side polls before it blocks (wall time).
  static constexpr std::chrono::microseconds kSpin{2000};
  // Yields rather than spins: on a busy machine (two cells of the fault matrix, a parallel test run) a spinning
  // thread took the core from the thread it waited for, and cells ran ten times slower.
  static void pause() { std::this_thread::yield(); }
  void run() {
    for (;;) {
      const auto spin_until = std::chrono::steady_clock::now() + kSpin;
      while (!busy() && !quit_.load() && std::chrono::steady_clock::now() < spin_until) pause();
      std::vector<std::string> names;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        sleeping_ = true;
        work_ready_.wait(lock, [&] { return quit_ || busy(); });
        sleeping_ = false;
        if (quit_) return;
        names.swap(work_);
      }
      for (const auto& name : names) {
        try {
          context_.withLockstepNode(name, [](Node& n) { n.runDrivenWork(); });
        } catch (const std::exception& e) {  // a callback's own exceptions are the node's (runExclusive)
          std::cerr << "lockstep: " << name << ": " << e.what() << '\n';
        }
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        done_.store(posted_.load());
      }
      idle_.notify_all();
      wake_->notify();  // step() may be waiting for these acks, or to drive these nodes itself
    }
  }

  Context& context_;
  std::shared_ptr<Notifier> wake_;
  std::mutex mutex_;
  std::condition_variable work_ready_, idle_;
  std::vector<std::string> work_;
  std::atomic<std::uint64_t> posted_{0}, done_{0};
  bool sleeping_ = false;
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

LockstepCoordinator::LockstepCoordinator(Node& node, std::vector<std::string> participants,
                                         std::chrono::milliseconds ack_timeout)
    : LockstepCoordinator(node, std::move(participants), LockstepOptions{ack_timeout}) {}

LockstepCoordinator::LockstepCoordinator(Node& node, std::vector<std::string> participants,
                                         const LockstepOptions& options)
    : node_(node),
      options_(options),
      overlap_(options.overlap),
      chooser_(options.overlap_probe_ticks, options.overlap_exploit_ticks) {
  if (options_.ack_timeout.count() <= 0) throw std::invalid_argument("lockstep: ack_timeout must be positive");
  for (auto& p : participants) {
    if (participants_.count(p)) continue;  // listed twice: waited for once
    participants_[p] = Participant{};
    order_.push_back(std::move(p));
  }
  clock_pub_ =
      node.createPublisher<rosgraph_msgs::msg::ClockPubSubType>("/clock", QosProfile{}.reliable().keepLast(100));
  // Acks are handled in the listener thread: step() blocks the coordinator's
  // own thread, which may be the one its executor would use.
  ack_gate_->coordinator = this;
  auto sub = std::make_shared<Subscription<ironflight_msgs::msg::HeartbeatPubSubType>>(
      node, kLockstepAckTopic, QosProfile{}.reliable().keepLast(100),
      [gate = ack_gate_](const ironflight_msgs::msg::Heartbeat& a) {
        const std::int64_t t =
            static_cast<std::int64_t>(a.header().stamp().sec()) * 1000000000LL + a.header().stamp().nanosec();
        std::lock_guard<std::mutex> lock(gate->mutex);
        if (gate->coordinator) gate->coordinator->onAck(a.node_name(), t);
      });
  ack_sub_ = sub;
  node.adopt(sub);
  // In the middleware's thread: an ack wakes step() directly, and a local
  // participant's ack (delivered on step()'s own thread) wakes no executor.
  sub->start(sub, CallbackThread::Middleware);
  ack_listener_ =
      node.context().addLockstepAckListener([this](const std::string& name, std::int64_t t) { onAck(name, t); });
}

void LockstepCoordinator::onAck(const std::string& name, std::int64_t t) {
  std::string rejoined;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = participants_.find(name);
    if (it == participants_.end()) return;  // not in this loop
    Participant& p = it->second;
    p.acked = std::max(p.acked, t);
    p.acked_since_admission = p.acked_since_admission || p.waited_for;
    // Acks older than the drop are leftovers of the lost instance.
    if (!p.waited_for && t >= p.dropped_at) {
      p.waited_for = true;
      p.seen_in_graph = false;  // a new instance: it must be seen again before it can leave
      p.acked_since_admission = true;
      p.absent_since.reset();
      rejoined = "lockstep: participant " + name + " is back (acknowledged t=" + seconds(t) + "); waiting for it again";
    }
  }
  wake_->notify();
  if (!rejoined.empty()) warn({rejoined});
}

bool LockstepCoordinator::allAckedLocked(std::int64_t t_ns, const std::vector<std::string>& except) const {
  for (const auto& [name, p] : participants_)
    if (p.waited_for && p.acked < t_ns && !listed(except, name)) return false;
  return true;
}

std::string LockstepCoordinator::dropLocked(const std::string& name, Participant& p, std::int64_t t_ns,
                                            LockstepLoss::Reason reason) {
  p.waited_for = false;
  p.seen_in_graph = false;
  p.acked_since_admission = false;
  p.absent_since.reset();
  p.dropped_at = t_ns;
  losses_.push_back({name, t_ns, reason});
  if (reason == LockstepLoss::Reason::LeftGraph)
    return "lockstep: participant " + name + " left the graph at t=" + seconds(t_ns) + "; continuing without it";
  return "lockstep: participant " + name + " silent for " + std::to_string(options_.ack_timeout.count()) +
         " ms at t=" + seconds(t_ns) + "; continuing without it";
}

void LockstepCoordinator::checkGraph(std::int64_t t_ns, std::chrono::steady_clock::time_point now) {
  if (now - last_graph_check_ < options_.graph_check_period) return;
  last_graph_check_ = now;
  if (participants_.empty()) return;
  std::set<std::string> present;
  for (const auto& n : node_.context().nodes()) present.insert(n.fullyQualified());
  std::vector<std::string> warnings;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [name, p] : participants_) {
      if (present.count(name)) {
        p.seen_in_graph = true;
        p.absent_since.reset();
        continue;
      }
      if (!p.waited_for) continue;
      if (!p.absent_since) p.absent_since = now;
      if (p.seen_in_graph || (p.acked_since_admission && now - *p.absent_since >= kUnseenGrace))
        warnings.push_back(dropLocked(name, p, t_ns, LockstepLoss::Reason::LeftGraph));
    }
  }
  warn(warnings);
}

void LockstepCoordinator::warn(const std::vector<std::string>& messages) const {
  for (const auto& m : messages) node_.logger().warn() << m;
}

LockstepCoordinator::~LockstepCoordinator() {
  {
    std::lock_guard<std::mutex> lock(ack_gate_->mutex);  // waits for an ack being handled on another thread
    ack_gate_->coordinator = nullptr;
  }
  node_.context().removeLockstepAckListener(ack_listener_);
  stopDriving();
  helper_.reset();
}

void LockstepCoordinator::setOverlap(bool on) { overlap_ = on; }

LockstepOverlapChooser::LockstepOverlapChooser(int probe_ticks, int exploit_ticks)
    : probe_ticks_(probe_ticks), exploit_ticks_(exploit_ticks) {
  if (probe_ticks < 1 || exploit_ticks < 1) throw std::invalid_argument("lockstep: overlap stages must be >= 1 tick");
}

bool LockstepOverlapChooser::next(std::chrono::steady_clock::time_point now) {
  const auto stageTicks = [&] { return stage_ == Stage::Exploit ? exploit_ticks_ : probe_ticks_; };
  if (ticks_in_stage_ < 0) {
    stage_start_ = now;
    ticks_in_stage_ = 0;
  } else if (++ticks_in_stage_ >= stageTicks()) {
    const double took = std::chrono::duration<double>(now - stage_start_).count();
    if (stage_ == Stage::ProbeOverlapped) {
      probe_s_[0] = took;
      stage_ = Stage::ProbeSerial;
    } else if (stage_ == Stage::ProbeSerial) {
      probe_s_[1] = took;
      best_overlapped_ = probe_s_[0] <= probe_s_[1];
      stage_ = Stage::Exploit;
    } else {
      stage_ = Stage::ProbeOverlapped;
    }
    stage_start_ = now;
    ticks_in_stage_ = 0;
  }
  switch (stage_) {
    case Stage::ProbeOverlapped: return true;
    case Stage::ProbeSerial: return false;
    case Stage::Exploit: return best_overlapped_;
  }
  return true;
}

void LockstepCoordinator::stopDriving() {
  if (helper_) helper_->waitIdle();  // its nodes first: the next step() completes the tick it ran
  for (const auto& name : driven_) node_.context().withLockstepNode(name, [](Node& n) { n.setDriven(nullptr); });
  driven_.clear();
}

void LockstepCoordinator::drive(const std::string& name, Node& n) {
  if (n.driven()) return;
  n.setDriven(wake_);
  driven_.insert(name);
}

void LockstepCoordinator::driveLocalParticipants(const std::vector<std::string>& except) {
  Context& context = node_.context();
  for (const auto& name : order_) {
    if (listed(except, name)) continue;
    context.withLockstepNode(name, [&](Node& n) {
      drive(name, n);
      n.runDrivenWork();
    });
  }
}

bool LockstepCoordinator::feedsCoordinator(const std::string& name, Node& n) {
  const std::uint64_t own = node_.entityGeneration();
  if (own != coordinator_topics_generation_) {
    coordinator_topics_.clear();
    for (const auto& e : *node_.executables())
      if (const auto* sub = dynamic_cast<const SubscriptionBase*>(e.get()))
        coordinator_topics_.insert(sub->topicName());
    coordinator_topics_generation_ = own;
  }
  Feeds& f = feeds_[name];
  const std::uint64_t generation = n.entityGeneration();
  if (f.generation != generation || f.coordinator_generation != own) {
    f.feeds = false;
    for (const auto& topic : n.publishedTopics())
      if (topic != kLockstepAckTopic && coordinator_topics_.count(topic)) f.feeds = true;
    f.generation = generation;
    f.coordinator_generation = own;
  }
  return f.feeds;
}

std::vector<std::string> LockstepCoordinator::handOverIndependent(std::int64_t t_ns, bool overlap) {
  std::vector<std::string> handed;
  // At t = 0 a node's delivery horizon is still 0, and it takes samples as they arrive: the owner's of t + dt too.
  if (!overlap || t_ns <= 0) return handed;
  Context& context = node_.context();
  for (const auto& name : order_) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!participants_[name].waited_for) continue;
    }
    context.withLockstepNode(name, [&](Node& n) {
      if (feedsCoordinator(name, n)) return;
      drive(name, n);
      // Its /clock(t), queued by the publish: the inputs of t are taken here, before the owner publishes those of
      // t + dt. A node whose lock another thread holds, or which took no /clock(t), stays on this thread.
      runReadyEntities(n);
      if (n.deliveryHorizon() >= t_ns) handed.push_back(name);
    });
  }
  if (handed.empty()) return handed;
  if (!helper_) helper_ = std::make_unique<Helper>(context, wake_);
  helper_->post(handed);
  return handed;
}

void LockstepCoordinator::finishPendingTick() {
  if (pending_tick_ < 0) return;
  const std::int64_t t = pending_tick_;
  pending_tick_ = -1;
  helper_->waitIdle();
  awaitAcks(t, {});
}

void LockstepCoordinator::publishClock(std::int64_t t_ns) {
  rosgraph_msgs::msg::Clock c;
  c.clock().sec(static_cast<std::int32_t>(t_ns / 1000000000));
  c.clock().nanosec(static_cast<std::uint32_t>(t_ns % 1000000000));
  static_cast<Publisher<rosgraph_msgs::msg::ClockPubSubType>*>(clock_pub_.get())->publish(c);
}

void LockstepCoordinator::step(std::int64_t t_ns) {
  const bool overlap = overlap_.load() && chooser_.next(std::chrono::steady_clock::now());
  finishPendingTick();
  publishClock(t_ns);
  const std::vector<std::string> handed = handOverIndependent(t_ns, overlap);
  awaitAcks(t_ns, handed);
  if (!handed.empty()) pending_tick_ = t_ns;
  now_ns_ = t_ns;
  ++ticks_;
}

void LockstepCoordinator::awaitAcks(std::int64_t t_ns, const std::vector<std::string>& except) {
  const auto deadline = std::chrono::steady_clock::now() + options_.ack_timeout;
  auto retry = std::min(deadline, std::chrono::steady_clock::now() + std::chrono::milliseconds(200));
  for (;;) {
    const std::uint64_t seen = wake_->generation();
    // The participants of this process: their /clock(t) is in their readers
    // already (intra-process delivery is synchronous), and so are their acks
    // in ack_sub_'s once they are done (its listener runs the callback). Those
    // on the helper thread are left to it while it runs.
    static const std::vector<std::string> kNone;
    driveLocalParticipants(helper_ && helper_->busy() ? except : kNone);
    const auto now = std::chrono::steady_clock::now();
    checkGraph(t_ns, now);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (allAckedLocked(t_ns, except)) return;
    }
    if (now >= deadline) {
      std::vector<std::string> missing, warnings;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        for (const auto& name : order_) {
          Participant& p = participants_[name];
          if (!p.waited_for || p.acked >= t_ns || listed(except, name)) continue;
          missing.push_back(name);
          if (options_.on_timeout == LockstepTimeoutPolicy::Drop)
            warnings.push_back(dropLocked(name, p, t_ns, LockstepLoss::Reason::Timeout));
        }
      }
      if (missing.empty() || options_.on_timeout == LockstepTimeoutPolicy::Drop) {  // empty: acked just now
        warn(warnings);
        return;
      }
      std::string names;
      for (const auto& m : missing) names += (names.empty() ? "" : ", ") + m;
      throw LockstepError("lockstep: no acknowledgement of t=" + std::to_string(t_ns) + " ns within " +
                          std::to_string(options_.ack_timeout.count()) + " ms from " + names);
    }
    if (now >= retry) {  // for nodes that joined late
      publishClock(t_ns);
      retry = std::min(deadline, now + std::chrono::milliseconds(200));
      continue;
    }
    wake_->waitUntil(seen, std::min(retry, now + std::chrono::microseconds(200)));
  }
}

std::vector<LockstepLoss> LockstepCoordinator::losses() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return losses_;
}

std::size_t LockstepCoordinator::lossCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return losses_.size();
}

std::vector<std::string> LockstepCoordinator::lostParticipants() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> out;
  for (const auto& name : order_)
    if (!participants_.at(name).waited_for) out.push_back(name);
  return out;
}

}  // namespace ironflight::framework
