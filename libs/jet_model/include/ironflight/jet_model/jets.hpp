// The robot's jets: how many there are and the frames that name them in the
// URDF (iRonCub-Mk3's layout: two on the forearms, two on the jetpack). The one
// definition for every block that sizes arrays by jet or names a jet's frame;
// the ironflight_msgs jet arrays have this size too (the nodes static_assert it).
#pragma once

#include <array>
#include <string>
#include <vector>

namespace ironflight::jet_model {

inline constexpr int kJetCount = 4;

// The jets' frames in the order of every per-jet array (messages, parameters,
// the MPC's inputs): left arm, right arm, jetpack left, jetpack right.
inline constexpr std::array<const char*, kJetCount> kJetFrames = {"l_arm_jet_turbine", "r_arm_jet_turbine",
                                                                  "chest_l_jet_turbine", "chest_r_jet_turbine"};

// kJetFrames as strings: the default of the nodes' per-jet frame parameters.
inline std::vector<std::string> jetFrameNames() { return {kJetFrames.begin(), kJetFrames.end()}; }

}  // namespace ironflight::jet_model
