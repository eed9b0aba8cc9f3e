#include "ironflight/framework/executor.hpp"

#include <algorithm>
#include <sstream>
#include <string>

#include "ironflight/framework/node.hpp"

namespace ironflight::framework {

void Notifier::notify() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++generation_;
  }
  cv_.notify_all();
}

std::uint64_t Notifier::waitUntil(std::uint64_t seen, std::chrono::steady_clock::time_point deadline) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_until(lock, deadline, [&] { return generation_ != seen; });
  return generation_;
}

std::uint64_t Notifier::generation() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return generation_;
}

CallbackQueue::CallbackQueue() = default;

void CallbackQueue::push(const std::weak_ptr<Executable>& e, Executable* raw) {
  std::shared_ptr<Notifier> n;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (raw->queued.exchange(true)) return;  // already waiting to run
    ready_.push_back(e);
    n = notifier_;
  }
  if (n) n->notify();
}

std::shared_ptr<Executable> CallbackQueue::pop() {
  std::lock_guard<std::mutex> lock(mutex_);
  while (!ready_.empty()) {
    auto e = ready_.front().lock();
    ready_.pop_front();
    if (e) {
      e->queued = false;
      return e;
    }
  }
  return nullptr;
}

bool CallbackQueue::empty() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return ready_.empty();
}

void CallbackQueue::setNotifier(std::shared_ptr<Notifier> n) {
  bool pending;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    notifier_ = std::move(n);
    pending = !ready_.empty();
  }
  if (pending && notifier_) notifier_->notify();
}

std::shared_ptr<Notifier> CallbackQueue::notifier() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return notifier_;
}

Executor::Executor(int threads) : threads_(std::max(1, threads)), notifier_(std::make_shared<Notifier>()) {}

// Nodes may be gone before their executor: the destructor touches none of
// them (their queues hold the notifier by shared_ptr).
Executor::~Executor() = default;

void Executor::add(Node& node) {
  std::lock_guard<std::mutex> lock(nodes_mutex_);
  if (std::find(nodes_.begin(), nodes_.end(), &node) != nodes_.end()) return;
  nodes_.push_back(&node);
  nodes_snapshot_.reset();
  node.attachExecutorNotifier(notifier_);
}

void Executor::remove(Node& node) {
  std::lock_guard<std::mutex> lock(nodes_mutex_);
  nodes_.erase(std::remove(nodes_.begin(), nodes_.end(), &node), nodes_.end());
  nodes_snapshot_.reset();
  node.attachExecutorNotifier(nullptr);
}

namespace {
// What threw, for the node's report: the kind of entity and its name.
void reportException(Node& node, Executable& e, const std::string& what) {
  if (auto* s = dynamic_cast<ServiceBase*>(&e)) {
    node.onCallbackException(CallbackKind::Service, "service " + s->serviceName(), what);
  } else if (auto* t = dynamic_cast<Timer*>(&e)) {
    const double period_s = std::chrono::duration<double>(t->period()).count();
    std::ostringstream where;
    where << "timer (period " << period_s << " s)";
    node.onCallbackException(CallbackKind::Timer, where.str(), what);
  } else if (auto* sub = dynamic_cast<SubscriptionBase*>(&e)) {
    node.onCallbackException(CallbackKind::Subscription, "subscription on " + sub->topicName(), what);
  } else {
    node.onCallbackException(CallbackKind::Timer, "callback", what);
  }
}

// Runs e unless another thread is running it; returns whether it ran anything.
// *busy tells the caller that e is running elsewhere. A callback that throws
// does not end the process: the node hears of it (Node::onCallbackException)
// and e is queued again, so that work it left (a service's next requests) is
// done on the next pass.
bool runExclusive(Node& node, const std::shared_ptr<Executable>& e, bool* busy = nullptr) {
  std::unique_lock<std::mutex> lock(e->execution_mutex, std::try_to_lock);
  if (busy) *busy = !lock.owns_lock();
  if (!lock.owns_lock()) return false;
  std::string what;
  try {
    return e->execute();
  } catch (const std::exception& ex) {
    what = ex.what();
  } catch (...) {
    what = "unknown exception";
  }
  lock.unlock();
  reportException(node, *e, what);
  if (!dynamic_cast<Timer*>(e.get())) node.queue().push(e);
  return true;
}
}  // namespace

std::shared_ptr<const std::vector<Node*>> Executor::nodeList() {
  std::lock_guard<std::mutex> lock(nodes_mutex_);
  if (!nodes_snapshot_) nodes_snapshot_ = std::make_shared<const std::vector<Node*>>(nodes_);
  return nodes_snapshot_;
}

namespace {
// A lockstep node runs one callback at a time, in this fixed order (as
// rclcpp's default mutually exclusive callback group): two of its timers
// due on the same tick on two threads would finish in a different order
// each run, and the run would not repeat.
std::unique_lock<std::mutex> exclusive(Node& n) {
  std::unique_lock<std::mutex> lock(n.lockstepCallbackMutex(), std::defer_lock);
  if (n.lockstep()) lock.try_lock();
  return lock;
}
}  // namespace

// The work is counted before it is taken (popped, or found due), not once
// it runs: another thread's lockstepAfterWork that saw the queue empty or
// the timer no longer due must then see it in flight.
bool runReadyEntities(Node& n) {
  const auto node_lock = exclusive(n);
  if (n.lockstep() && !node_lock.owns_lock()) return false;  // its other callback runs on another thread
  bool any = false;
  while (true) {
    const Node::WorkInFlight counted(n);
    auto e = n.queue().pop();
    if (!e) break;
    bool busy = false;
    any |= runExclusive(n, e, &busy);
    if (busy) {  // another thread runs it: leave the new work for later
      n.queue().push(e);
      break;
    }
  }
  return any;
}

bool runDueTimers(Node& n) {
  const auto node_lock = exclusive(n);
  if (n.lockstep() && !node_lock.owns_lock()) return false;
  bool any = false;
  const auto entities = n.executables();  // keeps the snapshot alive while iterating
  for (const auto& e : *entities) {
    const Node::WorkInFlight counted(n);
    if (!e->isDue()) continue;
    any |= runExclusive(n, e);
  }
  return any;
}

bool Executor::runOne() {
  const auto list = nodeList();
  const auto& nodes = *list;
  bool any = false;
  // Ready entities first (data before timers, so timers see fresh inputs),
  // in node order, then due timers: a fixed order for reproducible runs.
  // Each run is counted on its node while it runs: another thread must not
  // acknowledge the node's tick meanwhile (lockstepAfterWork). A node that a
  // lockstep coordinator of this process drives is left to it.
  for (Node* n : nodes)
    if (!n->driven()) any |= runReadyEntities(*n);
  for (Node* n : nodes)
    if (!n->driven()) any |= runDueTimers(*n);
  // Lockstep: a node acknowledges a tick only after its work for it is done.
  for (Node* n : nodes)
    if (!n->driven()) n->lockstepAfterWork();
  return any;
}

int Executor::spinSome() {
  int count = 0;
  while (runOne()) {
    if (++count > 10000 || cancelled_) break;
  }
  return count;
}

std::chrono::steady_clock::time_point Executor::nextWake(std::chrono::steady_clock::time_point limit) {
  const auto list = nodeList();
  const auto& nodes = *list;
  auto wake = limit;
  for (Node* n : nodes) {
    if (n->driven()) continue;
    const auto entities = n->executables();
    for (const auto& e : *entities) {
      std::chrono::steady_clock::time_point t;
      if (e->nextWallDeadline(&t)) wake = std::min(wake, t);
    }
  }
  return wake;
}

void Executor::worker() {
  while (!cancelled_) {
    const std::uint64_t seen = notifier_->generation();
    if (runOne()) continue;
    // Simulated-time timers become due when /clock data arrives, which notifies.
    const auto limit = std::chrono::steady_clock::now() + std::chrono::milliseconds(50);
    notifier_->waitUntil(seen, nextWake(limit));
  }
}

void Executor::spin() {
  // A cancel() that came before spin() still stops it; the flag is re-armed
  // when spinning ends, so the executor can be spun again.
  std::vector<std::thread> extra;
  for (int i = 1; i < threads_; ++i) extra.emplace_back([this] { worker(); });
  worker();
  for (auto& t : extra) t.join();
  cancelled_ = false;
}

bool Executor::spinUntil(const std::function<bool()>& pred, std::chrono::nanoseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (cancelled_ || std::chrono::steady_clock::now() >= deadline) {
      cancelled_ = false;
      return pred();
    }
    const std::uint64_t seen = notifier_->generation();
    if (runOne()) continue;
    if (pred()) break;
    const auto limit = std::min(deadline, std::chrono::steady_clock::now() + std::chrono::milliseconds(20));
    notifier_->waitUntil(seen, nextWake(limit));
  }
  return true;
}

void Executor::cancel() {
  cancelled_ = true;
  notifier_->notify();
}

}  // namespace ironflight::framework
