# launch_configs/takeoff_wall_clock.yaml (wall-clock mode) with a flight
# controller that turns slow as it starts: every cycle takes 8 ms of wall time
# more than its 5 ms period. The supervisor's controller_deadline must land it
# (test_mission_timing). The fault follows the activation at once: on a loaded
# machine a wall-clock controller can miss deadlines of its own, and a LAND
# before the fault would leave the expect step nothing to see.
name: stack_wall_clock_slow_controller
run:
  duration: 0.0
  use_sim_time: true
components:
  - name: plant
    type: ironflight/Plant
    parameter_files: [../../../../launch_configs/params/ironflight_mk3_flight.yaml]
    parameters: {lockstep: false, real_time_factor: 1.0}
  - name: base_estimator
    type: ironflight/BasePoseEstimator
    parameter_files: [../../../../launch_configs/params/ironflight_mk3_flight.yaml]
    parameters: {lockstep: false}
  - name: thrust_estimator
    type: ironflight/ThrustEstimator
    parameter_files: [../../../../launch_configs/params/ironflight_mk3_flight.yaml]
    parameters: {lockstep: false}
  - name: jet_control
    type: ironflight/JetControl
    parameter_files: [../../../../launch_configs/params/ironflight_mk3_flight.yaml]
    parameters: {lockstep: false}
  - name: safety_supervisor
    type: ironflight/SafetySupervisor
    parameter_files: [../../../../launch_configs/params/ironflight_mk3_flight.yaml]
    parameters: {lockstep: false, auto_arm: false}
  - name: flight_controller
    type: ironflight/FlightController
    parameter_files: [../../../../launch_configs/params/ironflight_mk3_flight.yaml]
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
    - {fault: /flight_controller, kind: slow_cycle, magnitude: 0.008}   # every 5 ms cycle takes 8 ms more
    - {expect: land, timeout: 5, rules: [controller_deadline]}
    - {safety_command: disarm}
    - {safety_command: emergency_stop}
    - {wait: jets_off, timeout: 30}
  abort_on: [jets_shutdown, controller_failed, jet_fault, tipped_over]
  progress_period: 1.0
