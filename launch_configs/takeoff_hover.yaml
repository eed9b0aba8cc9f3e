# User story: take-off and hover, no square. The default mission's graph and
# sequence (launch_configs/takeoff_square.yaml: the Simbody plant and the five
# components in one process, lockstep on simulated time, driven by the mission
# runner, docs/mission.md) with a flight of: alpha ramp 25 s, climb 1 m in 10 s,
# hover 20 s in place, descent 10 s, landing ramp 5 s; then DISARM, emergency
# stop, turbines off.
# Run:
#   build/bin/ironflight launch launch_configs/takeoff_hover.yaml [--summary FILE] [--record]
#   (or IRONFLIGHT_LAUNCH=launch_configs/takeoff_hover.yaml bash scripts/run.sh)
# Expect: a progress line per second (phase takeoff, climb, hover, descent,
# landing, landed), then "result: OK" and exit code 0, with max CoM z about
# +1 m (the 1 m climb).
name: takeoff_hover
description: "closed loop mission: take-off, 1 m climb, 20 s hover, descent, landing (mission runner)"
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
      square_side: 0.0          # no square
      hover_duration: 20.0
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
