# Short closed-loop take-off (development and tests): the Simbody plant and
# the five components in one process, lockstep on simulated time. Alpha ramp
# 10 s, climb 0.5 m in 5 s, hover 3 s, descent 5 s, landing ramp 5 s.
#   build/bin/ironflight launch launch_configs/takeoff_hover_short.yaml
name: takeoff_hover_short
description: "closed loop: plant + estimators + jet control + supervisor + MPC, short take-off and hover"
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
    parameters: {auto_arm: true}
  - name: flight_controller
    type: ironflight/FlightController
    parameter_files: [params/ironflight_mk3_flight.yaml]
    parameters:
      takeoff_duration: 10.0
      climb_height: 0.5
      climb_duration: 5.0
      square_side: 0.0
      hover_duration: 3.0
      descent_duration: 5.0
      landing_duration: 5.0
      log_period: 0.25
lifecycle:
  mode: autostart
  transition_timeout: 30.0
  sequence:
    - {transition: configure, components: [plant, base_estimator, thrust_estimator, jet_control, safety_supervisor, flight_controller]}
    # The plant (the lockstep coordinator) last: simulated time starts once every
    # component is active, so each starts at t = 0 and runs repeat bit for bit.
    - {transition: activate, components: [base_estimator, thrust_estimator, jet_control, flight_controller, safety_supervisor, plant]}
