# The default mission (takeoff_square.yaml, same components, parameters and
# mission) flown on a secured graph: DDS-Security with the builtin PKI-DH,
# Access-Permissions and AES-GCM-GMAC plugins (docs/security.md). The stack's
# participant (and the recorder's) authenticates as enclave /ironflight; a
# participant without keys of this keystore sees none of it. Make the keystore and the enclaves from the policy of this file, then fly:
#   build/bin/ironflight security generate_policy launch_configs/takeoff_square_secure.yaml \
#       --output keystores/takeoff_square_secure_policy.xml --keystore keystores/ironflight
#   build/bin/ironflight launch launch_configs/takeoff_square_secure.yaml [--summary FILE]
# Strategy Enforce: without the keystore it refuses to start, naming what is missing.
name: takeoff_square_secure
description: "secured closed loop mission: take-off, 1 m climb, 0.5 m square, hover, descent, landing (mission runner)"
security:
  keystore: "$(env IRONFLIGHT_KEYSTORE keystores/ironflight)"
  strategy: Enforce
  enclave: /ironflight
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
