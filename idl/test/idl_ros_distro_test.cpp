// The two ros_discovery_info layouts (Humble 24-byte Gid, Jazzy 16-byte Gid): same
// DDS type names, different wire sizes, and a payload of one is not accepted as the other.
#include "idl_test_types.hpp"

#include <gtest/gtest.h>

namespace ironflight::idl::test {
namespace {

using Humble = DiscoveryTypes<RosDistro::Humble>;
using Jazzy = DiscoveryTypes<RosDistro::Jazzy>;

const std::array<std::uint8_t, 16> kGuid = {0x01, 0x0f, 0x20, 0x30, 0x40, 0x50,
                                            0x60, 0x70, 0x80, 0x90, 0xa0, 0xb0,  // 12-byte prefix
                                            0x00, 0x00, 0x01, 0xc1};             // entity id

TEST(IdlRosDistro, ParseAndSizes) {
  EXPECT_EQ(parseRosDistro("humble"), RosDistro::Humble);
  EXPECT_EQ(parseRosDistro("jazzy"), RosDistro::Jazzy);
  EXPECT_EQ(parseRosDistro("iron"), RosDistro::Jazzy);
  EXPECT_THROW(parseRosDistro("foxy"), std::invalid_argument);
  EXPECT_EQ(gidSize(RosDistro::Humble), 24u);
  EXPECT_EQ(gidSize(RosDistro::Jazzy), 16u);
  EXPECT_STREQ(toString(configuredRosDistro()), kConfiguredRosDistro);
}

TEST(IdlRosDistro, SameDdsTypeNames) {
  EXPECT_STREQ(Humble::GidPubSubType().getName(), Jazzy::GidPubSubType().getName());
  EXPECT_STREQ(Humble::NodeEntitiesInfoPubSubType().getName(), Jazzy::NodeEntitiesInfoPubSubType().getName());
  EXPECT_STREQ(Humble::ParticipantEntitiesInfoPubSubType().getName(),
               Jazzy::ParticipantEntitiesInfoPubSubType().getName());
  EXPECT_STREQ(Humble::ParticipantEntitiesInfoPubSubType().getName(),
               "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_");
}

TEST(IdlRosDistro, MakeGidPadsTheGuidWithZeros) {
  const auto humble = makeGid<Humble::Gid>(kGuid);
  const auto jazzy = makeGid<Jazzy::Gid>(kGuid);
  for (std::size_t i = 0; i < 16; ++i) {
    EXPECT_EQ(static_cast<std::uint8_t>(humble.data()[i]), kGuid[i]);
    EXPECT_EQ(static_cast<std::uint8_t>(jazzy.data()[i]), kGuid[i]);
  }
  for (std::size_t i = 16; i < 24; ++i) EXPECT_EQ(humble.data()[i], 0);
}

template <class Types>
Bytes participantWithOneNode() {
  typename Types::ParticipantEntitiesInfo info;
  info.gid(makeGid<typename Types::Gid>(kGuid));
  typename Types::NodeEntitiesInfo node;
  node.node_namespace("/");
  node.node_name("ctl");
  node.writer_gid_seq().push_back(makeGid<typename Types::Gid>(kGuid));
  info.node_entities_info_seq().push_back(node);
  return serialize<typename Types::ParticipantEntitiesInfoPubSubType>(info);
}

TEST(IdlRosDistro, WireSizesDifferByTheGidSize) {
  // 4 encapsulation + gid + node count(4) + [ns "/": 4+2, pad 2] + [name "ctl": 4+4]
  // + readers count(4) + writers count(4) + one gid.
  const std::size_t fixed = 4 + 4 + 8 + 8 + 4 + 4;
  EXPECT_EQ(participantWithOneNode<Humble>().size(), fixed + 2 * 24);
  EXPECT_EQ(participantWithOneNode<Jazzy>().size(), fixed + 2 * 16);
}

TEST(IdlRosDistro, OtherDistroPayloadIsNotMistakenForValid) {
  // A 16-byte-Gid participant with no nodes is 4 + 16 + 4 bytes; read as Humble it
  // is too short for the 24-byte Gid plus the count.
  Jazzy::ParticipantEntitiesInfo jazzy_info;
  jazzy_info.gid(makeGid<Jazzy::Gid>(kGuid));
  const Bytes jazzy_bytes = serialize<Jazzy::ParticipantEntitiesInfoPubSubType>(jazzy_info);
  ASSERT_EQ(jazzy_bytes.size(), 24u);
  Humble::ParticipantEntitiesInfo as_humble;
  EXPECT_FALSE(deserialize<Humble::ParticipantEntitiesInfoPubSubType>(jazzy_bytes, as_humble));

  // The other way round is worse: a Humble payload read with the 16-byte layout takes
  // the node count from the Gid's zero padding, "succeeds" and shows no nodes. Nothing
  // on the wire tells the layouts apart, which is why the distro must be chosen to
  // match the peers (docs/messages.md).
  Jazzy::ParticipantEntitiesInfo as_jazzy;
  ASSERT_TRUE(deserialize<Jazzy::ParticipantEntitiesInfoPubSubType>(participantWithOneNode<Humble>(), as_jazzy));
  EXPECT_TRUE(as_jazzy.node_entities_info_seq().empty());
}

}  // namespace
}  // namespace ironflight::idl::test
