// Node logging as rclcpp's: severities with rcutils' values, a threshold per
// logger, console lines in rcutils' default format
//   [INFO] [1700000000.123456789] [robot.flight_controller]: message
// (the time on the node's clock: simulated under use_sim_time or lockstep),
// and every line at or above the threshold handed to a sink (Node publishes it
// as rcl_interfaces/msg/Log on /rosout).
//
//   node.logger().info() << "armed at " << t;               // no file/line
//   IRONFLIGHT_WARN(node) << "stale input on " << topic;     // with file, function, line
//
// Thresholds: Logger::setLevel, NodeOptions::log_level, or setLogLevels() with
// ROS's --log-level syntax ("debug", "robot.flight_controller:=debug"), which the
// environment variable IRONFLIGHT_LOG_LEVEL also takes (comma-separated).
// Console lines go to stderr, as rcutils' do; RCUTILS_LOGGING_USE_STDOUT=1 sends them to stdout.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <ios>
#include <mutex>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>

#include "ironflight/framework/clock.hpp"

namespace ironflight::framework {

// rcutils' severities (RCUTILS_LOG_SEVERITY_*), rcl_interfaces/msg/Log's level constants.
enum class LogLevel : std::uint8_t { Debug = 10, Info = 20, Warn = 30, Error = 40, Fatal = 50 };

// "DEBUG", "INFO", "WARN", "ERROR", "FATAL".
const char* logLevelName(LogLevel level);
// "debug" ... "fatal" in any case, or the number (10 ... 50); nullopt for anything else.
std::optional<LogLevel> parseLogLevel(const std::string& text);
// Applies one --log-level argument: "LEVEL" (the default threshold) or "LOGGER:=LEVEL" (one logger's, also for a
// logger created later); several may be joined by commas. Throws std::invalid_argument naming a bad entry.
void setLogLevels(const std::string& spec);
// The threshold a new logger of that name gets: its setLogLevels entry, else the default (IRONFLIGHT_LOG_LEVEL's,
// read once, else INFO).
LogLevel configuredLogLevel(const std::string& logger_name);
// The logger name rclcpp gives a node: its fully qualified name without the leading '/', '/' replaced by '.'
// ("/robot" + "fc" -> "robot.fc", "/" + "talker" -> "talker").
std::string nodeLoggerName(const std::string& name_space, const std::string& name);

// One line as the sink receives it.
struct LogRecord {
  LogLevel level = LogLevel::Info;
  std::int64_t stamp_ns = 0;  // the logger's clock
  std::string name;           // the logger's
  std::string msg;
  std::string file;
  std::string function;
  std::uint32_t line = 0;
};

class Logger;

// One line being written: collects what is streamed into it and emits it when destroyed. Below the logger's
// threshold nothing is formatted.
class LogStream {
 public:
  LogStream(const Logger& logger, LogLevel level, const char* file, const char* function, int line);
  ~LogStream();
  LogStream(const LogStream&) = delete;
  LogStream& operator=(const LogStream&) = delete;

  template <class T>
  LogStream& operator<<(const T& value) {
    if (enabled_) stream_ << value;
    return *this;
  }
  // Manipulators (std::fixed, std::setprecision via the template, std::endl: a line ends anyway).
  LogStream& operator<<(std::ostream& (*manipulator)(std::ostream&));
  LogStream& operator<<(std::ios_base& (*manipulator)(std::ios_base&));

 private:
  const Logger& logger_;
  LogLevel level_;
  bool enabled_;
  const char* file_;
  const char* function_;
  int line_;
  std::ostringstream stream_;
};

class Logger {
 public:
  using Sink = std::function<void(const LogRecord&)>;
  // A logger named `name` whose lines carry `clock`'s time; its threshold is `level`, else configuredLogLevel(name).
  explicit Logger(std::string name, Clock clock = {}, std::optional<LogLevel> level = std::nullopt);

  const std::string& name() const { return name_; }
  // The threshold: lines below it are dropped (console and sink).
  LogLevel level() const { return static_cast<LogLevel>(level_.load()); }
  void setLevel(LogLevel level) { level_ = static_cast<std::uint8_t>(level); }
  bool isEnabledFor(LogLevel level) const { return level_.load() <= static_cast<std::uint8_t>(level); }

  // A line at that severity, without file and line (the IRONFLIGHT_* macros add them).
  LogStream debug() const { return LogStream(*this, LogLevel::Debug, "", "", 0); }
  LogStream info() const { return LogStream(*this, LogLevel::Info, "", "", 0); }
  LogStream warn() const { return LogStream(*this, LogLevel::Warn, "", "", 0); }
  LogStream error() const { return LogStream(*this, LogLevel::Error, "", "", 0); }
  LogStream fatal() const { return LogStream(*this, LogLevel::Fatal, "", "", 0); }
  LogStream stream(LogLevel level, const char* file, const char* function, int line) const {
    return LogStream(*this, level, file, function, line);
  }
  // Emits one line (if enabled): the console, then the sink. Thread-safe.
  void log(LogLevel level, const std::string& msg, const char* file = "", const char* function = "",
           int line = 0) const;
  // Where lines go besides the console (Node: /rosout); an empty sink: the console only.
  void setSink(Sink sink);

 private:
  std::string name_;
  Clock clock_;
  std::atomic<std::uint8_t> level_;
  mutable std::mutex sink_mutex_;
  Sink sink_;
};

}  // namespace ironflight::framework

// Stream-style logging with the caller's file, function and line, as RCLCPP_<LEVEL>_STREAM: `node` is a Node (or
// anything with logger()): IRONFLIGHT_INFO(*this) << "text " << value;
#define IRONFLIGHT_LOG(node, level) (node).logger().stream((level), __FILE__, __func__, __LINE__)
#define IRONFLIGHT_DEBUG(node) IRONFLIGHT_LOG(node, ::ironflight::framework::LogLevel::Debug)
#define IRONFLIGHT_INFO(node) IRONFLIGHT_LOG(node, ::ironflight::framework::LogLevel::Info)
#define IRONFLIGHT_WARN(node) IRONFLIGHT_LOG(node, ::ironflight::framework::LogLevel::Warn)
#define IRONFLIGHT_ERROR(node) IRONFLIGHT_LOG(node, ::ironflight::framework::LogLevel::Error)
#define IRONFLIGHT_FATAL(node) IRONFLIGHT_LOG(node, ::ironflight::framework::LogLevel::Fatal)
