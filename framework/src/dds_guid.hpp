// GUID <-> Gid conversions shared by the framework's sources (not public:
// the public headers stay free of Fast DDS types).
#pragma once

#include <fastdds/rtps/common/Guid.h>

#include <cstring>

#include "ironflight/framework/context.hpp"

namespace ironflight::framework::detail {

inline Gid gidOf(const eprosima::fastrtps::rtps::GUID_t& guid) {
  Gid g{};
  std::memcpy(g.data(), guid.guidPrefix.value, 12);
  std::memcpy(g.data() + 12, guid.entityId.value, 4);
  return g;
}

inline eprosima::fastrtps::rtps::GUID_t guidOf(const Gid& g) {
  eprosima::fastrtps::rtps::GUID_t guid;
  std::memcpy(guid.guidPrefix.value, g.data(), 12);
  std::memcpy(guid.entityId.value, g.data() + 12, 4);
  return guid;
}

}  // namespace ironflight::framework::detail
