// Tracking benchmark of issue 5: the whole stack flies the default mission's
// flight profile (launch_configs/takeoff_square.yaml's flight controller: 25 s
// alpha ramp, 1 m climb in 10 s, 0.5 m square at 8 s per leg, 10 s hover,
// 10 s descent, 5 s landing ramp) on the Simbody plant, lockstep, with the
// components and sensor setup of launch_configs/takeoff_hover_short.yaml
// (the same plant and estimator parameters; one process, no mission runner).
//
//   build/bin/bench_closed_loop_flight [--quick] [--profile T,H,C,S,L,HV,D,LD] [--seed N] [--help]
//     --quick   the short profile of test_closed_loop_takeoff instead (10 s ramp,
//               0.5 m climb, 0.3 m square at 4 s per leg)
//     --profile alpha ramp [s], climb height [m], climb [s], square side [m],
//               square leg [s], hover [s], descent [s], landing ramp [s]
//     --seed    plant noise seed (default: the launch config's)
//
// Prints `key: value` lines: com_mae_x_m, com_mae_y_m, com_mae_z_m (over climb,
// square and hover), com_max_error_m, attitude_max_error_deg (true base vs
// reference orientation, take-off start to the end of the hover),
// takeoff_drift_m (horizontal CoM displacement over the alpha ramp), each with
// its ratio to the goal (0.02 m, 2 deg, 0.05 m), and the run's outcome.
// About 5 minutes wall on the 2-core machine (98 s simulated).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "closed_loop_flight.hpp"

int main(int argc, char** argv) {
  namespace cl = ironflight::closed_loop;
  bool quick = false;
  long seed = -1;  // -1: the launch config's plant seed
  std::vector<double> custom;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      quick = true;
    } else if (!std::strcmp(argv[i], "--profile") && i + 1 < argc) {
      std::stringstream ss(argv[++i]);
      std::string item;
      while (std::getline(ss, item, ',')) {
        try {
          custom.push_back(std::stod(item));
        } catch (const std::exception&) {
          std::fprintf(stderr, "bench_closed_loop_flight: --profile: '%s' is not a number\n", item.c_str());
          return 2;
        }
      }
      if (custom.size() != 8) {
        std::fprintf(stderr, "bench_closed_loop_flight: --profile takes 8 comma-separated numbers, got %zu\n",
                     custom.size());
        return 2;
      }
    } else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc) {
      char* end = nullptr;
      seed = std::strtol(argv[++i], &end, 10);
      if (*end != '\0' || seed < 0) {
        std::fprintf(stderr, "bench_closed_loop_flight: --seed takes a non-negative integer, got '%s'\n", argv[i]);
        return 2;
      }
    } else if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      std::printf(
          "usage: bench_closed_loop_flight [--quick] [--profile T,H,C,S,L,HV,D,LD] [--seed N]\n"
          "Flies the default mission's flight profile (or, with --quick, the short one of\n"
          "test_closed_loop_takeoff) on the Simbody plant in lockstep and prints the\n"
          "tracking figures of issue 5 with their ratios to the goals.\n"
          "  --profile  alpha ramp [s], climb height [m], climb [s], square side [m],\n"
          "             square leg [s], hover [s], descent [s], landing ramp [s]\n"
          "  --seed     plant noise seed (default: the launch config's); flying several\n"
          "             seeds shows how much a figure owes to one noise sequence\n");
      return 0;
    } else {
      std::fprintf(stderr, "bench_closed_loop_flight: unknown argument '%s' (try --help)\n", argv[i]);
      return 2;
    }
  }
  try {
    auto config = ironflight::framework::loadLaunchConfig(cl::sourceDir() + "/launch_configs/takeoff_hover_short.yaml");
    cl::FlightProfile profile;
    if (!custom.empty()) {
      profile = {custom[0], custom[1], custom[2], custom[3], custom[4], custom[5], custom[6], custom[7]};
    } else if (quick) {
      profile.square_side = 0.3;
      profile.square_leg = 4.0;
    } else {
      profile.takeoff = 25.0;
      profile.climb_height = 1.0;
      profile.climb = 10.0;
      profile.square_side = 0.5;
      profile.square_leg = 8.0;
      profile.hover = 10.0;
      profile.descent = 10.0;
      profile.landing = 5.0;
    }
    cl::applyProfile(config, profile);
    if (seed >= 0)
      for (auto& cc : config.components)
        if (cc.type == "ironflight/Plant")
          cc.parameters["seed"] = ironflight::framework::ParameterSource{YAML::Node(seed), "--seed", 0};
    const auto f = cl::fly(config, profile, std::chrono::seconds(1800), 5.0);
    if (!f.configured) {
      std::fprintf(stderr, "bench_closed_loop_flight: %s\n", f.error.c_str());
      return 1;
    }
    const double goal_mae = 0.02, goal_attitude = 2.0, goal_drift = 0.05;
    if (seed >= 0) std::printf("seed: %ld\n", seed);
    std::printf("profile: %s\n", !custom.empty() ? "custom"
                                 : quick         ? "quick (test_closed_loop_takeoff)"
                                                 : "default mission (takeoff_square.yaml)");
    const char* axes[] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      std::printf("com_mae_%s_m: %.4f\n", axes[i], f.com_mae[i]);
      std::printf("com_mae_%s_ratio_to_goal: %.3f\n", axes[i], f.com_mae[i] / goal_mae);
    }
    std::printf("com_max_error_m: %.4f\n", f.com_max_error);
    std::printf("attitude_max_error_deg: %.3f\n", f.attitude_max_error_deg);
    std::printf("attitude_max_error_ratio_to_goal: %.3f\n", f.attitude_max_error_deg / goal_attitude);
    std::printf("attitude_max_error_at_s: %.3f\n", f.attitude_max_error_time);
    std::printf("takeoff_drift_m: %.4f\n", f.takeoff_drift);
    std::printf("takeoff_drift_ratio_to_goal: %.3f\n", f.takeoff_drift / goal_drift);
    std::printf("max_base_position_estimate_error_m: %.4f\n", f.max_base_position_error);
    std::printf("max_thrust_estimate_error_n: %.3f\n", f.max_thrust_error);
    std::printf("landed: %s\n", f.landed ? "yes" : "no");
    std::printf("landing_attitude_max_error_deg: %.3f\n", f.landing_attitude_max_error_deg);
    std::printf("landing_attitude_max_error_alpha: %.3f\n", f.landing_attitude_max_error_alpha);
    std::printf("final_attitude_error_deg: %.3f\n", f.final_attitude_error_deg);
    std::printf("safety_action: %s\n", f.first_action.empty() ? "none" : f.first_action.c_str());
    std::printf("simulated_s: %.1f\nwall_s: %.1f\n", f.simulated_seconds, f.wall_seconds);
    const bool met = f.landed && f.first_action.empty() && f.com_mae.maxCoeff() <= goal_mae &&
                     f.attitude_max_error_deg <= goal_attitude && f.takeoff_drift <= goal_drift;
    std::printf("goals_met: %s\n", met ? "yes" : "no");
    return f.landed && f.first_action.empty() ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_closed_loop_flight: %s\n", e.what());
    return 1;
  }
}
