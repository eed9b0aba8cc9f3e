#include "ironflight/jet_model/turbine_state.hpp"

#include <gtest/gtest.h>

#include <string>

using namespace ironflight::jet_model;

TEST(TurbineState, TelemetryByteConvertsToTheStateOfTheSameValue) {
  const TurbineState all[] = {TurbineState::Off,     TurbineState::Starting,     TurbineState::Idle,
                              TurbineState::Running, TurbineState::ShuttingDown, TurbineState::Fault};
  for (std::uint8_t byte = 0; byte < 6; ++byte) {
    EXPECT_EQ(turbineStateFromTelemetry(byte), all[byte]) << int(byte);
    EXPECT_EQ(static_cast<std::uint8_t>(all[byte]), byte);
  }
  // Outside the message's range: off, as the nodes read it before this type existed.
  EXPECT_EQ(turbineStateFromTelemetry(6), TurbineState::Off);
  EXPECT_EQ(turbineStateFromTelemetry(255), TurbineState::Off);
}

TEST(TurbineState, MatchesTelemetryStatesOnlyForTheEnumsValuesInOrder) {
  static_assert(matchesTelemetryStates(0, 1, 2, 3, 4, 5));
  EXPECT_FALSE(matchesTelemetryStates(0, 1, 2, 3, 5, 4));
  EXPECT_FALSE(matchesTelemetryStates(1, 2, 3, 4, 5, 6));
}

TEST(TurbineState, NamesAreTheEnumerators) {
  EXPECT_EQ(std::string(toString(TurbineState::Off)), "off");
  EXPECT_EQ(std::string(toString(TurbineState::ShuttingDown)), "shutting_down");
  EXPECT_EQ(std::string(toString(TurbineState::Fault)), "fault");
}

TEST(TurbineState, OnlyIdleAndRunningAreLit) {
  EXPECT_TRUE(isLit(TurbineState::Idle));
  EXPECT_TRUE(isLit(TurbineState::Running));
  for (TurbineState s : {TurbineState::Off, TurbineState::Starting, TurbineState::ShuttingDown, TurbineState::Fault})
    EXPECT_FALSE(isLit(s)) << toString(s);
}
