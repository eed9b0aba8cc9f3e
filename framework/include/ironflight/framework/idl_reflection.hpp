// Run-time reflection of the project's IDL: parses the .idl files (the same
// ones fastddsgen compiles: hand-written ones and those the build generates from
// .msg/.srv, typedef'd arrays included) and decodes any XCDR1 payload of those types into
// a tree, printed as `ros2 topic echo` prints it. The CLI's `topic echo`, the
// recorder's checks and the decoder fuzz tests use it: one decoder for every
// type, instead of a printer per generated class.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace ironflight::framework {

struct IdlError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct DecodeError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct IdlType {
  enum class Kind {
    Bool,
    Char,
    Octet,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Float,
    Double,
    String,
    Struct,
    Sequence,
    Array
  };
  Kind kind = Kind::Int32;
  std::string struct_name;           // Struct: fully scoped name
  std::shared_ptr<IdlType> element;  // Sequence / Array
  std::vector<std::size_t> dims;     // Array
  std::size_t bound = 0;             // bounded string / sequence (0 = unbounded)
};

struct IdlMember {
  std::string name;
  IdlType type;
};

struct IdlStruct {
  std::string name;  // fully scoped, e.g. sensor_msgs::msg::Imu
  std::vector<IdlMember> members;
};

struct DecodedValue {
  enum class Kind { Scalar, String, Struct, List } kind = Kind::Scalar;
  std::string text;  // scalar as printed, or the string's content
  std::vector<std::pair<std::string, DecodedValue>> fields;
  std::vector<DecodedValue> items;
};

class IdlRegistry {
 public:
  // idl_root: the folder holding <pkg>/msg/<Name>.idl, or several separated by ':'
  // (searched in order, for each file and each #include).
  explicit IdlRegistry(std::string idl_root);
  // The default root: $IRONFLIGHT_IDL_DIR, else an install's share/ironflight/idl, else the source tree's idl/
  // and the build tree's .idl generated from .msg/.srv.
  static std::string defaultRoot();

  // Finds (loading on demand) the struct for a DDS type name
  // ("sensor_msgs::msg::dds_::Imu_") or ROS type name ("sensor_msgs/msg/Imu").
  const IdlStruct& structForType(const std::string& type_name);
  // Loads one .idl file (and its includes).
  void loadFile(const std::string& path);

  // Decodes a serialized payload (with its 4-byte encapsulation header).
  DecodedValue decode(const std::string& type_name, const std::vector<std::uint8_t>& payload);
  // Serializes a sample (little-endian CDR, with its encapsulation header) from YAML values as `ros2 topic pub` fills
  // one: a map of field names, nested maps for structs, lists for sequences and arrays; absent fields keep their
  // defaults (0, false, "", empty sequences, zeroed arrays). Throws IdlError naming the field (unknown field, value
  // of the wrong kind or out of range, list longer than its bound or of another length than its array).
  std::vector<std::uint8_t> encode(const std::string& type_name, const YAML::Node& values);

 private:
  const IdlStruct* find(const std::string& scoped) const;
  // The first root holding relative path rel (the first root when none does).
  std::string locate(const std::string& rel) const;
  std::string root_;
  std::vector<std::string> roots_;
  std::map<std::string, IdlStruct> structs_;
  std::map<std::string, IdlType> typedefs_;
  std::vector<std::string> loaded_;
};

// YAML as `ros2 topic echo` prints it.
std::string toYaml(const DecodedValue& v);

// "sensor_msgs::msg::dds_::Imu_" -> "sensor_msgs/msg/Imu" (services keep _Request/_Response).
std::string rosTypeName(const std::string& dds_type_name);
// "sensor_msgs/msg/Imu" -> "sensor_msgs::msg::dds_::Imu_".
std::string ddsTypeName(const std::string& ros_type_name);

}  // namespace ironflight::framework
