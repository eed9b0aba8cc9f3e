# The flight stack of launch_configs/takeoff_wall_clock.yaml in lockstep (the
# shared params file's set-up), its turbines lit and the flight controller
# ramping alpha (takeoff_duration 10 s, then the climb), while test_hostile_input
# publishes hostile samples on every topic the components subscribe to. The
# mission waits for the supervisor's non_finite_input shutdown that the test's
# last phase (NaN on /imu) must cause, then turns the turbines off.
name: stack_under_attack
run:
  duration: 0.0
  use_sim_time: true
components:
  - name: plant
    type: ironflight/Plant
    parameter_files: [../../../launch_configs/params/ironflight_mk3_flight.yaml]
  - name: base_estimator
    type: ironflight/BasePoseEstimator
    parameter_files: [../../../launch_configs/params/ironflight_mk3_flight.yaml]
  - name: thrust_estimator
    type: ironflight/ThrustEstimator
    parameter_files: [../../../launch_configs/params/ironflight_mk3_flight.yaml]
  - name: jet_control
    type: ironflight/JetControl
    parameter_files: [../../../launch_configs/params/ironflight_mk3_flight.yaml]
  - name: safety_supervisor
    type: ironflight/SafetySupervisor
    parameter_files: [../../../launch_configs/params/ironflight_mk3_flight.yaml]
    parameters: {auto_arm: false}
  - name: flight_controller
    type: ironflight/FlightController
    parameter_files: [../../../launch_configs/params/ironflight_mk3_flight.yaml]
    parameters: {takeoff_duration: 10.0, log_period: 0.0}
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
    # test_hostile_input attacks here; its last phase (NaN on /imu) must make the supervisor shut the jets down.
    - {expect: jets_shutdown, timeout: 120, rules: [non_finite_input]}
    - {safety_command: disarm}
    - {safety_command: emergency_stop}
    - {wait: jets_off, timeout: 30}
  abort_on: [controller_failed, jet_fault, tipped_over]
  progress_period: 1.0
