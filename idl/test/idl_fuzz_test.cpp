// Bad input: for every generated type, truncated, bit-flipped, length-corrupted and
// random payloads must make deserialize() return false (or decode to some valid
// message) without throwing or crashing. Fixed seeds; 2000 mutated payloads per type
// plus every strict truncation of a valid payload.
#include "idl_test_types.hpp"

#include <gtest/gtest.h>

#include <random>

namespace ironflight::idl::test {
namespace {

constexpr int kMutationsPerType = 2000;

std::uint32_t fnv1a(const std::string& text) {
  std::uint32_t hash = 2166136261u;
  for (const char c : text) {
    hash ^= static_cast<std::uint8_t>(c);
    hash *= 16777619u;
  }
  return hash;
}

// Returns 1 if decoded, 0 if rejected, -1 if an exception escaped.
template <class PubSub, class Message>
int tryDecode(const Bytes& bytes, Message& out) {
  try {
    return deserialize<PubSub>(bytes, out) ? 1 : 0;
  } catch (...) {
    return -1;
  }
}

Bytes mutate(const Bytes& valid, std::mt19937& rng) {
  std::uniform_int_distribution<int> kind_dist(0, 4);
  Bytes bytes = valid;
  auto index = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  switch (kind_dist(rng)) {
    case 0: {  // bit flips anywhere, header included
      const int flips = 1 + static_cast<int>(index(8));
      for (int i = 0; i < flips; ++i) bytes[index(bytes.size())] ^= std::uint8_t(1u << index(8));
      break;
    }
    case 1: {  // a uint32 (length / count field candidate) replaced by a hostile value
      static const std::uint32_t hostile[] = {0u, 1u, 2u, 0x7fffffffu, 0xffffffffu, 0x80000000u, 0x10000u, 0xfffffffeu};
      if (bytes.size() >= 8) {
        const std::size_t offset = 4 + 4 * index((bytes.size() - 4) / 4);
        std::uint32_t value = hostile[index(std::size(hostile))];
        if (index(4) == 0) value = static_cast<std::uint32_t>(rng());
        for (std::size_t b = 0; b < 4 && offset + b < bytes.size(); ++b) {
          bytes[offset + b] = static_cast<std::uint8_t>(value >> (8 * b));
        }
      }
      break;
    }
    case 2: {  // truncated and then bit-flipped
      bytes.resize(index(bytes.size()) + 1);
      bytes[index(bytes.size())] ^= std::uint8_t(1u << index(8));
      break;
    }
    case 3: {  // valid header, random body of random length
      bytes.resize(4 + index(2 * valid.size() + 16));
      for (std::size_t i = 4; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>(rng());
      break;
    }
    default: {  // pure noise, including the encapsulation header
      bytes.resize(index(2 * valid.size() + 16));
      for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
      break;
    }
  }
  return bytes;
}

template <class Entry>
class IdlFuzz : public ::testing::Test {};
using AllTypes = DropFirst<AllTypeEntries>::As<::testing::Types>;
TYPED_TEST_SUITE(IdlFuzz, AllTypes);

TYPED_TEST(IdlFuzz, EveryStrictTruncationIsRejected) {
  using Message = typename TypeParam::Message;
  using PubSub = typename TypeParam::PubSub;
  Message original;
  ValueGenerator values;
  fill(original, values);
  const Bytes valid = serialize<PubSub>(original);
  for (std::size_t length = 0; length < valid.size(); ++length) {
    Message decoded;
    const Bytes truncated(valid.begin(), valid.begin() + static_cast<long>(length));
    ASSERT_EQ(tryDecode<PubSub>(truncated, decoded), 0)
        << TypeParam::rosName() << " truncated to " << length << " of " << valid.size();
  }
}

TYPED_TEST(IdlFuzz, MutatedPayloadsNeverThrow) {
  using Message = typename TypeParam::Message;
  using PubSub = typename TypeParam::PubSub;
  Message original;
  ValueGenerator values;
  fill(original, values);
  const Bytes valid = serialize<PubSub>(original);
  std::mt19937 rng(20261212u ^ fnv1a(TypeParam::rosName()));

  int accepted = 0;
  int rejected = 0;
  for (int i = 0; i < kMutationsPerType; ++i) {
    const Bytes bytes = mutate(valid, rng);
    Message decoded;
    const int result = tryDecode<PubSub>(bytes, decoded);
    ASSERT_NE(result, -1) << TypeParam::rosName() << ": exception escaped on mutation " << i;
    if (result == 1) {
      ++accepted;
      // Whatever was accepted must be a usable message: it serializes again.
      Bytes again;
      ASSERT_NO_THROW(again = serialize<PubSub>(decoded)) << TypeParam::rosName();
      EXPECT_FALSE(again.empty());
    } else {
      ++rejected;
    }
  }
  EXPECT_EQ(accepted + rejected, kMutationsPerType);
  EXPECT_GT(rejected, 0) << TypeParam::rosName() << ": no mutation was rejected";
}

}  // namespace
}  // namespace ironflight::idl::test
