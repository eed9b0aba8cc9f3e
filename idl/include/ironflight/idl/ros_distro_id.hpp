// Which ROS 2 distro's wire layout a participant speaks: the one definition of
// the distro, its names and the configure-time default. Light on purpose (no
// generated types), so the framework's public headers can name it;
// ros_distro.hpp adds the discovery types of each distro.
#pragma once

#include <ironflight/idl/ros_distro_config.hpp>

#include <stdexcept>
#include <string>
#include <string_view>

namespace ironflight::idl {

enum class RosDistro { Humble, Jazzy };

// "humble" or "jazzy" ("iron" is accepted as jazzy: same 16-byte layout);
// throws std::invalid_argument naming the bad value.
inline RosDistro parseRosDistro(std::string_view name) {
  if (name == "humble") return RosDistro::Humble;
  if (name == "jazzy" || name == "iron") return RosDistro::Jazzy;
  throw std::invalid_argument("unknown ROS 2 distro '" + std::string(name) + "' (expected humble, iron or jazzy)");
}

// The distro's lower-case name, as parseRosDistro reads it.
inline const char* toString(RosDistro distro) { return distro == RosDistro::Humble ? "humble" : "jazzy"; }

// The default chosen with -DIRONFLIGHT_ROS_DISTRO at configure time.
inline RosDistro configuredRosDistro() { return parseRosDistro(kConfiguredRosDistro); }

}  // namespace ironflight::idl
