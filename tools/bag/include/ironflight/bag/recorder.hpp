// Recorder: records topics of the ROS graph into a rosbag2 bag (bag.hpp), as
// `ros2 bag record` does, from inside any process of the framework.
//
// Inputs:  ContextOptions (domain, distro, network) and RecorderOptions
//          (output directory, topic list or all, exclude regex, use_sim_time,
//          hidden and framework-internal topics left out by default).
// Output:  the bag directory; stop() closes it and returns its metadata.
//
// - The recorder owns its participant (Context), node and executor, even
//   inside a launch's process: a participant registers each type name once,
//   and the recorder's type-erased CDR type must not meet the generated type
//   of the same name that the components registered.
// - Topics are discovered continuously (every discovery_period) from the
//   context's graph, so topics that appear later are recorded too. Services
//   are not recorded.
// - QoS as rosbag2's recorder adapts to the offers: reliable only if every
//   publisher offers reliable, transient_local only if every publisher offers
//   it. Fast DDS 2.9 cannot report a remote writer's QoS, so the recorder asks
//   DDS's matching itself: it first subscribes reliable + transient_local and
//   reads the requested-incompatible-QoS status (which policy, for how many
//   writers); if some writer is incompatible it re-subscribes with the weaker
//   policy. The offers stored in the bag are these inferred profiles (history
//   "unknown", depth 0, as rmw reports offered profiles).
// - Each message is stamped with its receive time on the node's clock
//   (simulated time when the node has use_sim_time), in ns, as rosbag2 does.
// - Subscriptions deliver on the recorder's own executor thread into a
//   buffer; a writer thread commits it to sqlite every flush_period, so
//   recording never blocks DDS on disk I/O. The reader history is keep-all.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "ironflight/bag/bag.hpp"

#include "ironflight/framework/context.hpp"

namespace ironflight::bag {

struct RecorderOptions {
  std::string output_dir;           // the bag directory (must not exist, or be empty)
  std::vector<std::string> topics;  // record only these (absolute names); empty = every topic
  std::string exclude_regex;        // ECMAScript regex on topic names; empty = none
  std::chrono::milliseconds discovery_period{20};
  std::chrono::milliseconds flush_period{100};
  std::chrono::milliseconds qos_probe_timeout{500};  // longest wait for every writer to answer the QoS probe
  bool use_sim_time = false;                         // stamp with /clock time
  bool include_hidden_topics = false;                // topics with a token starting with '_' (as rosbag2's flag)
  // The framework's own traffic (framework::isInternalTopic: /lockstep/ack) is
  // left out of an all-topics recording unless this is set; a topic named in
  // `topics` is always recorded.
  bool include_internal_topics = false;
  std::string node_name = "_ironflight_recorder";
};

// The topic filter alone (for tests and the CLI): whether `topic` is recorded.
bool recorderSelects(const RecorderOptions& options, const std::string& topic);

class Recorder {
 public:
  // Validates the options (bad regex, topic names) and creates the bag.
  Recorder(framework::ContextOptions context, RecorderOptions options);
  ~Recorder();  // stop(), errors swallowed
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Starts discovering and recording.
  void start();
  // Stops, writes what was received and closes the bag. Idempotent.
  BagMetadata stop();

  // Waits until every selected topic in the graph (with a publisher) is
  // subscribed and the set of topics has not changed for `settle` (discovery
  // of other participants takes a few hundred ms); false on timeout. A
  // launcher calls it after start() and before activating nodes, so that the
  // first messages of the run are recorded too.
  bool waitUntilSubscribed(std::chrono::milliseconds timeout,
                           std::chrono::milliseconds settle = std::chrono::milliseconds(0)) const;

  // The bag directory (RecorderOptions::output_dir).
  const std::string& path() const;
  // Topics subscribed so far, with the QoS chosen for each.
  struct RecordedTopic {
    std::string name;
    std::string type;  // ROS type
    bool reliable = true;
    bool transient_local = false;
    int publishers = 0;
  };
  std::vector<RecordedTopic> recordedTopics() const;
  // Messages received so far on `topic` (0 if it is not recorded), or on every topic; some may not be committed yet.
  std::uint64_t messageCount(const std::string& topic) const;
  std::uint64_t messageCount() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace ironflight::bag
