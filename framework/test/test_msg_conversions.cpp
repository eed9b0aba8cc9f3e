#include "ironflight/framework/msg_conversions.hpp"

#include <gtest/gtest.h>

using namespace ironflight::framework;

TEST(MsgConversions, TimeRoundTripsIncludingNegativeTimes) {
  for (std::int64_t ns : {0LL, 1LL, 999999999LL, 1000000000LL, 1234567890123LL, -1LL, -1500000000LL}) {
    const auto t = toTimeMsg(ns);
    EXPECT_LT(t.nanosec(), 1000000000u) << ns;
    EXPECT_EQ(toNanoseconds(t), ns);
  }
  EXPECT_EQ(toTimeMsg(2.5).sec(), 2);
  EXPECT_EQ(toTimeMsg(2.5).nanosec(), 500000000u);
  EXPECT_DOUBLE_EQ(toSeconds(toTimeMsg(2.5)), 2.5);
}

TEST(MsgConversions, EigenRoundTrips) {
  const Eigen::Vector3d v(1.5, -2.0, 3.25);
  EXPECT_EQ(toEigen(toVector3Msg(v)), v);
  EXPECT_EQ(toEigen(toPointMsg(v)), v);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const auto m = toQuaternionMsg(q);
  EXPECT_DOUBLE_EQ(m.w(), q.w());
  EXPECT_TRUE(toEigen(m).isApprox(q));
}
