# User story: the default mission (launch_configs/takeoff_square.yaml, same
# components, parameters and mission steps) with one process per component:
# six child processes, lockstep on simulated time across processes over DDS
# (loopback UDP and shared memory), the lifecycle manager and the mission runner
# in the launcher's process (docs/launch.md, "Process layouts with the take-off
# mission"; docs/architecture.md, "Processes"; docs/mission.md).
# Run:
#   build/bin/ironflight launch launch_configs/takeoff_square_multiprocess.yaml [--summary FILE]
# Expect: "[launch] started process '<name>' (pid N)" six times, then the same
# progress and summary as takeoff_square.yaml ("result: OK", exit code 0):
# the mission runner is in the lockstep, so every step lands at the same
# simulated tick as in takeoff_square.yaml.
name: takeoff_square_multiprocess
description: "the default mission with one process per component (mission runner and lifecycle manager in the launcher)"
run:
  duration: 0.0
  use_sim_time: true
components:
  - name: plant
    type: ironflight/Plant
    parameter_files: [params/ironflight_mk3_flight.yaml]
  - name: base_estimator
    type: ironflight/BasePoseEstimator
    parameter_files: [params/ironflight_mk3_flight.yaml]
  - name: thrust_estimator
    type: ironflight/ThrustEstimator
    parameter_files: [params/ironflight_mk3_flight.yaml]
  - name: jet_control
    type: ironflight/JetControl
    parameter_files: [params/ironflight_mk3_flight.yaml]
  - name: safety_supervisor
    type: ironflight/SafetySupervisor
    parameter_files: [params/ironflight_mk3_flight.yaml]
    parameters: {auto_arm: false}  # the mission arms it
  - name: flight_controller
    type: ironflight/FlightController
    parameter_files: [params/ironflight_mk3_flight.yaml]
    parameters:
      takeoff_duration: 25.0
      climb_height: 1.0
      climb_duration: 10.0
      square_side: 0.5
      square_leg_duration: 8.0
      hover_duration: 10.0
      descent_duration: 10.0
      landing_duration: 5.0     # a slow ramp leaves the robot long at alpha 0.7-0.95, where the feet carry too little to hold a torque imbalance: it tipped over at alpha 0.85 in a 25 s ramp
      log_period: 0.0
# One child process per component (`ironflight launch FILE --process NAME`);
# the launcher's own process keeps the lifecycle manager and the mission runner.
processes:
  - {name: plant, components: [plant]}
  - {name: base_estimator, components: [base_estimator]}
  - {name: thrust_estimator, components: [thrust_estimator]}
  - {name: jet_control, components: [jet_control]}
  - {name: safety_supervisor, components: [safety_supervisor]}
  - {name: flight_controller, components: [flight_controller]}
lifecycle:
  mode: autostart
  transition_timeout: 30.0
# The mission runner (docs/mission.md) drives the lifecycle instead of lifecycle.sequence.
mission:
  steps:
    - {transition: configure, components: [all]}
    - {transition: activate, components: [plant, base_estimator, thrust_estimator, jet_control]}
    - {transition: activate, components: [safety_supervisor]}
    - {safety_command: arm}
    - {wait: jets_lit, timeout: 20}          # every turbine IDLE or RUNNING (simulated s)
    - {transition: activate, components: [flight_controller]}
    - {wait: landed, timeout: 200}            # /flight/reference phase PHASE_LANDED
    - {safety_command: disarm}                # jets back to idle (disarming does not stop them, docs/jet_control.md)
    - {safety_command: emergency_stop}        # supervisor JETS_SHUTDOWN: jet control stops the turbines
    - {wait: jets_off, timeout: 30}
  abort_on: [jets_shutdown, controller_failed, jet_fault, tipped_over]
  progress_period: 1.0                        # wall seconds between progress lines
