# User story: the flight stack in wall-clock mode, as on the robot. The
# Simbody plant and the five components in one process, but no lockstep: the
# plant paces simulated time at the wall clock (real_time_factor 1) and every
# component runs on its own timer, so a late cycle is late for real. The flight
# controller reports its 200 Hz deadline misses and the latency from the IMU
# sample to the jet command in /controller/status; the mission summary prints
# both. A short mission: the turbines are lit, the flight controller runs 6 s
# of its alpha ramp on the ground, then DISARM, emergency stop, turbines off.
# Run:
#   build/bin/ironflight launch launch_configs/takeoff_wall_clock.yaml
# Expect: "[mission] flight controller: N cycles, 0 deadline misses ...;
# IMU-to-jet-command latency median ~1 ms, p99 ..." (docs/flight_controller_node.md,
# "Loop timing"), "result: OK". Lockstep runs never miss (simulated time waits).
name: takeoff_wall_clock
description: "wall-clock mode (no lockstep, real-time factor 1): deadline misses and IMU-to-command latency"
run:
  duration: 0.0
  use_sim_time: true
components:
  - name: plant
    type: ironflight/Plant
    parameter_files: [params/ironflight_mk3_flight.yaml]
    parameters: {lockstep: false, real_time_factor: 1.0}
  - name: base_estimator
    type: ironflight/BasePoseEstimator
    parameter_files: [params/ironflight_mk3_flight.yaml]
    parameters: {lockstep: false}
  - name: thrust_estimator
    type: ironflight/ThrustEstimator
    parameter_files: [params/ironflight_mk3_flight.yaml]
    parameters: {lockstep: false}
  - name: jet_control
    type: ironflight/JetControl
    parameter_files: [params/ironflight_mk3_flight.yaml]
    parameters: {lockstep: false}
  - name: safety_supervisor
    type: ironflight/SafetySupervisor
    parameter_files: [params/ironflight_mk3_flight.yaml]
    parameters: {lockstep: false, auto_arm: false}
  - name: flight_controller
    type: ironflight/FlightController
    parameter_files: [params/ironflight_mk3_flight.yaml]
    parameters: {lockstep: false, takeoff_duration: 10.0, log_period: 0.0}
lifecycle:
  mode: autostart
  transition_timeout: 30.0
mission:
  steps:
    - {transition: configure, components: [all]}
    - {transition: activate, components: [plant, base_estimator, thrust_estimator, jet_control]}
    - {transition: activate, components: [safety_supervisor]}
    - {safety_command: arm}
    - {wait: jets_lit, timeout: 20}
    - {transition: activate, components: [flight_controller]}
    - {wait: time, timeout: 6}                # 6 s of the 10 s alpha ramp, on the ground
    - {safety_command: disarm}
    - {safety_command: emergency_stop}
    - {wait: jets_off, timeout: 30}
  abort_on: [jets_shutdown, controller_failed, jet_fault, tipped_over]
  progress_period: 1.0
