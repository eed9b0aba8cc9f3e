// rosbag2 writer/reader: round trip, the db3 schema as rosbag2_storage_sqlite3
// (Humble) creates it, metadata.yaml as rosbag2_storage writes it, errors.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <tuple>

#include "ironflight/bag/bag.hpp"

using namespace ironflight::bag;
namespace fs = std::filesystem;

namespace {

BagWriterOptions batchOf(std::size_t n) {
  BagWriterOptions o;
  o.batch_size = n;
  return o;
}

class TempDir {
 public:
  TempDir() {
    static int n = 0;
    path_ = fs::temp_directory_path() / ("ironflight_test_bag_" + std::to_string(getpid()) + "_" + std::to_string(n++));
    fs::remove_all(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string bag(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

std::vector<std::uint8_t> payload(std::mt19937& rng, std::size_t n) {
  // A CDR little-endian encapsulation header, then random bytes.
  std::vector<std::uint8_t> v{0x00, 0x01, 0x00, 0x00};
  std::uniform_int_distribution<int> byte(0, 255);
  for (std::size_t i = 0; i < n; ++i) v.push_back(static_cast<std::uint8_t>(byte(rng)));
  return v;
}

struct Column {
  std::string name, type;
  int notnull, pk;
  bool operator==(const Column& o) const {
    return std::tie(name, type, notnull, pk) == std::tie(o.name, o.type, o.notnull, o.pk);
  }
};

std::vector<Column> columns(sqlite3* db, const std::string& table) {
  std::vector<Column> out;
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, ("PRAGMA table_info(" + table + ");").c_str(), -1, &st, nullptr), SQLITE_OK);
  while (sqlite3_step(st) == SQLITE_ROW) {
    out.push_back({reinterpret_cast<const char*>(sqlite3_column_text(st, 1)),
                   reinterpret_cast<const char*>(sqlite3_column_text(st, 2)), sqlite3_column_int(st, 3),
                   sqlite3_column_int(st, 5)});
  }
  sqlite3_finalize(st);
  return out;
}

std::int64_t scalarQuery(sqlite3* db, const std::string& sql) {
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  std::int64_t v = -1;
  if (sqlite3_step(st) == SQLITE_ROW) v = sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  return v;
}

std::string textQuery(sqlite3* db, const std::string& sql) {
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  std::string v;
  if (sqlite3_step(st) == SQLITE_ROW) v = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
  sqlite3_finalize(st);
  return v;
}

TopicMetadata topic(const std::string& name, const std::string& type, int reliability = 1, int durability = 2) {
  OfferedQos q;
  q.reliability = reliability;
  q.durability = durability;
  return {name, type, "cdr", offeredQosToYaml({q})};
}

}  // namespace

TEST(BagWriterReader, RoundTripInTimeOrderWithIdenticalBytes) {
  TempDir tmp;
  const std::string dir = tmp.bag("flight");
  std::mt19937 rng(20261212);
  struct Sent {
    std::string topic;
    std::int64_t t;
    std::vector<std::uint8_t> data;
  };
  std::vector<Sent> sent;
  {
    BagWriter w(dir, batchOf(7));
    w.createTopic(topic("/ground_truth/com", "geometry_msgs/msg/PoseStamped"));
    w.createTopic(topic("/flight/reference", "ironflight_msgs/msg/FlightReference"));
    w.createTopic(topic("/flight/reference", "ironflight_msgs/msg/FlightReference"));  // no-op
    std::uniform_int_distribution<std::int64_t> jitter(0, 5000000);
    for (int i = 0; i < 50; ++i) {
      // Receive times are not monotonic across topics: the reader must sort.
      const std::int64_t t = 1000000000LL + i * 10000000LL + jitter(rng);
      const std::string name = i % 3 ? "/ground_truth/com" : "/flight/reference";
      sent.push_back({name, t, payload(rng, 8 + static_cast<std::size_t>(i))});
      w.write(name, t, sent.back().data);
    }
    EXPECT_EQ(w.messageCount(), 50u);
    const BagMetadata m = w.close();
    EXPECT_EQ(m.message_count, 50u);
  }
  std::stable_sort(sent.begin(), sent.end(), [](const Sent& a, const Sent& b) { return a.t < b.t; });

  BagReader r(dir);
  ASSERT_EQ(r.topics().size(), 2u);
  EXPECT_EQ(r.topics()[0].name, "/ground_truth/com");
  EXPECT_EQ(r.topics()[1].type, "ironflight_msgs/msg/FlightReference");
  EXPECT_EQ(r.metadata().message_count, 50u);
  EXPECT_EQ(r.metadata().starting_time_ns, sent.front().t);
  EXPECT_EQ(r.metadata().duration_ns, sent.back().t - sent.front().t);
  std::uint64_t com = 0;
  for (const auto& t : r.metadata().topics_with_message_count)
    if (t.topic_metadata.name == "/ground_truth/com") com = t.message_count;
  EXPECT_EQ(com, 33u);

  const auto all = r.readAll();
  ASSERT_EQ(all.size(), sent.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].timestamp_ns, sent[i].t) << i;
    EXPECT_EQ(all[i].topic, sent[i].topic) << i;
    EXPECT_EQ(all[i].data, sent[i].data) << i;
  }
  r.setFilter({"/flight/reference"});
  const auto refs = r.readAll();
  EXPECT_EQ(refs.size(), 17u);
  for (const auto& m : refs) EXPECT_EQ(m.topic, "/flight/reference");
}

TEST(BagWriterReader, Db3SchemaIsRosbag2HumbleSqlite3) {
  TempDir tmp;
  const std::string dir = tmp.bag("schema_check");
  {
    BagWriter w(dir);
    w.createTopic(topic("/safety/events", "ironflight_msgs/msg/SafetyEvent", 1, 1));
    w.write("/safety/events", 42, {0, 1, 0, 0, 9});
    w.close();
  }
  ASSERT_TRUE(fs::exists(dir + "/schema_check_0.db3"));
  EXPECT_FALSE(fs::exists(dir + "/schema_check_0.db3-wal"));  // checkpointed at close
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2((dir + "/schema_check_0.db3").c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  // Columns as rosbag2_storage_sqlite3's SqliteStorage::initialize() creates them.
  EXPECT_EQ(columns(db, "schema"),
            (std::vector<Column>{{"schema_version", "INTEGER", 0, 1}, {"ros_distro", "TEXT", 1, 0}}));
  EXPECT_EQ(columns(db, "metadata"),
            (std::vector<Column>{
                {"id", "INTEGER", 0, 1}, {"metadata_version", "INTEGER", 1, 0}, {"metadata", "TEXT", 1, 0}}));
  EXPECT_EQ(columns(db, "topics"), (std::vector<Column>{{"id", "INTEGER", 0, 1},
                                                        {"name", "TEXT", 1, 0},
                                                        {"type", "TEXT", 1, 0},
                                                        {"serialization_format", "TEXT", 1, 0},
                                                        {"offered_qos_profiles", "TEXT", 1, 0}}));
  EXPECT_EQ(columns(db, "messages"), (std::vector<Column>{{"id", "INTEGER", 0, 1},
                                                          {"topic_id", "INTEGER", 1, 0},
                                                          {"timestamp", "INTEGER", 1, 0},
                                                          {"data", "BLOB", 1, 0}}));
  EXPECT_EQ(scalarQuery(db, "SELECT count(*) FROM sqlite_master WHERE type='table';"), 4);
  EXPECT_EQ(textQuery(db, "SELECT sql FROM sqlite_master WHERE name='timestamp_idx';"),
            "CREATE INDEX timestamp_idx ON messages (timestamp ASC)");
  EXPECT_EQ(scalarQuery(db, "SELECT schema_version FROM schema;"), 3);
  EXPECT_EQ(textQuery(db, "SELECT ros_distro FROM schema;"), "humble");
  EXPECT_EQ(scalarQuery(db, "SELECT timestamp FROM messages;"), 42);
  EXPECT_EQ(scalarQuery(db, "SELECT length(data) FROM messages;"), 5);
  EXPECT_EQ(textQuery(db, "SELECT serialization_format FROM topics;"), "cdr");
  EXPECT_EQ(scalarQuery(db, "SELECT metadata_version FROM metadata;"), 5);
  const YAML::Node inner = YAML::Load(textQuery(db, "SELECT metadata FROM metadata;"));
  EXPECT_EQ(inner["message_count"].as<int>(), 1);
  sqlite3_close(db);

  // metadata.yaml as rosbag2_storage's metadata_io writes it (version 5).
  const YAML::Node root = YAML::LoadFile(dir + "/metadata.yaml");
  const YAML::Node m = root["rosbag2_bagfile_information"];
  ASSERT_TRUE(m.IsMap());
  EXPECT_EQ(m["version"].as<int>(), 5);
  EXPECT_EQ(m["storage_identifier"].as<std::string>(), "sqlite3");
  EXPECT_EQ(m["duration"]["nanoseconds"].as<std::int64_t>(), 0);
  EXPECT_EQ(m["starting_time"]["nanoseconds_since_epoch"].as<std::int64_t>(), 42);
  EXPECT_EQ(m["message_count"].as<int>(), 1);
  ASSERT_EQ(m["topics_with_message_count"].size(), 1u);
  const YAML::Node t = m["topics_with_message_count"][0];
  EXPECT_EQ(t["topic_metadata"]["name"].as<std::string>(), "/safety/events");
  EXPECT_EQ(t["topic_metadata"]["type"].as<std::string>(), "ironflight_msgs/msg/SafetyEvent");
  EXPECT_EQ(t["topic_metadata"]["serialization_format"].as<std::string>(), "cdr");
  EXPECT_EQ(t["message_count"].as<int>(), 1);
  // offered_qos_profiles is a string holding a YAML list of rmw profiles.
  const YAML::Node qos = YAML::Load(t["topic_metadata"]["offered_qos_profiles"].as<std::string>());
  ASSERT_TRUE(qos.IsSequence());
  EXPECT_EQ(qos[0]["reliability"].as<int>(), 1);
  EXPECT_EQ(qos[0]["durability"].as<int>(), 1);
  EXPECT_EQ(qos[0]["history"].as<int>(), 3);
  EXPECT_EQ(qos[0]["deadline"]["sec"].as<std::int64_t>(), 2147483647);
  EXPECT_EQ(qos[0]["deadline"]["nsec"].as<std::int64_t>(), 4294967295LL);
  EXPECT_FALSE(qos[0]["avoid_ros_namespace_conventions"].as<bool>());
  EXPECT_EQ(m["compression_format"].as<std::string>(), "");
  EXPECT_EQ(m["compression_mode"].as<std::string>(), "");
  ASSERT_EQ(m["relative_file_paths"].size(), 1u);
  EXPECT_EQ(m["relative_file_paths"][0].as<std::string>(), "schema_check_0.db3");
  ASSERT_EQ(m["files"].size(), 1u);
  EXPECT_EQ(m["files"][0]["path"].as<std::string>(), "schema_check_0.db3");
  EXPECT_EQ(m["files"][0]["message_count"].as<int>(), 1);
  EXPECT_EQ(m["files"][0]["starting_time"]["nanoseconds_since_epoch"].as<std::int64_t>(), 42);
}

TEST(BagWriterReader, BatchesAreCommittedWhileWritingAndNothingIsLostAtClose) {
  TempDir tmp;
  const std::string dir = tmp.bag("batches");
  BagWriter w(dir, batchOf(1000));
  w.createTopic(topic("/imu", "sensor_msgs/msg/Imu", 2));
  for (int i = 0; i < 2500; ++i) w.write("/imu", i, {0, 1, 0, 0, static_cast<std::uint8_t>(i)});
  // WAL: a second connection sees the committed batches while the writer is open.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2((dir + "/batches_0.db3").c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  EXPECT_EQ(scalarQuery(db, "SELECT count(*) FROM messages;"), 2000);
  w.flush();
  EXPECT_EQ(scalarQuery(db, "SELECT count(*) FROM messages;"), 2500);
  sqlite3_close(db);
  const BagMetadata m = w.close();
  EXPECT_EQ(m.message_count, 2500u);
  EXPECT_EQ(m.duration_ns, 2499);
  EXPECT_THROW(w.write("/imu", 1, {0, 1, 0, 0}), BagError);
  EXPECT_EQ(BagReader(dir).readAll().size(), 2500u);
}

TEST(BagWriterReader, ClearErrors) {
  TempDir tmp;
  const std::string dir = tmp.bag("errors");
  {
    BagWriter w(dir);
    EXPECT_THROW(w.write("/nowhere", 1, {0, 1, 0, 0}), BagError);
    EXPECT_THROW(w.createTopic({"", "std_msgs/msg/String", "cdr", ""}), BagError);
  }
  try {
    BagWriter again(dir);
    FAIL() << "a non-empty bag directory was reused";
  } catch (const BagError& e) {
    EXPECT_NE(std::string(e.what()).find("not empty"), std::string::npos) << e.what();
  }
  try {
    BagReader r(tmp.bag("missing"));
    FAIL();
  } catch (const BagError& e) {
    EXPECT_NE(std::string(e.what()).find("no such bag directory"), std::string::npos) << e.what();
  }
  fs::create_directories(tmp.bag("plain"));
  try {
    BagReader r(tmp.bag("plain"));
    FAIL();
  } catch (const BagError& e) {
    EXPECT_NE(std::string(e.what()).find("no metadata.yaml"), std::string::npos) << e.what();
  }
  std::ofstream(tmp.bag("plain") + "/metadata.yaml") << "something: else\n";
  try {
    BagReader r(tmp.bag("plain"));
    FAIL();
  } catch (const BagError& e) {
    EXPECT_NE(std::string(e.what()).find("rosbag2_bagfile_information"), std::string::npos) << e.what();
  }
}

TEST(BagWriterReader, InfoPrintsWhatRos2BagInfoPrints) {
  TempDir tmp;
  const std::string dir = tmp.bag("info");
  {
    BagWriter w(dir);
    w.createTopic(topic("/a", "std_msgs/msg/String"));
    w.createTopic(topic("/b", "ironflight_msgs/msg/Heartbeat"));
    w.write("/a", 1000000000LL, {0, 1, 0, 0});
    w.write("/b", 3500000000LL, {0, 1, 0, 0});
    w.write("/b", 3600000000LL, {0, 1, 0, 0});
  }
  const std::string info = formatBagInfo(BagReader(dir).metadata());
  EXPECT_NE(info.find("Files:             info_0.db3\n"), std::string::npos) << info;
  EXPECT_NE(info.find("Storage id:        sqlite3\n"), std::string::npos) << info;
  EXPECT_NE(info.find("Duration:          2.600s\n"), std::string::npos) << info;
  EXPECT_NE(info.find("(1.000)\n"), std::string::npos) << info;
  EXPECT_NE(info.find("(3.600)\n"), std::string::npos) << info;
  EXPECT_NE(info.find("Messages:          3\n"), std::string::npos) << info;
  EXPECT_NE(info.find("Bag size:          "), std::string::npos) << info;
  EXPECT_NE(info.find("Topic information: Topic: /a | Type: std_msgs/msg/String | Count: 1 | "
                      "Serialization Format: cdr\n"
                      "                   Topic: /b | Type: ironflight_msgs/msg/Heartbeat | Count: 2 | "
                      "Serialization Format: cdr\n"),
            std::string::npos)
      << info;
}

TEST(OfferedQos, YamlRoundTrip) {
  OfferedQos a, b;
  a.reliability = 2;
  a.durability = 1;
  b.deadline_ns = 1500000000;
  const auto back = offeredQosFromYaml(offeredQosToYaml({a, b}));
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].reliability, 2);
  EXPECT_EQ(back[0].durability, 1);
  EXPECT_EQ(back[0].deadline_ns, 0);  // infinite
  EXPECT_EQ(back[1].deadline_ns, 1500000000);
}

// A writer killed mid-recording (SIGKILL: no close, no destructor) leaves a
// bag: metadata.yaml from the start, every committed batch in the database;
// the reader takes the counts from the database, reindexBag() rewrites
// metadata.yaml and marks the database closed.
TEST(BagWriterReader, AKilledWriterLeavesABagThatReadsAndReindexes) {
  TempDir tmp;
  const std::string dir = tmp.bag("killed");
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    BagWriterOptions o = batchOf(100);
    o.metadata_period = std::chrono::hours(1);  // metadata.yaml only from the start: the database must tell the rest
    BagWriter w(dir, o);
    w.createTopic(topic("/imu", "sensor_msgs/msg/Imu", 2));
    w.createTopic(topic("/clock", "rosgraph_msgs/msg/Clock"));
    for (int i = 0; i < 1050; ++i) w.write(i % 3 ? "/imu" : "/clock", 1000 + i, {0, 1, 0, 0, 7});
    w.flush();
    for (int i = 0; i < 10; ++i) w.write("/imu", 5000 + i, {0, 1, 0, 0, 8});  // buffered, never committed
    const char c = 1;
    if (write(ready[1], &c, 1) != 1) _exit(3);
    pause();
    _exit(0);
  }
  char c = 0;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  close(ready[0]);
  close(ready[1]);

  ASSERT_TRUE(fs::exists(dir + "/metadata.yaml"));
  {
    const BagReader r(dir);
    EXPECT_TRUE(r.recovered());
    EXPECT_EQ(r.metadata().message_count, 1050u);
    EXPECT_EQ(r.metadata().starting_time_ns, 1000);
    EXPECT_EQ(r.metadata().duration_ns, 1049);
    ASSERT_EQ(r.metadata().topics_with_message_count.size(), 2u);
    EXPECT_EQ(r.metadata().topics_with_message_count[0].message_count, 700u);  // /imu
    EXPECT_EQ(r.metadata().topics_with_message_count[1].message_count, 350u);  // /clock
    EXPECT_EQ(BagReader(dir).readAll().size(), 1050u);
  }
  // metadata.yaml itself still says what it said at the start.
  EXPECT_EQ(metadataFromYaml(YAML::Dump(YAML::LoadFile(dir + "/metadata.yaml")), "m").message_count, 0u);

  const BagMetadata m = reindexBag(dir);
  EXPECT_EQ(m.message_count, 1050u);
  EXPECT_EQ(m.relative_file_paths, std::vector<std::string>{"killed_0.db3"});
  const BagMetadata on_disk = metadataFromYaml(YAML::Dump(YAML::LoadFile(dir + "/metadata.yaml")), "m");
  EXPECT_EQ(on_disk.message_count, 1050u);
  EXPECT_EQ(on_disk.duration_ns, 1049);
  EXPECT_FALSE(fs::exists(dir + "/killed_0.db3-wal")) << "reindex checkpoints the WAL";
  BagReader after(dir);
  EXPECT_FALSE(after.recovered());
  EXPECT_EQ(after.metadata().message_count, 1050u);
  EXPECT_EQ(after.readAll().size(), 1050u);

  EXPECT_THROW(reindexBag(tmp.bag("nothing_here")), BagError);
}

// metadata.yaml is kept current while recording (metadata_period), so a
// rosbag2 reader that trusts it finds the messages of a killed recording too.
TEST(BagWriterReader, MetadataYamlIsKeptCurrentWhileWriting) {
  TempDir tmp;
  const std::string dir = tmp.bag("current");
  BagWriterOptions o = batchOf(1000);
  o.metadata_period = std::chrono::milliseconds(0);
  BagWriter w(dir, o);
  auto onDisk = [&dir] { return metadataFromYaml(YAML::Dump(YAML::LoadFile(dir + "/metadata.yaml")), "m"); };
  EXPECT_EQ(onDisk().message_count, 0u);
  EXPECT_EQ(onDisk().relative_file_paths, std::vector<std::string>{"current_0.db3"});
  w.createTopic(topic("/imu", "sensor_msgs/msg/Imu", 2));
  for (int i = 0; i < 40; ++i) w.write("/imu", i, {0, 1, 0, 0});
  w.flush();
  EXPECT_EQ(onDisk().message_count, 40u);
  ASSERT_EQ(onDisk().topics_with_message_count.size(), 1u);
  EXPECT_FALSE(fs::exists(dir + "/metadata.yaml.tmp"));
  w.close();
  EXPECT_EQ(onDisk().message_count, 40u);
}
