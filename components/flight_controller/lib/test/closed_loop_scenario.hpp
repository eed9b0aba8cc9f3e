// Closed-loop scenario shared by test_closed_loop and bench_mpc: the MPC at
// 200 Hz on PointMassSim, driven by the ReferenceGenerator (take-off with the
// alpha ramp, climb, optional square, hover).
#pragma once

#include "ironflight/flight_control/multi_rate_mpc.hpp"
#include "ironflight/flight_control/reference_generator.hpp"
#include "point_mass_sim.hpp"

#include <algorithm>
#include <ctime>
#include <functional>
#include <string>
#include <vector>

namespace ironflight::flight_control::testing {

struct ClosedLoopLog {
  std::vector<double> time, cycle_wall_s, cycle_cpu_s, qp_solve_s;
  std::vector<int> iterations, factorizations, kkt_solves;
  std::vector<double> qp_residual;  // max(primal, dual) of each solve
  std::vector<Eigen::Vector3d> com, com_reference;
  std::vector<FlightPhase> phase;
  std::vector<MpcStatus> status;
  std::vector<double> max_throttle, min_throttle, max_joint_abs;
  int not_ok = 0;
  std::vector<std::string> not_ok_messages;  // "t=<time>: <message>"

  // One MPC cycle at time t: its timing, QP figures and status (the
  // scenario adds com, phase and the command extremes itself).
  void addCycle(double t, const MpcOutput& o, double cpu_s) {
    time.push_back(t);
    cycle_wall_s.push_back(o.cycle_time_s);
    cycle_cpu_s.push_back(cpu_s);
    qp_solve_s.push_back(o.qp_solve_time_s);
    iterations.push_back(o.qp_iterations);
    factorizations.push_back(o.qp_factorizations);
    kkt_solves.push_back(o.qp_kkt_solves);
    qp_residual.push_back(std::max(o.qp_primal_residual, o.qp_dual_residual));
    status.push_back(o.status);
    if (o.status != MpcStatus::Ok) {
      ++not_ok;
      not_ok_messages.push_back("t=" + std::to_string(t) + ": " + o.message);
    }
  }
};

inline double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

inline ReferenceParameters shortMission() {
  ReferenceParameters r;
  r.takeoff_duration = 3.0;
  r.climb_height = 1.0;
  r.climb_duration = 4.0;
  r.square_side = 0.0;
  r.hover_duration = 3.0;
  return r;
}

// Runs `cycles` MPC cycles (or until the mission's descent starts if cycles < 0).
// after_cycle (optional) sees the MPC after every advance() (bench_mpc
// --write-qps writes its QP there), outside the timed part.
inline ClosedLoopLog runClosedLoop(const MpcParameters& mpc_parameters, const ReferenceParameters& mission,
                                   int cycles = -1, const std::function<void(const MultiRateMpc&)>& after_cycle = {}) {
  PointMassSim sim(mpc_parameters.jets);
  MultiRateMpc mpc;
  mpc.initialize(mpc_parameters);
  ReferenceGenerator reference;
  reference.initialize(mission);
  reference.start(sim.time, sim.com, sim.rpy);
  const double period = mpc_parameters.horizon.mpc_period;
  const double end = reference.phaseStart(FlightPhase::Descent);
  ClosedLoopLog log;
  for (int c = 0; cycles < 0 ? sim.time < end - 1e-9 : c < cycles; ++c) {
    MpcInput in = sim.mpcInput();
    in.reference = reference.sample(sim.time, mpc.horizonNodeTimes());
    const double cpu0 = threadCpuSeconds();
    mpc.setInput(in);
    mpc.advance();
    const double cpu = threadCpuSeconds() - cpu0;
    if (after_cycle) after_cycle(mpc);
    const MpcOutput& out = mpc.getOutput();
    log.addCycle(sim.time, out, cpu);
    log.com.push_back(sim.com);
    log.com_reference.push_back(in.reference[0].com_position);
    log.phase.push_back(reference.phase(sim.time));
    log.max_throttle.push_back(out.throttle_setpoints.maxCoeff());
    log.min_throttle.push_back(out.throttle_setpoints.minCoeff());
    log.max_joint_abs.push_back(out.joint_position_references.cwiseAbs().maxCoeff());
    sim.step(period, out.joint_position_references, out.throttle_setpoints);
  }
  return log;
}

}  // namespace ironflight::flight_control::testing
