// Real-time factor of the plant (simulated seconds per wall-clock second, one
// core), lockstep at 1 kHz with every sensor drained, as the DDS layer will
// drive it. Run from the repository root:
//   build/bin/bench_plant [simulated_seconds]
// Prints plant_realtime_factor_own_model: X (and _real_model: Y when
// ../shared/models/ironcub-mk3 or $IRONFLIGHT_SHARED_DIR/models/ironcub-mk3 exists).
#include "../test/test_common.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>

using namespace ironflight::plant;

namespace {

double realtimeFactor(const PlantParameters& p, double seconds, size_t& samples) {
  Plant plant;
  plant.initialize(p);
  const int steps = static_cast<int>(seconds * 1000.0);
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    plant.setThrottleCommands(std::vector<double>(plant.jetNames().size(), 10.0));
    plant.advance(0.001);
    samples += plant.takeImuSamples().size() + plant.takeCameraSamples().size() + plant.takeFtSamples().size() +
               plant.takeJointStateSamples().size() + plant.takeRpmSamples().size();
    if (k % 10 == 0) (void)plant.groundTruth();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return seconds / wall;
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 20.0;
  size_t samples = 0;
  PlantParameters own = test::ownParameters(false);
  own.jets.start_running = true;
  std::printf("plant_realtime_factor_own_model: %.2f\n", realtimeFactor(own, seconds, samples));
  const std::string real = test::realModelDir();
  if (real.empty()) {
    std::printf("plant_realtime_factor_real_model: skipped (../shared/models/ironcub-mk3 not found)\n");
  } else {
    PlantParameters p = test::realModelParameters(real, false);
    p.jets.start_running = true;
    std::printf("plant_realtime_factor_real_model: %.2f\n", realtimeFactor(p, seconds, samples));
  }
  std::printf("# %.0f simulated s per model, step %.4f s, %zu sensor samples drained\n", seconds,
              own.integration_step, samples);
  return 0;
}
