#include <algorithm>
#include <thread>

#include "cli.hpp"

namespace ironflight::cli {

Args::Args(std::vector<std::string> argv, const std::vector<std::string>& value_flags,
           const std::vector<std::string>& bool_flags) {
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.size() > 1 && a[0] == '-' && a != "-") {
      std::string key = a;
      std::string inline_value;
      const auto eq = a.find('=');
      if (eq != std::string::npos) {
        key = a.substr(0, eq);
        inline_value = a.substr(eq + 1);
      }
      if (std::find(value_flags.begin(), value_flags.end(), key) != value_flags.end()) {
        if (eq != std::string::npos) {
          values_[key] = inline_value;
        } else {
          if (i + 1 >= argv.size()) throw UsageError("option " + key + " needs a value");
          values_[key] = argv[++i];
        }
      } else if (std::find(bool_flags.begin(), bool_flags.end(), key) != bool_flags.end()) {
        flags_[key] = true;
      } else {
        throw UsageError("unknown option " + key);
      }
    } else {
      positional_.push_back(a);
    }
  }
}

std::string Args::value(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

double Args::number(const std::string& name, double fallback) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  try {
    std::size_t used = 0;
    const double v = std::stod(it->second, &used);
    if (used != it->second.size()) throw std::invalid_argument("");
    return v;
  } catch (const std::exception&) {
    throw UsageError("option " + name + " expects a number, got '" + it->second + "'");
  }
}

void waitForGraph(framework::Context& ctx, std::chrono::milliseconds limit) {
  // Discovery by unicast probes answers within a few hundred ms on loopback;
  // stop once nodes and topics have not changed for 500 ms, after at least
  // 1.2 s (a graph seen as empty too early would be a wrong answer).
  const auto start = std::chrono::steady_clock::now();
  auto last_change = start;
  std::size_t nodes = 0, topics = 0;
  while (std::chrono::steady_clock::now() - start < limit) {
    const std::size_t n = ctx.nodes().size(), t = ctx.topics().size();
    if (n != nodes || t != topics) {
      nodes = n;
      topics = t;
      last_change = std::chrono::steady_clock::now();
    }
    if (std::chrono::steady_clock::now() - last_change > std::chrono::milliseconds(500) &&
        std::chrono::steady_clock::now() - start > std::chrono::milliseconds(1200))
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace ironflight::cli
