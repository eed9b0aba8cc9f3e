// Discovery message types (ros_discovery_info) per ROS 2 distro.
//
// The DDS type names are the same in every distro
// (rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_ etc.), but the Gid inside is
// 24 bytes in Humble and 16 bytes in Iron/Jazzy, and the two do not interoperate.
// ironflight_idl contains both layouts, generated from two .idl trees:
//   humble: rmw_dds_common::msg::{Gid, NodeEntitiesInfo, ParticipantEntitiesInfo}
//           <rmw_dds_common/msg/*.h>
//   jazzy:  rmw_dds_common::msg::dds_::{Gid_, NodeEntitiesInfo_, ParticipantEntitiesInfo_}
//           <rmw_dds_common_jazzy/msg/*.h>
// Pick one at compile time with DiscoveryTypes<RosDistro::...>, at run time with
// parseRosDistro(), or take the configure-time default
// (cmake -DIRONFLIGHT_ROS_DISTRO=humble|jazzy) from configuredRosDistro()
// (ros_distro_id.hpp).
#pragma once

#include <ironflight/idl/ros_distro_id.hpp>

#include <rmw_dds_common/msg/Gid.h>
#include <rmw_dds_common/msg/GidPubSubTypes.h>
#include <rmw_dds_common/msg/NodeEntitiesInfo.h>
#include <rmw_dds_common/msg/NodeEntitiesInfoPubSubTypes.h>
#include <rmw_dds_common/msg/ParticipantEntitiesInfo.h>
#include <rmw_dds_common/msg/ParticipantEntitiesInfoPubSubTypes.h>
#include <rmw_dds_common_jazzy/msg/Gid.h>
#include <rmw_dds_common_jazzy/msg/GidPubSubTypes.h>
#include <rmw_dds_common_jazzy/msg/NodeEntitiesInfo.h>
#include <rmw_dds_common_jazzy/msg/NodeEntitiesInfoPubSubTypes.h>
#include <rmw_dds_common_jazzy/msg/ParticipantEntitiesInfo.h>
#include <rmw_dds_common_jazzy/msg/ParticipantEntitiesInfoPubSubTypes.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

namespace ironflight::idl {

template <RosDistro distro>
struct DiscoveryTypes;

template <>
struct DiscoveryTypes<RosDistro::Humble> {
  using Gid = rmw_dds_common::msg::Gid;
  using GidPubSubType = rmw_dds_common::msg::GidPubSubType;
  using NodeEntitiesInfo = rmw_dds_common::msg::NodeEntitiesInfo;
  using NodeEntitiesInfoPubSubType = rmw_dds_common::msg::NodeEntitiesInfoPubSubType;
  using ParticipantEntitiesInfo = rmw_dds_common::msg::ParticipantEntitiesInfo;
  using ParticipantEntitiesInfoPubSubType = rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType;
  static constexpr std::size_t kGidSize = 24;
};

template <>
struct DiscoveryTypes<RosDistro::Jazzy> {
  using Gid = rmw_dds_common::msg::dds_::Gid_;
  using GidPubSubType = rmw_dds_common::msg::dds_::Gid_PubSubType;
  using NodeEntitiesInfo = rmw_dds_common::msg::dds_::NodeEntitiesInfo_;
  using NodeEntitiesInfoPubSubType = rmw_dds_common::msg::dds_::NodeEntitiesInfo_PubSubType;
  using ParticipantEntitiesInfo = rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_;
  using ParticipantEntitiesInfoPubSubType = rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_PubSubType;
  static constexpr std::size_t kGidSize = 16;
};

// The generated arrays must have the sizes the distros use on the wire.
static_assert(
    std::tuple_size<
        std::remove_reference_t<decltype(std::declval<DiscoveryTypes<RosDistro::Humble>::Gid&>().data())>>::value ==
    DiscoveryTypes<RosDistro::Humble>::kGidSize);
static_assert(
    std::tuple_size<
        std::remove_reference_t<decltype(std::declval<DiscoveryTypes<RosDistro::Jazzy>::Gid&>().data())>>::value ==
    DiscoveryTypes<RosDistro::Jazzy>::kGidSize);

// Bytes of a Gid on the wire: 24 (humble) or 16 (jazzy).
constexpr std::size_t gidSize(RosDistro distro) {
  return distro == RosDistro::Humble ? DiscoveryTypes<RosDistro::Humble>::kGidSize
                                     : DiscoveryTypes<RosDistro::Jazzy>::kGidSize;
}

// A Gid is the 16-byte DDS GUID (12-byte prefix, 4-byte entity id) zero-padded to
// the Gid size of the distro.
template <class Gid>
Gid makeGid(const std::array<std::uint8_t, 16>& guid) {
  Gid gid;
  auto& data = gid.data();
  std::fill(data.begin(), data.end(), char{0});
  std::copy(guid.begin(), guid.end(), data.begin());
  return gid;
}

}  // namespace ironflight::idl
