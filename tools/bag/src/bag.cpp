#include "ironflight/bag/bag.hpp"

#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

namespace ironflight::bag {

namespace fs = std::filesystem;

namespace {

// rmw reports DDS's infinite duration as {sec: INT32_MAX, nsec: UINT32_MAX}.
constexpr std::int64_t kInfiniteSec = 2147483647;
constexpr std::int64_t kInfiniteNsec = 4294967295LL;
constexpr int kDbSchemaVersion = 3;  // Humble: schema + metadata tables, no type hashes

YAML::Node encodeDuration(std::int64_t ns) {
  YAML::Node n;
  if (ns <= 0) {
    n["sec"] = kInfiniteSec;
    n["nsec"] = kInfiniteNsec;
  } else {
    n["sec"] = ns / 1000000000;
    n["nsec"] = ns % 1000000000;
  }
  return n;
}

std::int64_t decodeDuration(const YAML::Node& n) {
  if (!n || !n.IsMap()) return 0;
  const auto sec = n["sec"].as<std::int64_t>(0);
  const auto nsec = n["nsec"].as<std::int64_t>(0);
  if (sec >= kInfiniteSec && nsec >= kInfiniteNsec) return 0;
  return sec * 1000000000 + nsec;
}

void check(int rc, sqlite3* db, const std::string& what) {
  if (rc != SQLITE_OK && rc != SQLITE_DONE && rc != SQLITE_ROW)
    throw BagError(what + ": " + (db ? sqlite3_errmsg(db) : sqlite3_errstr(rc)));
}

void exec(sqlite3* db, const std::string& sql) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    std::string msg = err ? err : sqlite3_errstr(rc);
    sqlite3_free(err);
    throw BagError("sqlite: '" + sql.substr(0, 60) + "': " + msg);
  }
}

std::string readText(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

YAML::Node metadataNode(const BagMetadata& m) {
  YAML::Node node;
  node["version"] = m.version;
  node["storage_identifier"] = m.storage_identifier;
  node["duration"]["nanoseconds"] = m.duration_ns;
  node["starting_time"]["nanoseconds_since_epoch"] = m.starting_time_ns;
  node["message_count"] = m.message_count;
  YAML::Node topics(YAML::NodeType::Sequence);
  for (const auto& t : m.topics_with_message_count) {
    YAML::Node e;
    e["topic_metadata"]["name"] = t.topic_metadata.name;
    e["topic_metadata"]["type"] = t.topic_metadata.type;
    e["topic_metadata"]["serialization_format"] = t.topic_metadata.serialization_format;
    e["topic_metadata"]["offered_qos_profiles"] = t.topic_metadata.offered_qos_profiles;
    e["message_count"] = t.message_count;
    topics.push_back(e);
  }
  node["topics_with_message_count"] = topics;
  node["compression_format"] = m.compression_format;
  node["compression_mode"] = m.compression_mode;
  YAML::Node paths(YAML::NodeType::Sequence);
  for (const auto& p : m.relative_file_paths) paths.push_back(p);
  node["relative_file_paths"] = paths;
  YAML::Node files(YAML::NodeType::Sequence);
  for (const auto& f : m.files) {
    YAML::Node e;
    e["path"] = f.path;
    e["starting_time"]["nanoseconds_since_epoch"] = f.starting_time_ns;
    e["duration"]["nanoseconds"] = f.duration_ns;
    e["message_count"] = f.message_count;
    files.push_back(e);
  }
  node["files"] = files;
  return node;
}

std::string dump(const YAML::Node& n) {
  YAML::Emitter out;
  out << n;
  return std::string(out.c_str()) + "\n";
}

std::string formatFileSize(std::uint64_t bytes) {
  static const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double size = static_cast<double>(bytes);
  int index = 0;
  while (size >= 1024.0 && index < 4) {
    size /= 1024.0;
    ++index;
  }
  std::ostringstream s;
  s << std::fixed << std::setprecision(index == 0 ? 0 : 1) << size << " " << units[index];
  return s.str();
}

std::string formatTimePoint(std::int64_t ns) {
  const std::int64_t ms = ns / 1000000;
  const std::time_t sec = static_cast<std::time_t>(ms / 1000);
  std::ostringstream frac;
  frac << std::setw(3) << std::setfill('0') << (ms % 1000);
  std::tm tm{};
  localtime_r(&sec, &tm);
  std::ostringstream s;
  s << std::put_time(&tm, "%b %e %Y %H:%M:%S") << "." << frac.str() << " (" << sec << "." << frac.str() << ")";
  return s.str();
}

std::string formatDuration(std::int64_t ns) {
  const std::int64_t ms = ns / 1000000;
  std::ostringstream s;
  s << ms / 1000 << "." << std::setw(3) << std::setfill('0') << ms % 1000 << "s";
  return s.str();
}

}  // namespace

// ---- QoS and metadata YAML --------------------------------------------------

std::string offeredQosToYaml(const std::vector<OfferedQos>& profiles) {
  YAML::Node list(YAML::NodeType::Sequence);
  for (const auto& q : profiles) {
    YAML::Node n;
    n["history"] = q.history;
    n["depth"] = q.depth;
    n["reliability"] = q.reliability;
    n["durability"] = q.durability;
    n["deadline"] = encodeDuration(q.deadline_ns);
    n["lifespan"] = encodeDuration(q.lifespan_ns);
    n["liveliness"] = q.liveliness;
    n["liveliness_lease_duration"] = encodeDuration(q.liveliness_lease_ns);
    n["avoid_ros_namespace_conventions"] = q.avoid_ros_namespace_conventions;
    list.push_back(n);
  }
  if (profiles.empty()) return "";
  YAML::Emitter out;
  out << list;
  return out.c_str();
}

std::vector<OfferedQos> offeredQosFromYaml(const std::string& yaml) {
  std::vector<OfferedQos> out;
  if (yaml.empty()) return out;
  YAML::Node list;
  try {
    list = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw BagError("offered_qos_profiles: invalid YAML: " + e.msg);
  }
  if (!list.IsSequence()) throw BagError("offered_qos_profiles: expected a list of QoS profiles");
  for (const auto& n : list) {
    OfferedQos q;
    q.history = n["history"].as<int>(q.history);
    q.depth = n["depth"].as<std::uint64_t>(q.depth);
    q.reliability = n["reliability"].as<int>(q.reliability);
    q.durability = n["durability"].as<int>(q.durability);
    q.deadline_ns = decodeDuration(n["deadline"]);
    q.lifespan_ns = decodeDuration(n["lifespan"]);
    q.liveliness = n["liveliness"].as<int>(q.liveliness);
    q.liveliness_lease_ns = decodeDuration(n["liveliness_lease_duration"]);
    q.avoid_ros_namespace_conventions = n["avoid_ros_namespace_conventions"].as<bool>(false);
    out.push_back(q);
  }
  return out;
}

std::string metadataToYaml(const BagMetadata& m) {
  YAML::Node root;
  root["rosbag2_bagfile_information"] = metadataNode(m);
  return dump(root);
}

BagMetadata metadataFromYaml(const std::string& yaml, const std::string& label) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw BagError(label + ":" + std::to_string(e.mark.line + 1) + ": invalid YAML: " + e.msg);
  }
  const YAML::Node n = root ? root["rosbag2_bagfile_information"] : YAML::Node();
  if (!n || !n.IsMap()) throw BagError(label + ": not rosbag2 metadata (no 'rosbag2_bagfile_information')");
  BagMetadata m;
  try {
    m.version = n["version"].as<int>();
    m.storage_identifier = n["storage_identifier"].as<std::string>();
    m.duration_ns = n["duration"]["nanoseconds"].as<std::int64_t>();
    m.starting_time_ns = n["starting_time"]["nanoseconds_since_epoch"].as<std::int64_t>();
    m.message_count = n["message_count"].as<std::uint64_t>();
    for (const auto& t : n["topics_with_message_count"]) {
      TopicInformation ti;
      const YAML::Node tm = t["topic_metadata"];
      ti.topic_metadata.name = tm["name"].as<std::string>();
      ti.topic_metadata.type = tm["type"].as<std::string>();
      ti.topic_metadata.serialization_format = tm["serialization_format"].as<std::string>();
      ti.topic_metadata.offered_qos_profiles = tm["offered_qos_profiles"].as<std::string>("");
      ti.message_count = t["message_count"].as<std::uint64_t>();
      m.topics_with_message_count.push_back(ti);
    }
    m.compression_format = n["compression_format"].as<std::string>("");
    m.compression_mode = n["compression_mode"].as<std::string>("");
    for (const auto& p : n["relative_file_paths"]) m.relative_file_paths.push_back(p.as<std::string>());
    if (n["files"]) {
      for (const auto& f : n["files"]) {
        FileInformation fi;
        fi.path = f["path"].as<std::string>();
        fi.starting_time_ns = f["starting_time"]["nanoseconds_since_epoch"].as<std::int64_t>();
        fi.duration_ns = f["duration"]["nanoseconds"].as<std::int64_t>();
        fi.message_count = f["message_count"].as<std::uint64_t>();
        m.files.push_back(fi);
      }
    }
  } catch (const YAML::Exception& e) {
    throw BagError(label + ":" + std::to_string(e.mark.line + 1) + ": bad rosbag2 metadata: " + e.msg);
  }
  return m;
}

std::string formatBagInfo(const BagMetadata& m) {
  const std::string indent(19, ' ');
  std::ostringstream s;
  s << "\n";
  s << "Files:             ";
  for (std::size_t i = 0; i < m.relative_file_paths.size(); ++i)
    s << (i ? indent : "") << m.relative_file_paths[i] << "\n";
  if (m.relative_file_paths.empty()) s << "\n";
  s << "Bag size:          " << formatFileSize(m.bag_size) << "\n";
  s << "Storage id:        " << m.storage_identifier << "\n";
  s << "Duration:          " << formatDuration(m.duration_ns) << "\n";
  s << "Start:             " << formatTimePoint(m.starting_time_ns) << "\n";
  s << "End:               " << formatTimePoint(m.starting_time_ns + m.duration_ns) << "\n";
  s << "Messages:          " << m.message_count << "\n";
  s << "Topic information: ";
  for (std::size_t i = 0; i < m.topics_with_message_count.size(); ++i) {
    const auto& t = m.topics_with_message_count[i];
    s << (i ? indent : "") << "Topic: " << t.topic_metadata.name << " | Type: " << t.topic_metadata.type
      << " | Count: " << t.message_count << " | Serialization Format: " << t.topic_metadata.serialization_format
      << "\n";
  }
  if (m.topics_with_message_count.empty()) s << "\n";
  return s.str();
}

namespace {

// Replaces DIR/metadata.yaml atomically: a reader (or a crash) never sees half a file.
void writeMetadataFile(const fs::path& dir, const BagMetadata& m) {
  const fs::path meta = dir / "metadata.yaml", tmp = dir / "metadata.yaml.tmp";
  {
    std::ofstream f(tmp);
    f << metadataToYaml(m);
    f.flush();
    if (!f) throw BagError("cannot write '" + tmp.string() + "'");
  }
  std::error_code ec;
  fs::rename(tmp, meta, ec);
  if (ec) throw BagError("cannot write '" + meta.string() + "': " + ec.message());
}

// Whether the writer closed this database (rosbag2 schema >= 3 stores the
// metadata in it at close). A database without the table is an older bag,
// whose metadata.yaml is all there is.
bool databaseClosed(sqlite3* db) {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, "SELECT COUNT(*) FROM metadata;", -1, &st, nullptr) != SQLITE_OK) {
    sqlite3_finalize(st);
    return true;
  }
  const bool closed = sqlite3_step(st) == SQLITE_ROW && sqlite3_column_int64(st, 0) > 0;
  sqlite3_finalize(st);
  return closed;
}

// Stores the metadata in the db3's metadata table, as rosbag2 (schema >= 3)
// does at close: the mark of a closed database (databaseClosed).
void insertMetadataRow(sqlite3* db, const BagMetadata& m, const std::string& label) {
  sqlite3_stmt* st = nullptr;
  check(sqlite3_prepare_v2(db, "INSERT INTO metadata (metadata_version, metadata) VALUES (?, ?);", -1, &st, nullptr),
        db, label + "prepare metadata insert");
  const std::string inner = dump(metadataNode(m));
  sqlite3_bind_int(st, 1, m.version);
  sqlite3_bind_text(st, 2, inner.c_str(), -1, SQLITE_TRANSIENT);
  const int rc = sqlite3_step(st);
  sqlite3_finalize(st);
  check(rc, db, label + "insert metadata");
}

// The metadata that the databases themselves hold: topics, per-topic counts,
// per-file time ranges. `files`: (database, path relative to the bag).
BagMetadata metadataFromDatabases(const std::vector<std::pair<sqlite3*, std::string>>& files) {
  BagMetadata m;
  bool any = false;
  std::int64_t first = 0, last = 0;
  for (const auto& [db, rel] : files) {
    m.relative_file_paths.push_back(rel);
    std::map<std::int64_t, std::size_t> topic_of_id;  // topics table id -> index in m
    sqlite3_stmt* st = nullptr;
    check(sqlite3_prepare_v2(db, "SELECT id, name, type, serialization_format, offered_qos_profiles FROM topics;", -1,
                             &st, nullptr),
          db, "'" + rel + "' is not a rosbag2 sqlite3 file");
    auto text = [&st](int i) {
      const auto* t = sqlite3_column_text(st, i);
      return t ? std::string(reinterpret_cast<const char*>(t)) : std::string();
    };
    while (sqlite3_step(st) == SQLITE_ROW) {
      TopicMetadata t{text(1), text(2), text(3), text(4)};
      auto it = std::find_if(m.topics_with_message_count.begin(), m.topics_with_message_count.end(),
                             [&](const TopicInformation& x) { return x.topic_metadata.name == t.name; });
      if (it == m.topics_with_message_count.end()) {
        m.topics_with_message_count.push_back({t, 0});
        it = m.topics_with_message_count.end() - 1;
      }
      topic_of_id[sqlite3_column_int64(st, 0)] = static_cast<std::size_t>(it - m.topics_with_message_count.begin());
    }
    sqlite3_finalize(st);
    check(sqlite3_prepare_v2(
              db, "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages GROUP BY topic_id;", -1, &st,
              nullptr),
          db, "count messages in '" + rel + "'");
    FileInformation file{rel, 0, 0, 0};
    bool file_any = false;
    std::int64_t file_first = 0, file_last = 0;
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
      const auto count = static_cast<std::uint64_t>(sqlite3_column_int64(st, 1));
      const std::int64_t lo = sqlite3_column_int64(st, 2), hi = sqlite3_column_int64(st, 3);
      auto t = topic_of_id.find(sqlite3_column_int64(st, 0));
      if (t != topic_of_id.end()) m.topics_with_message_count[t->second].message_count += count;
      file.message_count += count;
      file_first = file_any ? std::min(file_first, lo) : lo;
      file_last = file_any ? std::max(file_last, hi) : hi;
      file_any = true;
    }
    check(rc, db, "count messages in '" + rel + "'");
    sqlite3_finalize(st);
    if (file_any) {
      file.starting_time_ns = file_first;
      file.duration_ns = file_last - file_first;
      first = any ? std::min(first, file_first) : file_first;
      last = any ? std::max(last, file_last) : file_last;
      any = true;
    }
    m.message_count += file.message_count;
    m.files.push_back(file);
  }
  m.starting_time_ns = any ? first : 0;
  m.duration_ns = any ? last - first : 0;
  return m;
}

}  // namespace

// ---- writer -----------------------------------------------------------------

BagWriter::BagWriter(const std::string& directory, BagWriterOptions options)
    : directory_(directory), options_(std::move(options)) {
  if (directory_.empty()) throw BagError("bag directory name is empty");
  while (directory_.size() > 1 && directory_.back() == '/') directory_.pop_back();
  const fs::path dir(directory_);
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw BagError("'" + directory_ + "' exists and is not a directory");
    if (!fs::is_empty(dir, ec)) throw BagError("bag directory '" + directory_ + "' already exists and is not empty");
  } else if (!fs::create_directories(dir, ec) || ec) {
    throw BagError("cannot create bag directory '" + directory_ + "': " + ec.message());
  }
  file_name_ = dir.filename().string() + "_0.db3";
  const std::string path = (dir / file_name_).string();
  check(sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr), db_,
        "cannot create '" + path + "'");
  // WAL + synchronous NORMAL: a crash loses at most the last uncommitted batch,
  // never the database; batched transactions keep up with kHz topics.
  exec(db_, "PRAGMA journal_mode=WAL;");
  exec(db_, "PRAGMA synchronous=NORMAL;");
  exec(db_,
       "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);"
       "CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,metadata TEXT NOT NULL);"
       "CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,"
       "serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL);"
       "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,timestamp INTEGER NOT NULL, "
       "data BLOB NOT NULL);"
       "CREATE INDEX timestamp_idx ON messages (timestamp ASC);");
  sqlite3_stmt* st = nullptr;
  check(sqlite3_prepare_v2(db_, "INSERT INTO schema (schema_version, ros_distro) VALUES (?, ?);", -1, &st, nullptr),
        db_, "prepare schema insert");
  sqlite3_bind_int(st, 1, kDbSchemaVersion);
  sqlite3_bind_text(st, 2, options_.ros_distro.c_str(), -1, SQLITE_TRANSIENT);
  const int rc = sqlite3_step(st);
  sqlite3_finalize(st);
  check(rc, db_, "insert schema version");
  check(sqlite3_prepare_v2(db_, "INSERT INTO messages (timestamp, topic_id, data) VALUES (?, ?, ?);", -1, &insert_,
                           nullptr),
        db_, "prepare message insert");
  // A bag from its first moment: a recording killed before any flush still opens.
  writeMetadataFileLocked();
}

void BagWriter::writeMetadataFileLocked() {
  writeMetadataFile(fs::path(directory_), computeMetadata());
  metadata_written_ = std::chrono::steady_clock::now();
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (...) {}
}

void BagWriter::createTopic(const TopicMetadata& topic) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_) throw BagError("bag '" + directory_ + "' is closed");
  for (const auto& t : topics_)
    if (t.meta.name == topic.name) return;
  if (topic.name.empty() || topic.type.empty()) throw BagError("a bag topic needs a name and a type");
  sqlite3_stmt* st = nullptr;
  check(sqlite3_prepare_v2(db_,
                           "INSERT INTO topics (name, type, serialization_format, offered_qos_profiles) "
                           "VALUES (?, ?, ?, ?);",
                           -1, &st, nullptr),
        db_, "prepare topic insert");
  sqlite3_bind_text(st, 1, topic.name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 2, topic.type.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 3, topic.serialization_format.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 4, topic.offered_qos_profiles.c_str(), -1, SQLITE_TRANSIENT);
  const int rc = sqlite3_step(st);
  sqlite3_finalize(st);
  check(rc, db_, "insert topic '" + topic.name + "'");
  topics_.push_back({topic, sqlite3_last_insert_rowid(db_), 0});
}

bool BagWriter::hasTopic(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& t : topics_)
    if (t.meta.name == name) return true;
  return false;
}

void BagWriter::updateTopicQos(const std::string& name, const std::string& offered_qos_profiles) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_) throw BagError("bag '" + directory_ + "' is closed");
  auto it = std::find_if(topics_.begin(), topics_.end(), [&](const Topic& t) { return t.meta.name == name; });
  if (it == topics_.end()) throw BagError("topic '" + name + "' has not been created yet (createTopic first)");
  sqlite3_stmt* st = nullptr;
  check(sqlite3_prepare_v2(db_, "UPDATE topics SET offered_qos_profiles = ? WHERE id = ?;", -1, &st, nullptr), db_,
        "prepare topic update");
  sqlite3_bind_text(st, 1, offered_qos_profiles.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int64(st, 2, it->id);
  const int rc = sqlite3_step(st);
  sqlite3_finalize(st);
  check(rc, db_, "update topic '" + name + "'");
  it->meta.offered_qos_profiles = offered_qos_profiles;
}

void BagWriter::write(const std::string& topic, std::int64_t timestamp_ns, std::vector<std::uint8_t> data) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_) throw BagError("bag '" + directory_ + "' is closed");
  if (std::none_of(topics_.begin(), topics_.end(), [&](const Topic& t) { return t.meta.name == topic; }))
    throw BagError("topic '" + topic + "' has not been created yet (createTopic first)");
  buffer_.push_back({topic, timestamp_ns, std::move(data)});
  if (buffer_.size() >= options_.batch_size) flushLocked();
}

void BagWriter::flush() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!closed_) flushLocked();
}

void BagWriter::flushLocked() {
  if (buffer_.empty()) return;
  exec(db_, "BEGIN TRANSACTION;");
  try {
    for (const auto& m : buffer_) {
      auto it = std::find_if(topics_.begin(), topics_.end(), [&](const Topic& t) { return t.meta.name == m.topic; });
      if (it == topics_.end()) throw BagError("topic '" + m.topic + "' has not been created yet (createTopic first)");
      sqlite3_bind_int64(insert_, 1, m.timestamp_ns);
      sqlite3_bind_int64(insert_, 2, it->id);
      sqlite3_bind_blob64(insert_, 3, m.data.data(), m.data.size(), SQLITE_STATIC);
      const int rc = sqlite3_step(insert_);
      sqlite3_reset(insert_);
      check(rc, db_, "insert message on '" + m.topic + "'");
      ++it->count;
      if (total_ == 0 || m.timestamp_ns < min_ns_) min_ns_ = m.timestamp_ns;
      if (total_ == 0 || m.timestamp_ns > max_ns_) max_ns_ = m.timestamp_ns;
      ++total_;
    }
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK;", nullptr, nullptr, nullptr);
    buffer_.clear();
    throw;
  }
  exec(db_, "COMMIT;");
  buffer_.clear();
  if (std::chrono::steady_clock::now() - metadata_written_ >= options_.metadata_period) writeMetadataFileLocked();
}

std::uint64_t BagWriter::messageCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return total_ + buffer_.size();
}

BagMetadata BagWriter::computeMetadata() {
  BagMetadata m;
  m.relative_file_paths = {file_name_};
  m.message_count = total_;
  m.starting_time_ns = total_ ? min_ns_ : 0;
  m.duration_ns = total_ ? max_ns_ - min_ns_ : 0;
  for (const auto& t : topics_) m.topics_with_message_count.push_back({t.meta, t.count});
  m.files.push_back({file_name_, m.starting_time_ns, m.duration_ns, total_});
  return m;
}

BagMetadata BagWriter::close() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_) return final_;
  flushLocked();
  final_ = computeMetadata();
  insertMetadataRow(db_, final_, "");
  sqlite3_finalize(insert_);
  insert_ = nullptr;
  // Closing the last connection checkpoints the WAL into the db3 and removes it.
  check(sqlite3_close(db_), db_, "close database");
  db_ = nullptr;
  closed_ = true;
  std::error_code ec;
  final_.bag_size = fs::file_size(fs::path(directory_) / file_name_, ec);
  writeMetadataFile(fs::path(directory_), final_);
  return final_;
}

// ---- reader -----------------------------------------------------------------

BagReader::BagReader(const std::string& directory) : directory_(directory) {
  const fs::path dir(directory_);
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw BagError("no such bag directory: '" + directory_ + "'");
  if (!fs::is_directory(dir, ec)) throw BagError("'" + directory_ + "' is not a directory (a bag is a directory)");
  const fs::path meta = dir / "metadata.yaml";
  if (!fs::exists(meta, ec))
    throw BagError("'" + directory_ + "' is not a bag: it has no metadata.yaml (a recording that died before " +
                   "writing it: 'ironflight bag reindex " + directory_ + "' rebuilds it from the database)");
  metadata_ = metadataFromYaml(readText(meta), meta.string());
  if (metadata_.storage_identifier != "sqlite3")
    throw BagError(meta.string() + ": storage '" + metadata_.storage_identifier + "' is not supported (only sqlite3)");
  if (!metadata_.compression_format.empty())
    throw BagError(meta.string() + ": compressed bags (" + metadata_.compression_format + ") are not supported");
  for (const auto& rel : metadata_.relative_file_paths) {
    // rosbag2 before Foxy stored paths with the bag directory prefixed.
    fs::path p = dir / rel;
    if (!fs::exists(p, ec)) p = dir / fs::path(rel).filename();
    if (!fs::exists(p, ec)) throw BagError(meta.string() + ": storage file '" + rel + "' is missing");
    metadata_.bag_size += fs::file_size(p, ec);
    sqlite3* db = nullptr;
    const int rc = sqlite3_open_v2(p.string().c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
    if (rc != SQLITE_OK) {
      const std::string msg = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
      sqlite3_close(db);
      throw BagError("cannot open '" + p.string() + "': " + msg);
    }
    dbs_.push_back(db);
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, "SELECT name, type, serialization_format, offered_qos_profiles FROM topics ORDER BY id;",
                           -1, &st, nullptr) != SQLITE_OK)
      throw BagError("'" + p.string() + "' is not a rosbag2 sqlite3 file: " + sqlite3_errmsg(db));
    while (sqlite3_step(st) == SQLITE_ROW) {
      TopicMetadata t;
      auto col = [&](int i) {
        const auto* s = sqlite3_column_text(st, i);
        return s ? std::string(reinterpret_cast<const char*>(s)) : std::string();
      };
      t.name = col(0);
      t.type = col(1);
      t.serialization_format = col(2);
      t.offered_qos_profiles = col(3);
      if (std::none_of(topics_.begin(), topics_.end(), [&](const TopicMetadata& x) { return x.name == t.name; }))
        topics_.push_back(t);
    }
    sqlite3_finalize(st);
  }
  // Never closed (killed mid-recording): metadata.yaml may lag the database.
  if (std::any_of(dbs_.begin(), dbs_.end(), [](sqlite3* db) { return !databaseClosed(db); })) {
    std::vector<std::pair<sqlite3*, std::string>> files;
    for (std::size_t i = 0; i < dbs_.size(); ++i) files.emplace_back(dbs_[i], metadata_.relative_file_paths[i]);
    BagMetadata m = metadataFromDatabases(files);
    m.version = metadata_.version;
    m.storage_identifier = metadata_.storage_identifier;
    m.bag_size = metadata_.bag_size;
    metadata_ = m;
    recovered_ = true;
  }
}

BagReader::~BagReader() {
  if (query_) sqlite3_finalize(query_);
  for (auto* db : dbs_) sqlite3_close(db);
}

void BagReader::setFilter(const std::vector<std::string>& topics) {
  filter_ = topics;
  if (query_) sqlite3_finalize(query_);
  query_ = nullptr;
  file_index_ = 0;
}

void BagReader::prepare() {
  std::string sql =
      "SELECT messages.timestamp, topics.name, messages.data FROM messages JOIN topics ON messages.topic_id = "
      "topics.id";
  if (!filter_.empty()) {
    sql += " WHERE topics.name IN (";
    for (std::size_t i = 0; i < filter_.size(); ++i) sql += i ? ",?" : "?";
    sql += ")";
  }
  sql += " ORDER BY messages.timestamp, messages.id;";
  sqlite3* db = dbs_[file_index_];
  check(sqlite3_prepare_v2(db, sql.c_str(), -1, &query_, nullptr), db, "query messages");
  for (std::size_t i = 0; i < filter_.size(); ++i)
    sqlite3_bind_text(query_, static_cast<int>(i + 1), filter_[i].c_str(), -1, SQLITE_TRANSIENT);
}

bool BagReader::readNext(BagMessage* out) {
  while (file_index_ < dbs_.size()) {
    if (!query_) prepare();
    const int rc = sqlite3_step(query_);
    if (rc == SQLITE_ROW) {
      out->timestamp_ns = sqlite3_column_int64(query_, 0);
      const auto* name = sqlite3_column_text(query_, 1);
      out->topic = name ? reinterpret_cast<const char*>(name) : "";
      const auto* blob = static_cast<const std::uint8_t*>(sqlite3_column_blob(query_, 2));
      const int n = sqlite3_column_bytes(query_, 2);
      out->data.assign(blob, blob + n);
      return true;
    }
    check(rc, dbs_[file_index_], "read messages");
    sqlite3_finalize(query_);
    query_ = nullptr;
    ++file_index_;
  }
  return false;
}

std::vector<BagMessage> BagReader::readAll() {
  std::vector<BagMessage> out;
  BagMessage m;
  while (readNext(&m)) out.push_back(m);
  return out;
}

// ---- reindex ----------------------------------------------------------------

BagMetadata reindexBag(const std::string& directory) {
  const fs::path dir(directory);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw BagError("no such bag directory: '" + directory + "'");
  // The storage files: <name>_<N>.db3, in N order (rosbag2 splits so).
  std::vector<std::pair<long, std::string>> found;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() != ".db3") continue;
    const auto us = name.rfind('_');
    long index = 0;
    try {
      index = us == std::string::npos ? 0 : std::stol(name.substr(us + 1));
    } catch (const std::exception&) {
      index = 0;
    }
    found.emplace_back(index, name);
  }
  if (found.empty()) throw BagError("'" + directory + "' holds no .db3 file to reindex");
  std::sort(found.begin(), found.end());
  std::vector<std::pair<sqlite3*, std::string>> files;
  auto closeAll = [&files] {
    for (auto& f : files) sqlite3_close(f.first);
  };
  try {
    for (const auto& [index, name] : found) {
      sqlite3* db = nullptr;
      const std::string path = (dir / name).string();
      // Read-write: opening replays the WAL of a killed writer, closing checkpoints it.
      const int rc = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr);
      files.emplace_back(db, name);
      check(rc, db, "cannot open '" + path + "'");
    }
    BagMetadata m = metadataFromDatabases(files);
    // Mark each database closed, as the writer does, so readers trust metadata.yaml again.
    for (const auto& [db, name] : files)
      if (!databaseClosed(db)) insertMetadataRow(db, m, "'" + name + "': ");
    closeAll();
    files.clear();
    for (const auto& [index, name] : found) m.bag_size += fs::file_size(dir / name, ec);
    writeMetadataFile(dir, m);
    return m;
  } catch (...) {
    closeAll();
    throw;
  }
}

}  // namespace ironflight::bag
