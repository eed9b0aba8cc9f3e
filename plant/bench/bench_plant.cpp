// Real-time factor of the plant (simulated seconds per wall-clock second) on
// one core, lockstep at 1 kHz (advance(0.001) per tick) with every sensor
// drained and the robot standing on the ground (contact active), as the DDS
// node drives it. Run from the repository root:
//   build/bin/bench_plant [simulated_seconds] [--repeat N]
// Prints
//   rtf_own_model: X     (models/ironflight-mk3)
//   rtf_real_urdf: Y     (/work/shared/models/ironcub-mk3/model.urdf, or
//                         $IRONFLIGHT_SHARED_DIR/models/ironcub-mk3, or
//                         ../shared/models/ironcub-mk3; "skipped" if absent)
//   rtf_goal: 10
//   rtf_own_model_over_goal / rtf_real_urdf_over_goal: ratio to the goal
//   rtf_*_cpu_time: the same per second of the thread's CPU time (what a
//                   dedicated core would give on a shared machine)
// With --repeat N the models run N times, alternating, each run is printed
// ("# run k: ...") and the rtf_* lines give the best run.
#include "../test/test_common.hpp"

#include <sched.h>
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

using namespace ironflight::plant;

namespace {

constexpr double kGoal = 10.0;

struct Result {
  double rtf = 0.0;
  double rtf_cpu = 0.0;    // simulated s per s of this thread's CPU time
  int contact_points = 0;  // active contact spheres at the end
};

double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

Result realtimeFactor(const PlantParameters& p, double seconds, size_t& samples) {
  Plant plant;
  plant.initialize(p);
  const int steps = static_cast<int>(seconds * 1000.0);
  const std::vector<double> throttle(plant.jetNames().size(), 10.0);
  const double cpu_start = threadCpuSeconds();
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    plant.setThrottleCommands(throttle);
    plant.advance(0.001);
    samples += plant.takeImuSamples().size() + plant.takeCameraSamples().size() + plant.takeFtSamples().size() +
               plant.takeJointStateSamples().size() + plant.takeRpmSamples().size();
    if (k % 10 == 0) (void)plant.groundTruth();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu = threadCpuSeconds() - cpu_start;
  Result r;
  r.rtf = seconds / wall;
  r.rtf_cpu = seconds / cpu;
  for (const auto& foot : plant.groundTruth().feet) r.contact_points += foot.active_points;
  return r;
}

std::string realUrdfDir() {
  const std::string fixed = "/work/shared/models/ironcub-mk3";
  if (std::filesystem::exists(fixed + "/model.urdf")) return fixed;
  return test::realModelDir();
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 20.0;
  int repeat = 1;
  bool seconds_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::printf(
          "usage: bench_plant [SECONDS] [--repeat N]\n"
          "  Real-time factor of the Simbody plant at 1 kHz, single core, contact active, for our model\n"
          "  and the real iRonCub-Mk3 URDF (skipped without ../shared): SECONDS simulated per model\n"
          "  (default 20). Prints rtf_own_model, rtf_real_urdf, the ratios to the goal of 10 and the\n"
          "  factors per CPU second. With --repeat N (default 1) both models run N times, alternating;\n"
          "  each run is printed and the rtf_* lines give the best run (the least disturbed by other\n"
          "  processes on a shared machine).\n");
      return 0;
    }
    char* end = nullptr;
    if (arg == "--repeat") {
      if (i + 1 == argc) {
        std::fprintf(stderr, "bench_plant: --repeat needs a count in 1..100 (--help)\n");
        return 2;
      }
      const long n = std::strtol(argv[++i], &end, 10);
      if (end == argv[i] || *end != '\0' || n < 1 || n > 100) {
        std::fprintf(stderr, "bench_plant: --repeat needs a count in 1..100, got '%s' (--help)\n", argv[i]);
        return 2;
      }
      repeat = static_cast<int>(n);
      continue;
    }
    seconds = std::strtod(argv[i], &end);
    if (seconds_given || end == argv[i] || *end != '\0' || !(seconds > 0.0)) {
      std::fprintf(stderr, "bench_plant: unexpected argument '%s': SECONDS must be one positive number (--help)\n",
                   argv[i]);
      return 2;
    }
    seconds_given = true;
  }
  // Single core: pin to the CPU we start on (the plant is single-threaded).
  cpu_set_t set;
  CPU_ZERO(&set);
  const int cpu = sched_getcpu();
  CPU_SET(cpu >= 0 ? cpu : 0, &set);
  const bool pinned = sched_setaffinity(0, sizeof(set), &set) == 0;
  size_t samples = 0;
  PlantParameters own = test::ownParameters(false);
  own.jets.start_running = true;
  const std::string real = realUrdfDir();
  PlantParameters real_parameters;
  if (!real.empty()) {
    real_parameters = test::realModelParameters(real, false);
    real_parameters.jets.start_running = true;
  }
  auto better = [](const Result& a, const Result& b) { return b.rtf > a.rtf ? b : a; };
  Result own_result, real_result;
  for (int k = 0; k < repeat; ++k) {
    const Result own_run = realtimeFactor(own, seconds, samples);
    own_result = better(own_result, own_run);
    Result real_run;
    if (!real.empty()) {
      real_run = realtimeFactor(real_parameters, seconds, samples);
      real_result = better(real_result, real_run);
    }
    if (repeat > 1) {
      std::printf("# run %d: own model %.2f (cpu %.2f), real URDF %.2f (cpu %.2f)\n", k + 1, own_run.rtf,
                  own_run.rtf_cpu, real_run.rtf, real_run.rtf_cpu);
      std::fflush(stdout);
    }
  }
  std::printf("rtf_own_model: %.2f\n", own_result.rtf);
  if (real.empty()) {
    std::printf("rtf_real_urdf: skipped (/work/shared/models/ironcub-mk3/model.urdf not found)\n");
  } else {
    std::printf("rtf_real_urdf: %.2f\n", real_result.rtf);
  }
  std::printf("rtf_goal: %.0f\n", kGoal);
  std::printf("rtf_own_model_over_goal: %.2f\n", own_result.rtf / kGoal);
  if (!real.empty()) std::printf("rtf_real_urdf_over_goal: %.2f\n", real_result.rtf / kGoal);
  // On a shared machine the wall-clock figure includes time the core spent
  // on other processes; the CPU-time figure is what a dedicated core gives.
  std::printf("rtf_own_model_cpu_time: %.2f\n", own_result.rtf_cpu);
  if (!real.empty()) std::printf("rtf_real_urdf_cpu_time: %.2f\n", real_result.rtf_cpu);
  std::printf(
      "# %.0f simulated s per model at 1 kHz lockstep, integration step %.4f s, %s, %zu sensor samples drained%s\n",
      seconds, own.integration_step, pinned ? "pinned to one core" : "not pinned", samples,
      repeat > 1 ? (", best of " + std::to_string(repeat) + " runs").c_str() : "");
  std::printf("# contact points active at the end: own %d%s\n", own_result.contact_points,
              real.empty() ? "" : (", real " + std::to_string(real_result.contact_points)).c_str());
  if (!real.empty()) std::printf("# real URDF: %s/model.urdf (legs locked, 14 controlled joints)\n", real.c_str());
  return 0;
}
