#include "ironflight/framework/idl_reflection.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <type_traits>

#include "ironflight/framework/data_path.hpp"

#ifndef IRONFLIGHT_SOURCE_IDL_DIR
#define IRONFLIGHT_SOURCE_IDL_DIR "idl"
#endif

namespace ironflight::framework {

// ---- names -------------------------------------------------------------------

std::string rosTypeName(const std::string& dds) {
  std::string s = dds;
  const auto pos = s.find("::dds_::");
  if (pos != std::string::npos) {
    s = s.substr(0, pos) + "::" + s.substr(pos + 8);
    if (!s.empty() && s.back() == '_') s.pop_back();
  }
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.compare(i, 2, "::") == 0) {
      out += '/';
      ++i;
    } else {
      out += s[i];
    }
  }
  return out;
}

std::string ddsTypeName(const std::string& ros) {
  const auto last = ros.rfind('/');
  if (last == std::string::npos) return ros;
  std::string head = ros.substr(0, last), out;
  for (char c : head) out += c == '/' ? std::string("::") : std::string(1, c);
  return out + "::dds_::" + ros.substr(last + 1) + "_";
}

// ---- parser ------------------------------------------------------------------

namespace {

struct Lexer {
  std::vector<std::string> tokens;
  std::size_t pos = 0;
  std::string file;

  const std::string& peek() const {
    static const std::string end;
    return pos < tokens.size() ? tokens[pos] : end;
  }
  std::string next() {
    if (pos >= tokens.size()) throw IdlError(file + ": unexpected end of file");
    return tokens[pos++];
  }
  void expect(const std::string& t) {
    const std::string got = next();
    if (got != t) throw IdlError(file + ": expected '" + t + "', got '" + got + "'");
  }
};

std::vector<std::string> tokenize(const std::string& text, std::vector<std::string>* includes) {
  std::vector<std::string> out;
  std::size_t i = 0;
  const std::size_t n = text.size();
  while (i < n) {
    const char c = text[i];
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    if (c == '/' && i + 1 < n && text[i + 1] == '/') {
      while (i < n && text[i] != '\n') ++i;
      continue;
    }
    if (c == '/' && i + 1 < n && text[i + 1] == '*') {
      const auto e = text.find("*/", i + 2);
      i = e == std::string::npos ? n : e + 2;
      continue;
    }
    if (c == '#') {  // preprocessor: keep #include "..." only
      const auto e = text.find('\n', i);
      const std::string line = text.substr(i, e == std::string::npos ? std::string::npos : e - i);
      const auto q1 = line.find('"');
      if (line.rfind("#include", 0) == 0 && q1 != std::string::npos) {
        const auto q2 = line.find('"', q1 + 1);
        includes->push_back(line.substr(q1 + 1, q2 - q1 - 1));
      }
      i = e == std::string::npos ? n : e;
      continue;
    }
    if (c == '"') {
      std::size_t j = i + 1;
      while (j < n && text[j] != '"') j += text[j] == '\\' ? 2 : 1;
      out.push_back(text.substr(i, j - i + 1));
      i = j + 1;
      continue;
    }
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-' ||
        (c == ':' && i + 1 < n && text[i + 1] == ':')) {
      std::size_t j = i;
      while (j < n && (std::isalnum(static_cast<unsigned char>(text[j])) || text[j] == '_' || text[j] == '.' ||
                       (text[j] == ':' && j + 1 < n && text[j + 1] == ':') || (j == i && text[j] == '-'))) {
        j += (text[j] == ':') ? 2 : 1;
      }
      out.push_back(text.substr(i, j - i));
      i = j;
      continue;
    }
    out.push_back(std::string(1, c));
    ++i;
  }
  return out;
}

IdlType::Kind basicKind(const std::string& t, bool* ok) {
  static const std::map<std::string, IdlType::Kind> m = {
      {"boolean", IdlType::Kind::Bool},  {"char", IdlType::Kind::Char},     {"octet", IdlType::Kind::Octet},
      {"int8", IdlType::Kind::Int8},     {"uint8", IdlType::Kind::UInt8},   {"int16", IdlType::Kind::Int16},
      {"uint16", IdlType::Kind::UInt16}, {"int32", IdlType::Kind::Int32},   {"uint32", IdlType::Kind::UInt32},
      {"int64", IdlType::Kind::Int64},   {"uint64", IdlType::Kind::UInt64}, {"float", IdlType::Kind::Float},
      {"double", IdlType::Kind::Double}, {"short", IdlType::Kind::Int16},   {"long", IdlType::Kind::Int32},
      {"string", IdlType::Kind::String}, {"wchar", IdlType::Kind::UInt16}};
  auto it = m.find(t);
  *ok = it != m.end();
  return *ok ? it->second : IdlType::Kind::Int32;
}

void skipAnnotation(Lexer& lx) {
  while (lx.peek() == "@") {
    lx.next();
    lx.next();  // name
    if (lx.peek() == "(") {
      int depth = 0;
      do {
        const std::string t = lx.next();
        if (t == "(") ++depth;
        if (t == ")") --depth;
      } while (depth > 0);
    }
  }
}

// Scoped name of a struct or typedef, looked up innermost scope first as IDL does.
template <class Known>
std::string resolve(const std::string& name, const std::vector<std::string>& scope, const Known& known) {
  if (name.rfind("::", 0) == 0) return name.substr(2);
  for (std::size_t k = scope.size() + 1; k-- > 0;) {
    std::string candidate;
    for (std::size_t i = 0; i < k; ++i) candidate += scope[i] + "::";
    candidate += name;
    if (known.count(candidate)) return candidate;
  }
  return name;
}

// What a file's declarations add to: structs and typedefs by scoped name.
struct Declarations {
  std::map<std::string, IdlStruct>* structs;
  std::map<std::string, IdlType>* typedefs;
};

std::vector<std::size_t> parseDims(Lexer& lx) {
  std::vector<std::size_t> dims;
  while (lx.peek() == "[") {
    lx.next();
    dims.push_back(std::stoul(lx.next()));
    lx.expect("]");
  }
  return dims;
}

IdlType arrayOf(const IdlType& element, const std::vector<std::size_t>& dims) {
  if (dims.empty()) return element;
  IdlType arr;
  arr.kind = IdlType::Kind::Array;
  arr.element = std::make_shared<IdlType>(element);
  arr.dims = dims;
  return arr;
}

IdlType parseType(Lexer& lx, const std::vector<std::string>& scope, const Declarations& known) {
  std::string t = lx.next();
  IdlType type;
  if (t == "unsigned") {
    const std::string u = lx.next();
    if (u == "short") t = "uint16";
    else if (u == "long") {
      if (lx.peek() == "long") {
        lx.next();
        t = "uint64";
      } else t = "uint32";
    } else throw IdlError(lx.file + ": unsupported type 'unsigned " + u + "'");
  } else if (t == "long" && lx.peek() == "long") {
    lx.next();
    t = "int64";
  }
  if (t == "sequence") {
    lx.expect("<");
    type.kind = IdlType::Kind::Sequence;
    type.element = std::make_shared<IdlType>(parseType(lx, scope, known));
    if (lx.peek() == ",") {
      lx.next();
      type.bound = std::stoul(lx.next());
    }
    lx.expect(">");
    return type;
  }
  bool ok = false;
  type.kind = basicKind(t, &ok);
  if (ok) {
    if (type.kind == IdlType::Kind::String && lx.peek() == "<") {
      lx.next();
      type.bound = std::stoul(lx.next());
      lx.expect(">");
    }
    return type;
  }
  if (t == "wstring") throw IdlError(lx.file + ": wstring is not supported");
  const std::string alias = resolve(t, scope, *known.typedefs);
  if (const auto it = known.typedefs->find(alias); it != known.typedefs->end()) return it->second;
  type.kind = IdlType::Kind::Struct;
  type.struct_name = resolve(t, scope, *known.structs);
  if (!known.structs->count(type.struct_name))
    throw IdlError(lx.file + ": unknown type '" + t + "' (missing #include?)");
  return type;
}

void parseBody(Lexer& lx, std::vector<std::string>& scope, const Declarations& decl) {
  while (lx.pos < lx.tokens.size() && lx.peek() != "}") {
    skipAnnotation(lx);
    const std::string kw = lx.next();
    if (kw == "module") {
      scope.push_back(lx.next());
      lx.expect("{");
      parseBody(lx, scope, decl);
      lx.expect("}");
      lx.expect(";");
      scope.pop_back();
    } else if (kw == "struct") {
      IdlStruct s;
      const std::string name = lx.next();
      for (const auto& m : scope) s.name += m + "::";
      s.name += name;
      if (lx.peek() == ";") {  // forward declaration
        lx.next();
        continue;
      }
      lx.expect("{");
      while (lx.peek() != "}") {
        skipAnnotation(lx);
        IdlType type = parseType(lx, scope, decl);
        for (;;) {
          IdlMember m;
          m.name = lx.next();
          m.type = arrayOf(type, parseDims(lx));
          s.members.push_back(m);
          if (lx.peek() == ",") {
            lx.next();
            continue;
          }
          break;
        }
        lx.expect(";");
      }
      lx.expect("}");
      lx.expect(";");
      (*decl.structs)[s.name] = s;
    } else if (kw == "const") {
      while (lx.next() != ";") {}
    } else if (kw == "typedef") {  // rosidl_adapter's "typedef double double__4[4];"
      const IdlType type = parseType(lx, scope, decl);
      std::string name;
      for (const auto& m : scope) name += m + "::";
      name += lx.next();
      (*decl.typedefs)[name] = arrayOf(type, parseDims(lx));
      lx.expect(";");
    } else if (kw == "enum" || kw == "union") {
      throw IdlError(lx.file + ": '" + kw + "' is not supported by the reflection parser");
    } else {
      throw IdlError(lx.file + ": unexpected '" + kw + "'");
    }
  }
}

std::string readFile(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw IdlError("cannot read IDL file " + path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace

IdlRegistry::IdlRegistry(std::string root) : root_(std::move(root)) {
  std::size_t start = 0;
  for (;;) {
    const auto colon = root_.find(':', start);
    const std::string dir = root_.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    if (!dir.empty()) roots_.push_back(dir);
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  if (roots_.empty()) roots_.push_back(".");
}

std::string IdlRegistry::locate(const std::string& rel) const {
  for (const auto& dir : roots_) {
    const std::string path = dir + "/" + rel;
    if (std::ifstream(path)) return path;
  }
  return roots_.front() + "/" + rel;
}

std::string IdlRegistry::defaultRoot() {
  if (const char* e = std::getenv("IRONFLIGHT_IDL_DIR"); e && *e) return e;
  // An installed (possibly moved) tree ships the .idl files under share/ironflight/idl.
  if (const std::string share = installedDataDir(); !share.empty()) return share + "/idl";
  return IRONFLIGHT_SOURCE_IDL_DIR;
}

void IdlRegistry::loadFile(const std::string& path) {
  if (std::find(loaded_.begin(), loaded_.end(), path) != loaded_.end()) return;
  loaded_.push_back(path);
  std::vector<std::string> includes;
  Lexer lx;
  lx.file = path;
  lx.tokens = tokenize(readFile(path), &includes);
  for (const auto& inc : includes) loadFile(locate(inc));
  std::vector<std::string> scope;
  parseBody(lx, scope, Declarations{&structs_, &typedefs_});
  if (lx.pos != lx.tokens.size()) throw IdlError(path + ": unexpected '" + lx.peek() + "'");
}

const IdlStruct* IdlRegistry::find(const std::string& scoped) const {
  auto it = structs_.find(scoped);
  return it == structs_.end() ? nullptr : &it->second;
}

const IdlStruct& IdlRegistry::structForType(const std::string& type_name) {
  // Candidates: the name as given (explicit dds_ structs), and its ROS form.
  std::string scoped = type_name;
  if (scoped.find('/') != std::string::npos) scoped = ddsTypeName(scoped);
  if (const IdlStruct* s = find(scoped)) return *s;
  const std::string ros = rosTypeName(scoped);  // pkg/msg/Name or pkg/srv/Name_Request
  std::string plain;
  for (char c : ros) plain += c == '/' ? std::string("::") : std::string(1, c);
  if (const IdlStruct* s = find(plain)) return *s;
  // Load the file: pkg/msg/Name.idl, or pkg/srv/Name.idl for Name_Request/_Response.
  std::string file = ros;
  for (const char* sfx : {"_Request", "_Response"}) {
    const std::string s = sfx;
    if (file.size() > s.size() && file.compare(file.size() - s.size(), s.size(), s) == 0)
      file.resize(file.size() - s.size());
  }
  loadFile(locate(file + ".idl"));
  if (const IdlStruct* s = find(plain)) return *s;
  if (const IdlStruct* s = find(scoped)) return *s;
  throw IdlError("type '" + type_name + "' is not defined in " + locate(file + ".idl"));
}

// ---- CDR decoding --------------------------------------------------------------

namespace {

class CdrReader {
 public:
  CdrReader(const std::vector<std::uint8_t>& b) : buf_(b) {
    if (b.size() < 4) throw DecodeError("payload shorter than its 4-byte encapsulation header");
    if (b[0] != 0 || (b[1] != 0 && b[1] != 1))
      throw DecodeError("unsupported encapsulation " + std::to_string(b[0]) + "," + std::to_string(b[1]) +
                        " (expected plain CDR)");
    little_ = b[1] == 1;
    pos_ = 4;
  }
  void align(std::size_t a) {
    const std::size_t off = pos_ - 4;
    pos_ += (a - off % a) % a;
  }
  const std::uint8_t* take(std::size_t n, std::size_t alignment) {
    align(alignment);
    if (pos_ + n > buf_.size() || pos_ + n < pos_)
      throw DecodeError("payload truncated at byte " + std::to_string(pos_) + " (needs " + std::to_string(n) + ")");
    const std::uint8_t* p = buf_.data() + pos_;
    pos_ += n;
    return p;
  }
  template <class T>
  T read() {
    const std::uint8_t* p = take(sizeof(T), sizeof(T));
    std::uint8_t tmp[sizeof(T)];
    std::memcpy(tmp, p, sizeof(T));
    if (!little_) std::reverse(tmp, tmp + sizeof(T));
    T v;
    std::memcpy(&v, tmp, sizeof(T));
    return v;
  }
  std::size_t remaining() const { return buf_.size() - pos_; }

 private:
  const std::vector<std::uint8_t>& buf_;
  std::size_t pos_ = 0;
  bool little_ = true;
};

std::string formatDouble(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

DecodedValue decodeType(IdlRegistry& reg, const IdlType& t, CdrReader& r, int depth);

DecodedValue decodeStruct(IdlRegistry& reg, const IdlStruct& s, CdrReader& r, int depth) {
  if (depth > 32) throw DecodeError("type nesting too deep");
  DecodedValue v;
  v.kind = DecodedValue::Kind::Struct;
  for (const auto& m : s.members) v.fields.emplace_back(m.name, decodeType(reg, m.type, r, depth + 1));
  return v;
}

DecodedValue scalar(std::string text) {
  DecodedValue v;
  v.text = std::move(text);
  return v;
}

DecodedValue decodeType(IdlRegistry& reg, const IdlType& t, CdrReader& r, int depth) {
  using K = IdlType::Kind;
  switch (t.kind) {
    case K::Bool: {
      const auto b = r.read<std::uint8_t>();
      if (b > 1) throw DecodeError("boolean byte " + std::to_string(b) + " is neither 0 nor 1");
      return scalar(b ? "true" : "false");
    }
    case K::Char: return scalar(std::to_string(r.read<std::int8_t>()));
    case K::Octet:
    case K::UInt8: return scalar(std::to_string(r.read<std::uint8_t>()));
    case K::Int8: return scalar(std::to_string(r.read<std::int8_t>()));
    case K::Int16: return scalar(std::to_string(r.read<std::int16_t>()));
    case K::UInt16: return scalar(std::to_string(r.read<std::uint16_t>()));
    case K::Int32: return scalar(std::to_string(r.read<std::int32_t>()));
    case K::UInt32: return scalar(std::to_string(r.read<std::uint32_t>()));
    case K::Int64: return scalar(std::to_string(r.read<std::int64_t>()));
    case K::UInt64: return scalar(std::to_string(r.read<std::uint64_t>()));
    case K::Float: return scalar(formatDouble(r.read<float>()));
    case K::Double: return scalar(formatDouble(r.read<double>()));
    case K::String: {
      const auto len = r.read<std::uint32_t>();
      if (len == 0) throw DecodeError("string length 0 (CDR strings carry their NUL)");
      if (len > r.remaining()) throw DecodeError("string length " + std::to_string(len) + " exceeds the payload");
      if (t.bound && len - 1 > t.bound)
        throw DecodeError("string of " + std::to_string(len - 1) + " chars exceeds its bound " +
                          std::to_string(t.bound));
      const std::uint8_t* p = r.take(len, 1);
      if (p[len - 1] != 0) throw DecodeError("string is not NUL-terminated");
      DecodedValue v;
      v.kind = DecodedValue::Kind::String;
      v.text.assign(reinterpret_cast<const char*>(p), len - 1);
      return v;
    }
    case K::Struct: return decodeStruct(reg, reg.structForType(t.struct_name), r, depth);
    case K::Sequence: {
      const auto n = r.read<std::uint32_t>();
      if (t.bound && n > t.bound)
        throw DecodeError("sequence of " + std::to_string(n) + " exceeds its bound " + std::to_string(t.bound));
      if (n > r.remaining()) throw DecodeError("sequence count " + std::to_string(n) + " exceeds the payload");
      DecodedValue v;
      v.kind = DecodedValue::Kind::List;
      for (std::uint32_t i = 0; i < n; ++i) v.items.push_back(decodeType(reg, *t.element, r, depth + 1));
      return v;
    }
    case K::Array: {
      std::size_t n = 1;
      for (auto d : t.dims) n *= d;
      DecodedValue v;
      v.kind = DecodedValue::Kind::List;
      for (std::size_t i = 0; i < n; ++i) v.items.push_back(decodeType(reg, *t.element, r, depth + 1));
      return v;
    }
  }
  throw DecodeError("unknown type kind");
}

void yaml(const DecodedValue& v, int indent, std::ostringstream& out);

void yamlItem(const std::string& key, const DecodedValue& v, int indent, std::ostringstream& out) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  switch (v.kind) {
    case DecodedValue::Kind::Scalar: out << pad << key << ": " << v.text << "\n"; break;
    case DecodedValue::Kind::String: out << pad << key << ": " << (v.text.empty() ? "''" : v.text) << "\n"; break;
    case DecodedValue::Kind::Struct:
      out << pad << key << ":\n";
      yaml(v, indent + 2, out);
      break;
    case DecodedValue::Kind::List:
      if (v.items.empty()) {
        out << pad << key << ": []\n";
        break;
      }
      out << pad << key << ":\n";
      for (const auto& item : v.items) {
        if (item.kind == DecodedValue::Kind::Struct) {
          std::ostringstream inner;
          yaml(item, indent + 2, inner);
          std::string s = inner.str();
          s.replace(static_cast<std::size_t>(indent), 2, "- ");
          out << s;
        } else {
          out << pad << "- " << (item.kind == DecodedValue::Kind::String && item.text.empty() ? "''" : item.text)
              << "\n";
        }
      }
      break;
  }
}

void yaml(const DecodedValue& v, int indent, std::ostringstream& out) {
  for (const auto& [k, f] : v.fields) yamlItem(k, f, indent, out);
}

// ---- encoding (YAML values -> CDR), the inverse of the decoder above -------------------------------------------

class CdrWriter {
 public:
  CdrWriter() : buf_{0, 1, 0, 0} {}  // CDR_LE encapsulation
  void align(std::size_t a) {
    while ((buf_.size() - 4) % a) buf_.push_back(0);
  }
  template <class T>
  void write(T v) {
    static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the writer emits the host's (little-endian) layout");
    align(sizeof(T));
    std::uint8_t tmp[sizeof(T)];
    std::memcpy(tmp, &v, sizeof(T));
    buf_.insert(buf_.end(), tmp, tmp + sizeof(T));
  }
  void bytes(const std::string& s) { buf_.insert(buf_.end(), s.begin(), s.end()); }
  std::vector<std::uint8_t> take() { return std::move(buf_); }

 private:
  std::vector<std::uint8_t> buf_;
};

std::string fieldPath(const std::string& path) { return path.empty() ? "the message" : "field '" + path + "'"; }

std::string scalarOf(const YAML::Node& v, const std::string& path, const char* what) {
  if (!v.IsScalar()) throw IdlError(fieldPath(path) + ": expected " + what + ", got a " + (v.IsMap() ? "map" : "list"));
  return v.Scalar();
}

template <class T>
T integerOf(const YAML::Node* v, const std::string& path) {
  if (!v) return T{};
  const std::string s = scalarOf(*v, path, "an integer");
  try {
    std::size_t used = 0;
    if constexpr (std::is_signed_v<T>) {
      const long long x = std::stoll(s, &used, 0);
      if (used == s.size() && x >= std::numeric_limits<T>::min() && x <= std::numeric_limits<T>::max())
        return static_cast<T>(x);
    } else if (!s.empty() && s[0] != '-') {  // stoull would wrap a negative value
      const unsigned long long x = std::stoull(s, &used, 0);
      if (used == s.size() && x <= std::numeric_limits<T>::max()) return static_cast<T>(x);
    }
  } catch (const std::exception&) {}
  throw IdlError(fieldPath(path) + ": '" + s + "' is not an integer in [" +
                 std::to_string(static_cast<long long>(std::numeric_limits<T>::min())) + ", " +
                 std::to_string(static_cast<unsigned long long>(std::numeric_limits<T>::max())) + "]");
}

double floatOf(const YAML::Node* v, const std::string& path) {
  if (!v) return 0.0;
  const std::string s = scalarOf(*v, path, "a number");
  try {
    return v->as<double>();
  } catch (const YAML::Exception&) {
    throw IdlError(fieldPath(path) + ": '" + s + "' is not a number");
  }
}

void encodeType(IdlRegistry& reg, const IdlType& t, const YAML::Node* v, const std::string& path, CdrWriter& w,
                int depth);

void encodeStruct(IdlRegistry& reg, const IdlStruct& s, const YAML::Node* v, const std::string& path, CdrWriter& w,
                  int depth) {
  if (depth > 32) throw IdlError("type nesting too deep");
  if (v && !v->IsNull() && !v->IsMap())
    throw IdlError(fieldPath(path) + ": expected a map of the fields of " + rosTypeName(s.name) + ", got '" +
                   (v->IsScalar() ? v->Scalar() : std::string("a list")) + "'");
  if (v && v->IsMap()) {
    for (const auto& kv : *v) {
      const std::string key = kv.first.Scalar();
      bool known = false;
      for (const auto& m : s.members) known = known || m.name == key;
      if (!known) {
        std::string names;
        for (const auto& m : s.members) names += (names.empty() ? "" : ", ") + m.name;
        throw IdlError(fieldPath(path) + ": " + rosTypeName(s.name) + " has no field '" + key + "' (it has: " + names +
                       ")");
      }
    }
  }
  for (const auto& m : s.members) {
    const std::string p = path.empty() ? m.name : path + "." + m.name;
    if (v && v->IsMap() && (*v)[m.name]) {
      const YAML::Node field = (*v)[m.name];
      encodeType(reg, m.type, &field, p, w, depth + 1);
    } else {
      encodeType(reg, m.type, nullptr, p, w, depth + 1);
    }
  }
}

void encodeType(IdlRegistry& reg, const IdlType& t, const YAML::Node* v, const std::string& path, CdrWriter& w,
                int depth) {
  using K = IdlType::Kind;
  if (v && v->IsNull() && t.kind != K::Struct) v = nullptr;  // "field:" or "field: null" keeps the default
  switch (t.kind) {
    case K::Bool: {
      bool b = false;
      if (v) {
        const std::string s = scalarOf(*v, path, "true or false");
        try {
          b = v->as<bool>();
        } catch (const YAML::Exception&) {
          throw IdlError(fieldPath(path) + ": '" + s + "' is not a boolean (true or false)");
        }
      }
      w.write<std::uint8_t>(b ? 1 : 0);
      return;
    }
    case K::Char:
    case K::Int8: w.write(integerOf<std::int8_t>(v, path)); return;
    case K::Octet:
    case K::UInt8: w.write(integerOf<std::uint8_t>(v, path)); return;
    case K::Int16: w.write(integerOf<std::int16_t>(v, path)); return;
    case K::UInt16: w.write(integerOf<std::uint16_t>(v, path)); return;
    case K::Int32: w.write(integerOf<std::int32_t>(v, path)); return;
    case K::UInt32: w.write(integerOf<std::uint32_t>(v, path)); return;
    case K::Int64: w.write(integerOf<std::int64_t>(v, path)); return;
    case K::UInt64: w.write(integerOf<std::uint64_t>(v, path)); return;
    case K::Float: w.write(static_cast<float>(floatOf(v, path))); return;
    case K::Double: w.write(floatOf(v, path)); return;
    case K::String: {
      const std::string s = v ? scalarOf(*v, path, "a string") : "";
      if (t.bound && s.size() > t.bound)
        throw IdlError(fieldPath(path) + ": string of " + std::to_string(s.size()) + " chars exceeds its bound " +
                       std::to_string(t.bound));
      w.write(static_cast<std::uint32_t>(s.size() + 1));
      w.bytes(s);
      w.write<std::uint8_t>(0);
      return;
    }
    case K::Struct: encodeStruct(reg, reg.structForType(t.struct_name), v, path, w, depth); return;
    case K::Sequence:
    case K::Array: {
      std::size_t n = v ? v->size() : 0;
      if (v && !v->IsSequence())
        throw IdlError(fieldPath(path) + ": expected a list, got '" + scalarOf(*v, path, "a list") + "'");
      if (t.kind == K::Sequence) {
        if (t.bound && n > t.bound)
          throw IdlError(fieldPath(path) + ": " + std::to_string(n) + " items exceed its bound " +
                         std::to_string(t.bound));
        w.write(static_cast<std::uint32_t>(n));
      } else {
        std::size_t size = 1;
        for (auto d : t.dims) size *= d;
        if (v && n != size)
          throw IdlError(fieldPath(path) + ": an array of " + std::to_string(size) + " items, got " +
                         std::to_string(n));
        n = size;
      }
      for (std::size_t i = 0; i < n; ++i) {
        const std::string p = path + "[" + std::to_string(i) + "]";
        if (v) {
          const YAML::Node item = (*v)[i];
          encodeType(reg, *t.element, &item, p, w, depth + 1);
        } else {
          encodeType(reg, *t.element, nullptr, p, w, depth + 1);
        }
      }
      return;
    }
  }
  throw IdlError("unknown type kind");
}

}  // namespace

std::vector<std::uint8_t> IdlRegistry::encode(const std::string& type_name, const YAML::Node& values) {
  const IdlStruct& s = structForType(type_name);
  CdrWriter w;
  encodeStruct(*this, s, &values, "", w, 0);
  return w.take();
}

DecodedValue IdlRegistry::decode(const std::string& type_name, const std::vector<std::uint8_t>& payload) {
  const IdlStruct& s = structForType(type_name);
  CdrReader r(payload);
  return decodeStruct(*this, s, r, 0);
}

std::string toYaml(const DecodedValue& v) {
  std::ostringstream out;
  yaml(v, 0, out);
  return out.str();
}

}  // namespace ironflight::framework
