// fault_matrix: runs the fault-injection matrix of the safety supervisor
// (faults x flight phases, each a lockstep scenario of the whole flight stack,
// tests/fault_injection/fault_rig.hpp) and prints a table: fault, phase,
// expected rule, fired rule, latency, end state, pass; then `N passed, M failed`.
// Exit code 1 if any cell failed. Every cell runs in a forked child process.
//
//   build/bin/fault_matrix                 # every cell
//   build/bin/fault_matrix takeoff         # cells whose name contains "takeoff"
//   build/bin/fault_matrix --list
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include "fault_rig.hpp"

using namespace ironflight::fault_injection;

namespace {

void usage() {
  std::cout << "usage: fault_matrix [--list] [-j N] [--launch FILE] [--seed N] [--verbose] [--in-process] [FILTER...]\n"
               "  Runs the fault-injection matrix (tests/fault_injection, docs/safety.md) and prints\n"
               "  one table row per cell and a closing line `N passed, M failed` (exit 1 if any failed).\n"
               "  FILTER   run only the cells whose name contains one of these strings\n"
               "           (names are <fault>@<phase>, e.g. imu_off@takeoff; phases takeoff, hover, square)\n"
               "  --list   print the cells (name, fault, phase, expected rules, latency, end state) and exit\n"
               "  -j N     run N cells at a time, each in its own child process (default 1)\n"
               "  --launch FILE  launch config of the stack (default launch_configs/takeoff_hover_short.yaml);\n"
               "                 it must bring the stack up by its lifecycle.sequence with auto_arm\n"
               "                 (mission-runner configs such as takeoff_square.yaml are refused); a config\n"
               "                 without a square gets one for the square cells (0.5 m, 4 s legs)\n"
               "  --seed N plant noise seed (default: the launch config's)\n"
               "  --verbose      keep the components' output (default: discarded)\n"
               "  --in-process   run the cells in this process instead of one child process each\n"
               "Run from the repository root or set IRONFLIGHT_SOURCE_DIR.\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> filters;
  bool list = false, in_process = false;
  int jobs = 1;
  RigOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else if (a == "--list") {
      list = true;
    } else if (a == "--verbose") {
      options.verbose = true;
    } else if (a == "--in-process") {
      in_process = true;
    } else if (a == "-j" && i + 1 < argc) {
      jobs = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--launch" && i + 1 < argc) {
      options.launch_config = argv[++i];
    } else if (a == "--seed" && i + 1 < argc) {
      options.seed = std::atol(argv[++i]);
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "fault_matrix: unknown option " << a << "\n";
      usage();
      return 2;
    } else {
      filters.push_back(a);
    }
  }
  std::vector<Scenario> cells;
  for (const auto& s : matrix()) {
    bool keep = filters.empty();
    for (const auto& f : filters) keep = keep || s.name.find(f) != std::string::npos;
    if (keep) cells.push_back(s);
  }
  if (cells.empty()) {
    std::cerr << "fault_matrix: no cell matches\n";
    return 2;
  }
  if (list) {
    for (const auto& s : cells) {
      std::cout << s.name << " | " << s.fault << " | " << toString(s.phase) << " +" << s.offset << " s | "
                << describe(s.spec) << " | expected: ";
      if (s.expected_rules.empty()) std::cout << "none";
      for (std::size_t i = 0; i < s.expected_rules.size(); ++i) std::cout << (i ? " / " : "") << s.expected_rules[i];
      if (!s.expected_rules.empty()) std::cout << " <= " << s.max_latency << " s";
      for (std::size_t i = 0; i < s.expected_warnings.size(); ++i)
        std::cout << (i ? ", " : "; warns ") << s.expected_warnings[i];
      std::cout << " | end: " << toString(s.end) << (s.beyond_authority ? " | beyond authority" : "") << "\n";
    }
    return 0;
  }
  std::cout << tableHeader() << std::endl;
  int passed = 0, failed = 0, not_run = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  const auto print = [&](const Scenario& s, const Result& r) {
    std::cout << tableRow(r, s) << std::endl;
    std::cerr << "[fault_matrix] " << s.name << ": " << (r.ran ? (r.pass ? "pass" : "FAIL") : "not run")
              << ", fault at t=" << r.fault_time << " s, stopped at t=" << r.sim_end << " s, " << r.wall_seconds
              << " s wall; base max " << r.max_horizontal << " m from the axis, max height " << r.max_height
              << " m, max rope tension " << r.max_tension << " N; fired:";
    for (const auto& f : r.fired) std::cerr << " " << f;
    std::cerr << "; " << r.log << std::endl;
    if (!r.ran && !r.not_run.empty()) ++not_run;
    else if (r.pass) ++passed;
    else ++failed;
  };
  if (in_process) {
    for (const auto& s : cells) print(s, runScenario(s, options));
  } else {
    runScenariosIsolated(cells, options, jobs, print);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (not_run > 0) std::cout << not_run << " cells not run (n/a)" << std::endl;
  const std::size_t run = cells.size() - static_cast<std::size_t>(not_run);
  std::cout << "wall time " << static_cast<int>(wall + 0.5) << " s (-j " << jobs << "), " << std::fixed
            << std::setprecision(1) << (wall > 0 ? 60.0 * static_cast<double>(run) / wall : 0.0) << " cells per minute"
            << std::endl;
  std::cout << passed << " passed, " << failed << " failed" << std::endl;
  return failed > 0 ? 1 : 0;
}
