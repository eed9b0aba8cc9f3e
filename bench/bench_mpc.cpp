// bench_mpc: solve time of the multi-rate MPC, 200 Hz, either in the
// closed-loop point-mass scenario (take-off with the alpha ramp, 1 m climb,
// hover; the default) or over a recorded closed-loop flight (--recording:
// the flight controller's inputs replayed from a rosbag2 recording, see
// mpc_recording_replay.hpp).
//   bench_mpc [--cycles N (default: whole mission / recording)]
//             [--config components/flight_controller/lib/config/mpc.yaml]
//             [--recording DIR [--model URDF]] [--repeat R] [--csv FILE]
//             [--write-qps DIR] [--no-warm-active-set]
// Prints medians/p99 of the whole advance() (wall clock and this thread's CPU
// time) and of the QP iterations, and the ratio of the median to the 5 ms period.
// --repeat R runs it R times and keeps each cycle's fastest time (load filter);
// --csv writes one line per cycle; --no-warm-active-set turns off
// QpSettings::warm_start_active_set (on in config/mpc.yaml, docs/qp.md);
// --write-qps DIR writes the QP of every cycle (first run only) as
// DIR/mpc_qp_NNNNNN.qp in the ironflight-qp format (qp_io.hpp), for qp_solve.
#include "closed_loop_scenario.hpp"
#include "mpc_recording_replay.hpp"

#include "ironflight/flight_control/mpc_parameters.hpp"
#include "ironflight/qp/qp_io.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

using namespace ironflight::flight_control;

namespace {
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}
constexpr const char* kUsage =
    "usage: bench_mpc [--cycles N] [--config mpc.yaml] [--recording DIR [--model URDF]] [--repeat R]\n"
    "                 [--csv FILE] [--write-qps DIR] [--no-warm-active-set]\n"
    "  Times the multi-rate MPC's advance() over the point-mass closed loop (default) or a\n"
    "  recorded flight (--recording) and prints medians, p99, QP iterations and residuals.\n"
    "  --cycles N        stop after N cycles (default: the whole scenario / recording)\n"
    "  --config FILE     MPC parameters (default components/flight_controller/lib/config/mpc.yaml)\n"
    "  --recording DIR   replay a rosbag2 recording of a flight (docs/recording.md)\n"
    "  --model URDF      robot model for --recording (default the flight controller's)\n"
    "  --repeat R        run R times, keep each cycle's fastest time (load filter)\n"
    "  --csv FILE        one line per cycle: times, iterations, factorisations, residual\n"
    "  --write-qps DIR   write every cycle's QP to DIR/mpc_qp_NNNNNN.qp (for qp_solve)\n"
    "  --no-warm-active-set  turn off QpSettings::warm_start_active_set (on in the config;\n"
    "                    the interior point runs every cycle, docs/qp.md)\n";
}  // namespace

int main(int argc, char** argv) {
  std::string csv;  // per-cycle times, iterations and residuals
  int repeat = 1;   // > 1: the scenario is run again and each cycle keeps its fastest time
  int cycles = -1;  // the whole mission: 3 s take-off, 4 s climb of 1 m, 3 s hover = 2000 cycles
  std::string config = "components/flight_controller/lib/config/mpc.yaml";
  bench::RecordingReplayOptions replay;
  bool no_warm_active_set = false;  // --no-warm-active-set: QpSettings::warm_start_active_set off
  std::string qp_dir;               // --write-qps
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--cycles" && i + 1 < argc) {
      cycles = std::atoi(argv[++i]);
    } else if (a == "--csv" && i + 1 < argc) {
      csv = argv[++i];
    } else if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--config" && i + 1 < argc) {
      config = argv[++i];
    } else if (a == "--write-qps" && i + 1 < argc) {
      qp_dir = argv[++i];
    } else if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--no-warm-active-set") {
      no_warm_active_set = true;
    } else if (a == "--recording" && i + 1 < argc) {
      replay.recording = argv[++i];
    } else if (a == "--model" && i + 1 < argc) {
      replay.model = argv[++i];
    } else {
      std::fprintf(stderr, "bench_mpc: unknown or incomplete option '%s'\n%s", a.c_str(), kUsage);
      return 2;
    }
  }
  MpcParameters p = loadMpcParameters(config);
  if (no_warm_active_set) p.qp.warm_start_active_set = false;
  const bool from_recording = !replay.recording.empty();
  if (!from_recording) {
    // Posture and limits of the analytic test arms (all-zero hover posture).
    p.joints.posture.setZero();
    p.joints.position_min.setConstant(-1.0);
    p.joints.position_max.setConstant(1.0);
  }
  replay.max_cycles = cycles;
  const auto mission = testing::shortMission();
  int qps_written = 0;
  std::function<void(const MultiRateMpc&)> write_qp;
  if (!qp_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(qp_dir, ec);
    if (ec) {
      std::fprintf(stderr, "bench_mpc: cannot create %s: %s\n", qp_dir.c_str(), ec.message().c_str());
      return 1;
    }
    write_qp = [&](const MultiRateMpc& mpc) {
      char name[32];
      std::snprintf(name, sizeof name, "mpc_qp_%06d.qp", qps_written++);
      ironflight::qp::writeQp((std::filesystem::path(qp_dir) / name).string(), mpc.qpProblem());
    };
  }
  bench::RecordingReplay recorded;
  // Only the first run writes QPs (a repeat solves the same ones again).
  auto run = [&](bool first) {
    const auto after_cycle = first ? write_qp : std::function<void(const MultiRateMpc&)>{};
    if (!from_recording) return testing::runClosedLoop(p, mission, cycles, after_cycle);
    replay.after_cycle = after_cycle;
    recorded = bench::replayRecording(p, replay);
    return recorded.log;
  };
  testing::ClosedLoopLog log;
  try {
    log = run(true);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_mpc: %s\n", e.what());
    return 1;
  }
  for (int r = 1; r < repeat; ++r) {
    // Same inputs, same results (deterministic in one process): only the
    // times differ, and the minimum over the runs filters out the load.
    const auto again = run(false);
    for (size_t k = 0; k < log.time.size() && k < again.time.size(); ++k) {
      log.cycle_wall_s[k] = std::min(log.cycle_wall_s[k], again.cycle_wall_s[k]);
      log.cycle_cpu_s[k] = std::min(log.cycle_cpu_s[k], again.cycle_cpu_s[k]);
      log.qp_solve_s[k] = std::min(log.qp_solve_s[k], again.qp_solve_s[k]);
    }
  }
  if (!csv.empty()) {
    FILE* f = std::fopen(csv.c_str(), "w");
    if (!f) {
      std::fprintf(stderr, "bench_mpc: cannot write %s\n", csv.c_str());
      return 1;
    }
    std::fprintf(f, "time,cpu_ms,wall_ms,qp_ms,iterations,factorizations,kkt_solves,residual\n");
    for (size_t k = 0; k < log.time.size(); ++k)
      std::fprintf(f, "%.4f,%.4f,%.4f,%.4f,%d,%d,%d,%.3g\n", log.time[k], 1e3 * log.cycle_cpu_s[k],
                   1e3 * log.cycle_wall_s[k], 1e3 * log.qp_solve_s[k], log.iterations[k], log.factorizations[k],
                   log.kkt_solves[k], log.qp_residual[k]);
    std::fclose(f);
  }
  std::vector<double> wall_ms, cpu_ms, qp_ms, iters;
  for (size_t k = 0; k < log.time.size(); ++k) {
    wall_ms.push_back(1e3 * log.cycle_wall_s[k]);
    cpu_ms.push_back(1e3 * log.cycle_cpu_s[k]);
    qp_ms.push_back(1e3 * log.qp_solve_s[k]);
    iters.push_back(log.iterations[k]);
  }
  const double median = quantile(wall_ms, 0.5);
  std::printf("mpc_cycles: %zu\n", log.time.size());
  if (from_recording) {
    std::printf("recording: %s\n", replay.recording.c_str());
    std::printf("recording_replayed_s: %.3f .. %.3f\n", recorded.first_time, recorded.last_time);
    std::printf("recording_skipped_cycles: %d\n", recorded.skipped_cycles);
    std::vector<double> rec_ms, rec_it;
    for (double t : recorded.recorded_solve_time_s) rec_ms.push_back(1e3 * t);
    for (int i : recorded.recorded_iterations) rec_it.push_back(i);
    // What the controller reported in flight (its solver then, wall clock,
    // the whole simulation sharing the machine).
    std::printf("recorded_mpc_step_median_ms: %.3f\n", quantile(rec_ms, 0.5));
    std::printf("recorded_mpc_step_p99_ms: %.3f\n", quantile(rec_ms, 0.99));
    std::printf("recorded_qp_iterations_median: %.0f\n", quantile(rec_it, 0.5));
  } else {
    std::printf("mpc_simulated_s: %.3f\n", log.time.empty() ? 0.0 : log.time.back() + p.horizon.mpc_period);
  }
  std::printf("mpc_not_ok_cycles: %d\n", log.not_ok);
  if (!qp_dir.empty()) std::printf("qps_written: %d to %s\n", qps_written, qp_dir.c_str());
  if (!from_recording) {
    double max_hover_error = 0.0;
    for (size_t k = 0; k < log.time.size(); ++k)
      if (log.phase[k] == FlightPhase::Hover)
        max_hover_error = std::max(max_hover_error, (log.com[k] - log.com_reference[k]).norm());
    std::printf("mpc_hover_com_error_max_m: %.4f\n", max_hover_error);
  }
  // Names as issue 5 asks: mpc_step_* = the wall time of one MPC cycle (advance()).
  std::printf("mpc_step_median_ms: %.3f\n", median);
  std::printf("mpc_step_p99_ms: %.3f\n", quantile(wall_ms, 0.99));
  std::printf("mpc_step_cpu_median_ms: %.3f\n", quantile(cpu_ms, 0.5));
  std::printf("mpc_step_cpu_p99_ms: %.3f\n", quantile(cpu_ms, 0.99));
  std::printf("mpc_qp_solver_ms_median: %.3f\n", quantile(qp_ms, 0.5));
  std::printf("qp_iterations_median: %.0f\n", quantile(iters, 0.5));
  std::printf("qp_iterations_max: %.0f\n", quantile(iters, 1.0));
  double nf = 0, ns = 0;
  for (size_t k = 0; k < log.time.size(); ++k) {
    nf += log.factorizations[k];
    ns += log.kkt_solves[k];
  }
  const double cyc = std::max<size_t>(1, log.time.size());
  std::printf("qp_factorizations_mean: %.2f\n", nf / cyc);
  std::printf("qp_kkt_solves_mean: %.2f\n", ns / cyc);
  std::printf("qp_residual_median: %.3g\n", quantile(log.qp_residual, 0.5));
  std::printf("qp_residual_max: %.3g\n", quantile(log.qp_residual, 1.0));
  std::printf("qp_residual_above_1e-6_cycles: %ld\n",
              static_cast<long>(
                  std::count_if(log.qp_residual.begin(), log.qp_residual.end(), [](double r) { return r > 1e-6; })));
  std::printf("qp_residual_ratio_to_1e-6_goal: %.3f\n", quantile(log.qp_residual, 1.0) / 1e-6);
  // Goal: median <= 1 ms (issue 5); the 5 ms period is the hard bound.
  std::printf("mpc_step_ratio_to_1ms_goal: %.3f\n", median / 1.0);
  std::printf("mpc_step_ratio_to_5ms_period: %.3f\n", median / 5.0);
  std::printf("mpc_step_cpu_ratio_to_5ms_period: %.3f\n", quantile(cpu_ms, 0.5) / 5.0);
  return 0;
}
