// StampedHistory: the thrust estimator's input cache (insertion, the two
// queries, what each removes, the capacity).
#include <gtest/gtest.h>

#include <cstdint>

#include "ironflight/estimation/stamped_history.hpp"

using ironflight::estimation::StampedHistory;

namespace {
constexpr std::int64_t kMs = 1000000;  // [ns]
}  // namespace

TEST(StampedHistory, EmptyHistoryAnswersNothing) {
  StampedHistory<int> h;
  EXPECT_EQ(h.size(), 0u);
  EXPECT_FALSE(h.atOrBefore(100 * kMs, 1000 * kMs));
  EXPECT_FALSE(h.latestBefore(100 * kMs));
}

TEST(StampedHistory, AtOrBeforeTakesTheNewestAtOrBeforeTheStamp) {
  StampedHistory<int> h;
  h.add(10 * kMs, 1);
  h.add(20 * kMs, 2);
  h.add(30 * kMs, 3);
  EXPECT_EQ(*h.atOrBefore(20 * kMs, 100 * kMs), 2);  // exactly at a stamp
  EXPECT_EQ(*h.atOrBefore(25 * kMs, 100 * kMs), 2);  // between two
  EXPECT_EQ(*h.atOrBefore(90 * kMs, 100 * kMs), 3);  // after the newest
  EXPECT_FALSE(h.atOrBefore(5 * kMs, 100 * kMs));    // before the oldest
  EXPECT_EQ(h.size(), 3u);                           // removes nothing
}

TEST(StampedHistory, AtOrBeforeRefusesASampleOlderThanTheMaximumAge) {
  StampedHistory<int> h;
  h.add(10 * kMs, 1);
  h.add(20 * kMs, 2);
  EXPECT_EQ(*h.atOrBefore(23 * kMs, 3 * kMs), 2);  // exactly max_age old: still taken
  EXPECT_FALSE(h.atOrBefore(23 * kMs + 1, 3 * kMs));
  // The newest before the stamp is too old: no fallback to an older one either.
  EXPECT_FALSE(h.atOrBefore(40 * kMs, 3 * kMs));
}

TEST(StampedHistory, AtOrBeforeUsesStampsNotArrivalOrder) {
  StampedHistory<int> h;
  h.add(30 * kMs, 3);
  h.add(10 * kMs, 1);
  h.add(20 * kMs, 2);
  EXPECT_EQ(*h.atOrBefore(25 * kMs, 100 * kMs), 2);
  EXPECT_EQ(*h.atOrBefore(15 * kMs, 100 * kMs), 1);
  EXPECT_EQ(*h.atOrBefore(35 * kMs, 100 * kMs), 3);
}

TEST(StampedHistory, AtOrBeforeTakesTheFirstArrivedOfEqualStamps) {
  StampedHistory<int> h;
  h.add(10 * kMs, 1);
  h.add(10 * kMs, 2);
  EXPECT_EQ(*h.atOrBefore(10 * kMs, 0), 1);
}

TEST(StampedHistory, LatestBeforeTakesTheNewestStrictlyBeforeNowAndRemovesItAndOlderOnes) {
  StampedHistory<int> h;
  h.add(10 * kMs, 1);
  h.add(20 * kMs, 2);
  h.add(30 * kMs, 3);
  EXPECT_EQ(*h.latestBefore(30 * kMs), 2);  // the sample stamped now stays for the next tick
  EXPECT_EQ(h.size(), 1u);
  EXPECT_FALSE(h.latestBefore(30 * kMs));  // nothing new before now
  EXPECT_EQ(*h.atOrBefore(30 * kMs, 0), 3);
  EXPECT_EQ(*h.latestBefore(31 * kMs), 3);
  EXPECT_EQ(h.size(), 0u);
  EXPECT_FALSE(h.latestBefore(100 * kMs));
}

TEST(StampedHistory, LatestBeforeStopsAtTheFirstArrivalNotBeforeNow) {
  // Out of stamp order (the node's StampGates refuse this): the walk from the
  // oldest arrival ends at the first sample not before now.
  StampedHistory<int> h;
  h.add(10 * kMs, 1);
  h.add(50 * kMs, 5);
  h.add(20 * kMs, 2);
  EXPECT_EQ(*h.latestBefore(30 * kMs), 1);
  EXPECT_EQ(h.size(), 2u);
  EXPECT_EQ(*h.latestBefore(60 * kMs), 2);
  EXPECT_EQ(h.size(), 0u);
}

TEST(StampedHistory, KeepsTheLastCapacitySamples) {
  StampedHistory<int> h;
  const int n = static_cast<int>(StampedHistory<int>::kCapacity) + 10;
  for (int i = 0; i < n; ++i) h.add(i * kMs, i);
  EXPECT_EQ(h.size(), StampedHistory<int>::kCapacity);
  EXPECT_FALSE(h.atOrBefore(9 * kMs, 100 * kMs));  // the first 10 were dropped
  EXPECT_EQ(*h.atOrBefore(10 * kMs, 0), 10);
  EXPECT_EQ(*h.latestBefore(n * kMs), n - 1);
}

TEST(StampedHistory, ClearRemovesEverySample) {
  StampedHistory<double> h;
  h.add(10 * kMs, 1.5);
  h.add(20 * kMs, 2.5);
  h.clear();
  EXPECT_EQ(h.size(), 0u);
  EXPECT_FALSE(h.atOrBefore(20 * kMs, 100 * kMs));
  EXPECT_FALSE(h.latestBefore(100 * kMs));
  h.add(30 * kMs, 3.5);
  EXPECT_DOUBLE_EQ(*h.latestBefore(31 * kMs), 3.5);
}
