// rosbag2 bags in the sqlite3 storage format, as ROS 2 Humble writes them.
// Plain C++ over sqlite3 and yaml-cpp: no DDS.
//
// A bag is a directory DIR holding
//   metadata.yaml         rosbag2_bagfile_information, version 5 (Humble)
//   <basename(DIR)>_0.db3 sqlite3, schema version 3 (Humble 0.15.4+):
//     schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL)
//     metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL, metadata TEXT NOT NULL)
//     topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
//            serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL)
//     messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL,
//              data BLOB NOT NULL), index timestamp_idx on messages(timestamp ASC)
// Message data are the serialized CDR bytes with their 4-byte encapsulation
// header (rmw's serialized message); timestamps are receive times in ns.
//
// BagWriter: createTopic() then write() (buffered; flush() commits the buffer
// in one transaction, the database is in WAL mode); close() flushes, stores
// the metadata in the metadata table and writes metadata.yaml.
// Crash safety: metadata.yaml is written when the bag is created and again
// after a flush once metadata_period has passed (replaced atomically), so a
// recording killed mid-run is still a bag that rosbag2 opens; its database
// holds every committed batch (WAL). A bag that was never closed has no row in
// the db3's metadata table: BagReader then takes the topics and counts from
// the database itself (recovered()), and reindexBag() rewrites metadata.yaml
// from it, as `ros2 bag reindex` does.
// BagReader: metadata(), topics(), readNext() in timestamp order.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace ironflight::bag {

struct BagError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One offered QoS profile, in rmw_qos_profile_t's enum values (what rosbag2
// stores in offered_qos_profiles). Durations: 0 = infinite.
struct OfferedQos {
  int history = 3;  // 0 system default, 1 keep last, 2 keep all, 3 unknown (rmw reports offers so)
  std::uint64_t depth = 0;
  int reliability = 1;  // 0 system default, 1 reliable, 2 best effort
  int durability = 2;   // 0 system default, 1 transient local, 2 volatile
  std::int64_t deadline_ns = 0;
  std::int64_t lifespan_ns = 0;
  int liveliness = 1;  // 1 automatic, 3 manual by topic
  std::int64_t liveliness_lease_ns = 0;
  bool avoid_ros_namespace_conventions = false;
};
// The YAML list rosbag2 stores in the offered_qos_profiles column/field.
std::string offeredQosToYaml(const std::vector<OfferedQos>& profiles);
// Its inverse: empty text gives no profile, a missing key keeps OfferedQos's default; bad YAML throws BagError.
std::vector<OfferedQos> offeredQosFromYaml(const std::string& yaml);

struct TopicMetadata {
  std::string name;  // /ground_truth/com
  std::string type;  // geometry_msgs/msg/PoseStamped
  std::string serialization_format = "cdr";
  std::string offered_qos_profiles;  // offeredQosToYaml(...)
};

struct TopicInformation {
  TopicMetadata topic_metadata;
  std::uint64_t message_count = 0;
};

struct FileInformation {
  std::string path;  // relative to the bag directory
  std::int64_t starting_time_ns = 0;
  std::int64_t duration_ns = 0;
  std::uint64_t message_count = 0;
};

struct BagMetadata {
  int version = 5;
  std::string storage_identifier = "sqlite3";
  std::vector<std::string> relative_file_paths;
  std::int64_t duration_ns = 0;
  std::int64_t starting_time_ns = 0;
  std::uint64_t message_count = 0;
  std::vector<TopicInformation> topics_with_message_count;
  std::string compression_format;
  std::string compression_mode;
  std::vector<FileInformation> files;
  std::uint64_t bag_size = 0;  // bytes of the storage files (not in the YAML)
};

// metadata.yaml text (with the rosbag2_bagfile_information root key).
std::string metadataToYaml(const BagMetadata& m);
// Parses metadata.yaml text; `label` names the file in errors.
BagMetadata metadataFromYaml(const std::string& yaml, const std::string& label);

// What `ros2 bag info DIR` prints for this metadata.
std::string formatBagInfo(const BagMetadata& m);

struct BagMessage {
  std::string topic;
  std::int64_t timestamp_ns = 0;
  std::vector<std::uint8_t> data;
};

struct BagWriterOptions {
  std::size_t batch_size = 1000;  // write() flushes by itself past this many buffered messages
  std::string ros_distro = "humble";
  // metadata.yaml is rewritten after a flush once this much wall time passed
  // since the last write (0: at every flush).
  std::chrono::milliseconds metadata_period{500};
};

class BagWriter {
 public:
  // Creates the bag directory (it must not exist, or be empty) and its db3.
  explicit BagWriter(const std::string& directory, BagWriterOptions options = {});
  ~BagWriter();  // close(), errors swallowed
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  // Adds a topic (once per name; a second call with the same name is a no-op).
  void createTopic(const TopicMetadata& topic);
  // Whether createTopic() added `name` (creating throws BagError once closed, or without a name or type). Thread-safe.
  bool hasTopic(const std::string& name) const;
  // Replaces a created topic's offered_qos_profiles (topics table and metadata).
  void updateTopicQos(const std::string& name, const std::string& offered_qos_profiles);
  // Buffers one message of a created topic. Thread-safe.
  void write(const std::string& topic, std::int64_t timestamp_ns, std::vector<std::uint8_t> data);
  // Commits every buffered message in one transaction. Thread-safe.
  void flush();
  // Flushes, stores the metadata (metadata table and metadata.yaml) and
  // closes the database. Further writes throw. Returns the metadata written.
  BagMetadata close();

  // As given; messageCount(): messages written so far, the buffered ones included.
  const std::string& directory() const { return directory_; }
  std::uint64_t messageCount() const;

 private:
  void flushLocked();
  BagMetadata computeMetadata();
  void writeMetadataFileLocked();

  std::string directory_;
  std::string file_name_;
  BagWriterOptions options_;
  mutable std::mutex mutex_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_ = nullptr;
  struct Topic {
    TopicMetadata meta;
    std::int64_t id;
    std::uint64_t count = 0;
  };
  std::vector<Topic> topics_;
  std::vector<BagMessage> buffer_;
  std::int64_t min_ns_ = 0, max_ns_ = 0;
  std::uint64_t total_ = 0;
  bool closed_ = false;
  BagMetadata final_;
  std::chrono::steady_clock::time_point metadata_written_;
};

class BagReader {
 public:
  // Opens DIR (reads metadata.yaml and opens its storage files read-only).
  // Throws BagError naming the problem (no directory, not a bag, bad file).
  explicit BagReader(const std::string& directory);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  // From metadata.yaml, or from the database when recovered(); bag_size is the storage files' size on disk.
  const BagMetadata& metadata() const { return metadata_; }
  // The recording was not closed (killed, crashed): metadata() was read from
  // the database, not from metadata.yaml (which may be behind).
  bool recovered() const { return recovered_; }
  // Topics as stored in the db3 topics table(s), in id order.
  const std::vector<TopicMetadata>& topics() const { return topics_; }
  // Restricts readNext() to these topics (empty: all); restarts reading.
  void setFilter(const std::vector<std::string>& topics);
  // Next message in timestamp order (then insertion order); false at the end.
  bool readNext(BagMessage* out);
  // The remaining messages (readNext() to the end), all in memory.
  std::vector<BagMessage> readAll();

 private:
  void prepare();

  std::string directory_;
  BagMetadata metadata_;
  std::vector<TopicMetadata> topics_;
  std::vector<sqlite3*> dbs_;
  std::vector<std::string> filter_;
  std::size_t file_index_ = 0;
  sqlite3_stmt* query_ = nullptr;
  bool recovered_ = false;
};

// Rebuilds DIR/metadata.yaml from the bag's db3 files (every `*_N.db3` in DIR,
// in N order), as `ros2 bag reindex` does: for a recording that was killed
// before it closed. Opens each database read-write, which replays its WAL.
// Returns the metadata written; throws BagError naming the problem.
BagMetadata reindexBag(const std::string& directory);

}  // namespace ironflight::bag
