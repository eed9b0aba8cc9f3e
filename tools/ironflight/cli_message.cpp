#include "cli_message.hpp"

#include <algorithm>
#include <stdexcept>

namespace ironflight::cli {

using framework::DecodedValue;
using framework::IdlRegistry;
using framework::IdlStruct;
using framework::IdlType;

namespace {

// rosidl's member of an empty message: hidden from Python, so from what ros2 prints.
const char* kPlaceholder = "structure_needs_at_least_one_member";

std::string pythonString(const std::string& s) {
  const char quote = s.find('\'') != std::string::npos && s.find('"') == std::string::npos ? '"' : '\'';
  std::string out(1, quote);
  for (unsigned char c : s) {
    if (c == '\\') out += "\\\\";
    else if (c == static_cast<unsigned char>(quote)) out += std::string("\\") + quote;
    else if (c == '\n') out += "\\n";
    else if (c == '\t') out += "\\t";
    else if (c == '\r') out += "\\r";
    else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else out += static_cast<char>(c);
  }
  return out + quote;
}

bool isFloat(IdlType::Kind k) { return k == IdlType::Kind::Float || k == IdlType::Kind::Double; }
bool isNumeric(IdlType::Kind k) {
  using K = IdlType::Kind;
  return isFloat(k) || k == K::Int8 || k == K::UInt8 || k == K::Int16 || k == K::UInt16 || k == K::Int32 ||
         k == K::UInt32 || k == K::Int64 || k == K::UInt64;
}

// The decoder's float text (YAML's .nan/.inf) as Python's.
std::string pythonFloat(const std::string& text) {
  if (text == ".nan") return "nan";
  if (text == ".inf") return "inf";
  if (text == "-.inf") return "-inf";
  return text;
}

// numpy's repr of one float element: 1.0 -> "1.", 0.25 -> "0.25".
std::string numpyFloat(const std::string& text) {
  std::string s = pythonFloat(text);
  if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.pop_back();
  return s;
}

char arrayCode(IdlType::Kind k) {
  using K = IdlType::Kind;
  switch (k) {
    case K::Int8: return 'b';
    case K::UInt8: return 'B';
    case K::Int16: return 'h';
    case K::UInt16: return 'H';
    case K::Int32: return 'i';
    case K::UInt32: return 'I';
    case K::Int64: return 'q';
    case K::UInt64: return 'Q';
    case K::Float: return 'f';
    default: return 'd';
  }
}

std::string numpyDtype(IdlType::Kind k) {
  using K = IdlType::Kind;
  switch (k) {
    case K::Int8: return "int8";
    case K::UInt8: return "uint8";
    case K::Int16: return "int16";
    case K::UInt16: return "uint16";
    case K::Int32: return "int32";
    case K::UInt32: return "uint32";
    case K::UInt64: return "uint64";
    case K::Float: return "float32";
    default: return "";  // int64 and float64: numpy's defaults, not shown
  }
}

std::string repr(IdlRegistry& reg, const IdlType& t, const DecodedValue& v);

std::string structRepr(IdlRegistry& reg, const IdlStruct& s, const DecodedValue& v) {
  std::string name = framework::rosTypeName(s.name);  // pkg/msg/Name, whichever module the IDL declares it in
  std::replace(name.begin(), name.end(), '/', '.');
  std::string out = name + "(";
  bool first = true;
  for (std::size_t i = 0; i < s.members.size() && i < v.fields.size(); ++i) {
    if (s.members[i].name == kPlaceholder) continue;
    out += (first ? "" : ", ") + s.members[i].name + "=" + repr(reg, s.members[i].type, v.fields[i].second);
    first = false;
  }
  return out + ")";
}

std::string repr(IdlRegistry& reg, const IdlType& t, const DecodedValue& v) {
  using K = IdlType::Kind;
  switch (t.kind) {
    case K::Bool: return v.text == "true" ? "True" : "False";
    case K::Float:
    case K::Double: return pythonFloat(v.text);
    case K::String: return pythonString(v.text);
    case K::Octet: {
      char buf[16];
      std::snprintf(buf, sizeof buf, "b'\\x%02x'", std::stoi(v.text));
      return buf;
    }
    case K::Struct: return structRepr(reg, reg.structForType(t.struct_name), v);
    case K::Sequence:
    case K::Array: {
      const K e = t.element->kind;
      std::string items;
      for (std::size_t i = 0; i < v.items.size(); ++i) {
        const std::string item =
            t.kind == K::Array && isFloat(e) ? numpyFloat(v.items[i].text) : repr(reg, *t.element, v.items[i]);
        items += (i ? ", " : "") + item;
      }
      if (!isNumeric(e)) return "[" + items + "]";
      if (t.kind == K::Sequence)
        return std::string("array('") + arrayCode(e) + "'" + (v.items.empty() ? "" : ", [" + items + "]") + ")";
      const std::string dtype = numpyDtype(e);
      return "array([" + items + "]" + (dtype.empty() ? "" : ", dtype=" + dtype) + ")";
    }
    default: return v.text;
  }
}

}  // namespace

YAML::Node messageValues(const std::string& text) {
  YAML::Node n;
  try {
    n = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("the values are not YAML: " + e.msg + " (line " + std::to_string(e.mark.line + 1) +
                             ", column " + std::to_string(e.mark.column + 1) + ")");
  }
  if (n.IsNull()) return YAML::Node(YAML::NodeType::Map);
  if (!n.IsMap()) throw std::runtime_error("The passed value needs to be a dictionary in YAML format");
  return n;
}

std::string pythonRepr(IdlRegistry& reg, const std::string& type_name, const DecodedValue& v) {
  return structRepr(reg, reg.structForType(type_name), v);
}

}  // namespace ironflight::cli
