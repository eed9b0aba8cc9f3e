// Issue 7's real-URDF variant in closed loop: the whole stack flies the real
// iRonCub-Mk3 URDF (ami-iit/ironcub-models, BSD-3, read from
// $IRONFLIGHT_SHARED_DIR/models/ironcub-mk3 or ../shared/models/ironcub-mk3;
// skipped when absent) from launch_configs/takeoff_hover_real_urdf.yaml, one
// process, lockstep on simulated time (closed_loop_flight.hpp). The launch
// config's mission steps are replaced by its lifecycle sequence with the
// supervisor auto-armed, and its 25 s alpha ramp is shortened to 10 s (the
// same ramp as test_closed_loop_takeoff) to keep the wall time down: ramp,
// 0.5 m climb in 5 s, 5 s hover, 5 s descent, 5 s landing ramp. Asserted
// against the plant's ground truth: take-off (CoM up by the climb), a stable
// hover (CoM error, attitude error, thrust and joints within limits), the
// estimates the controller flew on, no safety action before the descent; the
// landing is printed, not asserted.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>

#include "closed_loop_flight.hpp"
#include "ironflight/jet_model/jet_model.hpp"

namespace cl = ironflight::closed_loop;

namespace {

// The shared folder holding models/ironcub-mk3/model.urdf, as
// plant/test/test_common.hpp realModelDir() looks for it ("" = absent).
std::string sharedDir() {
  if (const char* shared = std::getenv("IRONFLIGHT_SHARED_DIR")) {
    if (std::filesystem::exists(std::string(shared) + "/models/ironcub-mk3/model.urdf")) return shared;
  }
  const std::string d = cl::sourceDir() + "/../shared";
  return std::filesystem::exists(d + "/models/ironcub-mk3/model.urdf") ? d : "";
}

// The numbers of a jets.ini key ("T_min 11.08", "rpm2T_coeff (a b c d)",
// "jet-coefficients ((...), (...))" over several lines), comments skipped.
std::vector<double> iniNumbers(const std::string& file, const std::string& key) {
  std::ifstream in(file);
  std::string line, text;
  bool open = false;
  int depth = 0;
  while (std::getline(in, line)) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    if (!open) {
      std::istringstream words(line);
      std::string first;
      if (!(words >> first) || first != key) continue;
      open = true;
      line = line.substr(line.find(key) + key.size());
    }
    text += line + " ";
    for (char ch : line) depth += ch == '(' ? 1 : ch == ')' ? -1 : 0;
    if (depth <= 0) break;
  }
  std::vector<double> out;
  const std::regex number(R"([-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)");
  for (std::sregex_iterator it(text.begin(), text.end(), number), end; it != end; ++it)
    out.push_back(std::stod(it->str()));
  return out;
}

}  // namespace

// The real model's simulator turbines (jets.ini) are our P250 model
// (models/ironflight-mk3/jets.yaml), which the real-URDF flight uses.
TEST(ClosedLoopRealUrdf, JetsIniIsOurP250Model) {
  const std::string shared = sharedDir();
  if (shared.empty()) GTEST_SKIP() << "real iRonCub-Mk3 model not found (jets.ini not checked)";
  const std::string ini = shared + "/models/ironcub-mk3/jets.ini";
  const auto ours = ironflight::jet_model::loadJetModelParameters(cl::sourceDir() + "/models/ironflight-mk3/jets.yaml");
  const std::vector<double> coefficients = iniNumbers(ini, "jet-coefficients");
  ASSERT_EQ(coefficients.size(), 40u) << "four jets of ten kerosene coefficients";
  const double expected[10] = {ours.K_T, ours.K_TT, ours.K_D, ours.K_DD, ours.K_TD,
                               ours.B_U, ours.B_T,  ours.B_D, ours.B_UU, ours.c};
  for (int jet = 0; jet < 4; ++jet)
    for (int k = 0; k < 10; ++k)
      EXPECT_DOUBLE_EQ(coefficients[10 * jet + k], expected[k]) << "jet " << jet << " #" << k;
  EXPECT_EQ(iniNumbers(ini, "T_min"), std::vector<double>{ours.thrust_min});
  EXPECT_EQ(iniNumbers(ini, "T_max"), std::vector<double>{ours.thrust_max});
  const auto rpm = iniNumbers(ini, "rpm2T_coeff");
  ASSERT_EQ(rpm.size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(rpm[k], ours.rpm_to_thrust[k]);
}

TEST(ClosedLoopRealUrdf, TakeoffAndStableHoverOfTheRealIronCubMk3) {
  const std::string shared = sharedDir();
  if (shared.empty()) {
    GTEST_SKIP() << "real iRonCub-Mk3 model not found (looked in $IRONFLIGHT_SHARED_DIR/models/ironcub-mk3 and "
                    "$IRONFLIGHT_SOURCE_DIR/../shared/models/ironcub-mk3): the real-URDF flight is not tested";
  }
  // The launch config names the URDF as $(env IRONFLIGHT_SHARED_DIR ../shared)/...:
  // point it at the folder found here.
  setenv("IRONFLIGHT_SHARED_DIR", std::filesystem::absolute(shared).lexically_normal().c_str(), 1);
  auto config =
      ironflight::framework::loadLaunchConfig(cl::sourceDir() + "/launch_configs/takeoff_hover_real_urdf.yaml");
  // Instead of the mission runner: configure all, activate with the supervisor
  // auto-armed and then the plant last, so that simulated time starts once all
  // are active (takeoff_hover_short.yaml's sequence).
  ironflight::framework::LifecycleStep configure, activate;
  configure.transition = "configure";
  activate.transition = "activate";
  std::string plant;
  for (auto& cc : config.components) {
    configure.components.push_back(cc.name);
    if (cc.type == "ironflight/Plant") plant = cc.name;
    else if (cc.type != "ironflight/SafetySupervisor") activate.components.push_back(cc.name);
    if (cc.type == "ironflight/SafetySupervisor")
      cc.parameters["auto_arm"] = ironflight::framework::ParameterSource{YAML::Node(true), "", 0};
  }
  activate.components.push_back("safety_supervisor");
  ASSERT_FALSE(plant.empty()) << "no ironflight/Plant in the launch config";
  activate.components.push_back(plant);
  config.sequence = {configure, activate};
  cl::FlightProfile profile;
  profile.takeoff = 10.0;  // the launch config's 25 s ramp, shortened
  profile.climb_height = 0.5;
  profile.climb = 5.0;
  profile.square_side = 0.0;
  profile.hover = 5.0;
  profile.descent = 5.0;
  profile.landing = 5.0;
  cl::applyProfile(config, profile);
  const auto f = cl::fly(config, profile, std::chrono::seconds(600));

  ASSERT_TRUE(f.configured) << f.error;
  ASSERT_GT(f.takeoff_start, 0.0) << "the take-off never started (jets not lit?)";
  std::cout << "real URDF: CoM at take-off start " << f.com_start.transpose() << ", mid-hover "
            << f.com_mid_hover.transpose() << ", final " << f.com_final.transpose()
            << "\nover climb + hover: largest CoM error " << f.com_max_error << " m, MAE x/y/z "
            << f.com_mae.transpose() << " m; largest attitude error " << f.attitude_max_error_deg
            << " deg (t=" << f.attitude_max_error_time << " s); horizontal drift over the alpha ramp "
            << f.takeoff_drift << " m, farthest " << f.farthest_horizontal
            << " m\nlargest base position estimate error " << f.max_base_position_error << " m, orientation "
            << f.max_base_orientation_error_deg << " deg, velocity RMSE " << f.base_velocity_rmse
            << " m/s, thrust estimate error " << f.max_thrust_error << " N (jet " << f.max_thrust_error_jet
            << " at t=" << f.max_thrust_error_time << " s); joints at most " << f.joint_limit_excess
            << " rad past a URDF limit (" << f.joint_limit_joint << "; < 0 = inside); largest thrust "
            << f.max_true_thrust << " N (jet " << f.max_true_thrust_jet << "); " << f.simulated_seconds
            << " s simulated in " << f.wall_seconds << " s" << std::endl;
  // No safety action in take-off, climb and hover. The landing is reported,
  // not asserted: on this model as on ours it is marginal (the 25 s launch
  // config can tip over at alpha 0.4; docs/flight_controller.md).
  const double hover_end = f.takeoff_start + profile.trackingEnd();
  if (!f.first_action.empty()) {
    const double t = std::stod(f.first_action.substr(f.first_action.rfind("at t=") + 5));
    EXPECT_GT(t, hover_end) << "the supervisor acted before the descent: " << f.first_action;
    std::cout << "landing: the supervisor acted: " << f.first_action << std::endl;
  }
  std::cout << "landing: " << (f.landed ? "landed" : "did not land") << ", largest attitude error from the descent on "
            << f.landing_attitude_max_error_deg << " deg (t=" << f.landing_attitude_max_error_time << " s, alpha "
            << f.landing_attitude_max_error_alpha << "), at the end " << f.final_attitude_error_deg << " deg, CoM z "
            << f.com_final.z() - f.com_start.z() << " m from the start" << std::endl;
  EXPECT_EQ(f.failed_cycles, 0);

  // Take-off: off the ground by the climb (the feet carry nothing 0.5 m up).
  EXPECT_GT(f.com_mid_hover.z() - f.com_start.z(), 0.4) << "did not take off and climb";
  EXPECT_LT(f.com_mid_hover.z() - f.com_start.z(), 0.6);
  // A stable hover: tracking over climb + hover (measured: MAE 1.2/0.7/3.0 mm,
  // largest 7.9 mm, drift 1.8 mm; docs/flight_controller.md, "Flying the real
  // iRonCub-Mk3 URDF"), with margin: issue 5's goals.
  EXPECT_LT(f.com_mae.maxCoeff(), 0.02);
  EXPECT_LT(f.com_max_error, 0.05);
  // Attitude: 0.73 deg measured; 0.2 s of the flight controller WAITING on
  // stale /joint_states (which our own model's flights show too;
  // docs/flight_controller.md, "Known limits") can yaw the base by 5.4 deg, hence 6.
  EXPECT_LT(f.attitude_max_error_deg, 6.0);
  EXPECT_LT(f.takeoff_drift, 0.05) << "the feet slid during the alpha ramp";
  EXPECT_LT(f.farthest_horizontal, 0.1);
  // The estimates it flew on (the real model's camera on the head, IMU at the root).
  // Measured 1.4 mm, 0.05 deg, 0.004 m/s, 1.0 N; the goals of issue 4 as in
  // test_closed_loop_takeoff.
  EXPECT_LT(f.max_base_position_error, 0.01);
  EXPECT_LT(f.max_base_orientation_error_deg, 0.5);
  EXPECT_LT(f.base_velocity_rmse, 0.02);
  EXPECT_LT(f.max_thrust_error, 2.5);
  // Thrust within the turbine's usable range with margin (hover ~175 N of 227 N):
  // the posture leaves authority for attitude control.
  const auto jets = ironflight::jet_model::loadJetModelParameters(cl::sourceDir() + "/models/ironflight-mk3/jets.yaml");
  EXPECT_LT(f.max_true_thrust, 0.95 * jets.thrust_max) << "jet " << f.max_true_thrust_jet;
  // Arms within the URDF's limits all run long (the MPC's limit_tolerance is 0.02 rad).
  EXPECT_LT(f.joint_limit_excess, 0.02) << f.joint_limit_joint;
  // The flight got through the hover (the descent started).
  EXPECT_GT(f.simulated_seconds, hover_end) << "the flight ended before the descent";
}
