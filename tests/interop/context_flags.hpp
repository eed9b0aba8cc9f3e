// Command-line flags of the interop programs that choose the DDS context:
//   --domain N          ROS domain id (default: ROS_DOMAIN_ID, else 0)
//   --interface A       IPv4 address to open besides loopback (repeatable)
//   --peer A            unicast discovery peer besides 127.0.0.1 (repeatable)
//   --no-shm            no shared-memory transport (traffic must cross the network)
// Other flags are left in `rest` for the program; a bad value throws
// std::invalid_argument naming the flag.
#pragma once

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "ironflight/framework/context.hpp"

namespace ironflight::interop {

inline framework::ContextOptions parseContextFlags(int argc, char** argv, const std::string& participant_name,
                                                   std::vector<std::string>* rest) {
  framework::ContextOptions o = framework::ContextOptions::fromEnvironment();
  o.participant_name = participant_name;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "--domain") {
      const std::string v = value();
      char* end = nullptr;
      const long d = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || d < 0 || d > 232)
        throw std::invalid_argument("--domain '" + v + "' is not a domain id (0-232)");
      o.domain_id = static_cast<int>(d);
    } else if (a == "--interface") {
      o.interfaces.push_back(value());
    } else if (a == "--peer") {
      o.peers.push_back(value());
    } else if (a == "--no-shm") {
      o.shared_memory = false;
    } else {
      rest->push_back(a);
    }
  }
  return o;
}

}  // namespace ironflight::interop
