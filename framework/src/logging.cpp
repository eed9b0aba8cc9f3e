#include "ironflight/framework/logging.hpp"

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <stdexcept>

namespace ironflight::framework {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// The thresholds setLogLevels() gave: the default and per logger name.
struct LevelTable {
  std::mutex mutex;
  std::optional<LogLevel> default_level;
  std::map<std::string, LogLevel> by_name;
  bool environment_read = false;
};

LevelTable& levelTable() {
  static LevelTable t;
  return t;
}

void applyLevels(LevelTable& t, const std::string& spec) {
  std::size_t start = 0;
  while (start <= spec.size()) {
    const std::size_t comma = spec.find(',', start);
    const std::string entry = trim(spec.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    start = comma == std::string::npos ? spec.size() + 1 : comma + 1;
    if (entry.empty()) continue;
    const std::size_t sep = entry.find(":=");
    const std::string level_text = sep == std::string::npos ? entry : trim(entry.substr(sep + 2));
    const auto level = parseLogLevel(level_text);
    if (!level)
      throw std::invalid_argument("log level '" + entry +
                                  "': expected LEVEL or LOGGER:=LEVEL, LEVEL one of debug, info, warn, error, fatal");
    if (sep == std::string::npos) {
      t.default_level = *level;
    } else {
      const std::string name = trim(entry.substr(0, sep));
      if (name.empty()) throw std::invalid_argument("log level '" + entry + "': no logger name before ':='");
      t.by_name[name] = *level;
    }
  }
}

// IRONFLIGHT_LOG_LEVEL, once, before the first lookup; a bad value is reported and ignored.
void readEnvironment(LevelTable& t) {
  if (t.environment_read) return;
  t.environment_read = true;
  const char* env = std::getenv("IRONFLIGHT_LOG_LEVEL");
  if (!env || !*env) return;
  try {
    LevelTable parsed;
    applyLevels(parsed, env);
    if (parsed.default_level && !t.default_level) t.default_level = parsed.default_level;
    for (const auto& [name, level] : parsed.by_name) t.by_name.emplace(name, level);
  } catch (const std::invalid_argument& e) {
    std::cerr << "IRONFLIGHT_LOG_LEVEL ignored: " << e.what() << std::endl;
  }
}

bool useStdout() {
  static const bool on = [] {
    const char* env = std::getenv("RCUTILS_LOGGING_USE_STDOUT");
    return env && std::string(env) == "1";
  }();
  return on;
}

std::mutex& consoleMutex() {
  static std::mutex m;
  return m;
}

}  // namespace

const char* logLevelName(LogLevel level) {
  switch (level) {
    case LogLevel::Debug: return "DEBUG";
    case LogLevel::Info: return "INFO";
    case LogLevel::Warn: return "WARN";
    case LogLevel::Error: return "ERROR";
    case LogLevel::Fatal: return "FATAL";
  }
  return "UNKNOWN";
}

std::optional<LogLevel> parseLogLevel(const std::string& text) {
  const std::string t = lower(trim(text));
  if (t == "debug" || t == "10") return LogLevel::Debug;
  if (t == "info" || t == "20") return LogLevel::Info;
  if (t == "warn" || t == "warning" || t == "30") return LogLevel::Warn;
  if (t == "error" || t == "40") return LogLevel::Error;
  if (t == "fatal" || t == "50") return LogLevel::Fatal;
  return std::nullopt;
}

void setLogLevels(const std::string& spec) {
  LevelTable& t = levelTable();
  std::lock_guard<std::mutex> lock(t.mutex);
  readEnvironment(t);  // what is set here wins over the environment
  LevelTable parsed;
  applyLevels(parsed, spec);  // all or nothing
  if (parsed.default_level) t.default_level = parsed.default_level;
  for (const auto& [name, level] : parsed.by_name) t.by_name[name] = level;
}

LogLevel configuredLogLevel(const std::string& logger_name) {
  LevelTable& t = levelTable();
  std::lock_guard<std::mutex> lock(t.mutex);
  readEnvironment(t);
  auto it = t.by_name.find(logger_name);
  if (it != t.by_name.end()) return it->second;
  return t.default_level.value_or(LogLevel::Info);
}

std::string nodeLoggerName(const std::string& name_space, const std::string& name) {
  std::string out;
  for (char c : name_space) out += c == '/' ? '.' : c;
  while (!out.empty() && out.front() == '.') out.erase(out.begin());
  while (!out.empty() && out.back() == '.') out.pop_back();
  return out.empty() ? name : out + "." + name;
}

LogStream::LogStream(const Logger& logger, LogLevel level, const char* file, const char* function, int line)
    : logger_(logger),
      level_(level),
      enabled_(logger.isEnabledFor(level)),
      file_(file),
      function_(function),
      line_(line) {}

LogStream::~LogStream() {
  if (!enabled_) return;
  std::string msg = stream_.str();
  while (!msg.empty() && msg.back() == '\n') msg.pop_back();
  try {
    logger_.log(level_, msg, file_, function_, line_);
  } catch (...) {
    // A destructor must not throw; a line that cannot be written is lost.
  }
}

LogStream& LogStream::operator<<(std::ostream& (*manipulator)(std::ostream&)) {
  if (enabled_) manipulator(stream_);
  return *this;
}

LogStream& LogStream::operator<<(std::ios_base& (*manipulator)(std::ios_base&)) {
  if (enabled_) manipulator(stream_);
  return *this;
}

Logger::Logger(std::string name, Clock clock, std::optional<LogLevel> level)
    : name_(std::move(name)),
      clock_(std::move(clock)),
      level_(static_cast<std::uint8_t>(level ? *level : configuredLogLevel(name_))) {}

void Logger::setSink(Sink sink) {
  std::lock_guard<std::mutex> lock(sink_mutex_);
  sink_ = std::move(sink);
}

void Logger::log(LogLevel level, const std::string& msg, const char* file, const char* function, int line) const {
  if (!isEnabledFor(level)) return;
  LogRecord r;
  r.level = level;
  r.stamp_ns = clock_.nowNs();
  r.name = name_;
  r.msg = msg;
  r.file = file ? file : "";
  r.function = function ? function : "";
  r.line = line > 0 ? static_cast<std::uint32_t>(line) : 0u;
  {
    // rcutils' default format: [{severity}] [{time}] [{name}]: {message}, the time as seconds.nanoseconds.
    char stamp[48];
    const std::int64_t sec = r.stamp_ns / 1000000000LL;
    const std::int64_t nsec = r.stamp_ns % 1000000000LL;
    std::snprintf(stamp, sizeof stamp, "%lld.%09lld", static_cast<long long>(sec), static_cast<long long>(nsec));
    std::lock_guard<std::mutex> lock(consoleMutex());
    std::ostream& out = useStdout() ? std::cout : std::cerr;
    out << '[' << logLevelName(level) << "] [" << stamp << "] [" << name_ << "]: " << msg << std::endl;
  }
  Sink sink;
  {
    std::lock_guard<std::mutex> lock(sink_mutex_);
    sink = sink_;
  }
  if (sink) sink(r);
}

}  // namespace ironflight::framework
