// The whole fault-injection matrix (fault_cells.cpp), one parameterised test
// per cell: each asserts its verdict, that an expected rule fired, its
// detection latency against the cell's limit and its end state. Each cell is
// a lockstep scenario of the whole flight stack in a forked child process
// (fault_rig.hpp); lockstep makes every cell repeat bit for bit. The first
// test runs every cell, two children at a time (IRONFLIGHT_FAULT_JOBS,
// default 2), and each test then judges its own cell. The same matrix as a
// table: build/bin/fault_matrix (docs/safety.md, "Fault-injection matrix").
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <map>

#include "fault_rig.hpp"

using namespace ironflight::fault_injection;

namespace {

std::vector<Scenario> cellsOf(Phase phase) {
  std::vector<Scenario> out;
  for (const auto& s : matrix())
    if (s.phase == phase) out.push_back(s);
  return out;
}

std::string testName(const ::testing::TestParamInfo<Scenario>& info) {
  std::string n = info.param.name.substr(0, info.param.name.find('@'));
  for (auto& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

const Result& resultOf(const Scenario& s) {
  static const std::map<std::string, Result> results = [] {
    const char* j = std::getenv("IRONFLIGHT_FAULT_JOBS");
    // The longer square cells first: two children at a time end together.
    auto cells = cellsOf(Phase::Square);
    for (const auto& c : cellsOf(Phase::Hover)) cells.push_back(c);
    for (const auto& c : cellsOf(Phase::Takeoff)) cells.push_back(c);
    const auto v = runScenariosIsolated(cells, RigOptions{}, j ? std::atoi(j) : 2);
    std::map<std::string, Result> m;
    for (std::size_t i = 0; i < cells.size(); ++i) m[cells[i].name] = v[i];
    return m;
  }();
  return results.at(s.name);
}

class FaultMatrix : public ::testing::TestWithParam<Scenario> {};

}  // namespace

TEST_P(FaultMatrix, ExpectedRuleFiresInTimeAndEndsSafe) {
  const Scenario& s = GetParam();
  const Result& r = resultOf(s);
  std::cout << tableRow(r, s) << std::endl;
  std::cout << "fired:";
  for (const auto& f : r.fired) std::cout << " " << f;
  std::cout << "\n" << r.log << "\nwall " << r.wall_seconds << " s, simulated " << r.sim_end << " s" << std::endl;
  ASSERT_TRUE(r.ran) << r.not_run;
  for (const auto& f : r.failures) ADD_FAILURE() << s.name << ": " << f;
  EXPECT_TRUE(r.pass);
  if (s.expected_rules.empty()) {
    EXPECT_TRUE(r.response.empty()) << "benign fault, but " << r.response << " fired";
  } else {
    EXPECT_FALSE(r.response.empty());
    EXPECT_GE(r.latency, 0.0);
    EXPECT_LE(r.latency, s.max_latency);
  }
}

INSTANTIATE_TEST_SUITE_P(AlphaRamp, FaultMatrix, ::testing::ValuesIn(cellsOf(Phase::Takeoff)), testName);
INSTANTIATE_TEST_SUITE_P(Hover, FaultMatrix, ::testing::ValuesIn(cellsOf(Phase::Hover)), testName);
INSTANTIATE_TEST_SUITE_P(Square, FaultMatrix, ::testing::ValuesIn(cellsOf(Phase::Square)), testName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(FaultMatrix);
