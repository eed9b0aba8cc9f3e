# User story: operator manual take-off. The take-off + hover graph of
# launch_configs/takeoff_hover.yaml (the Simbody plant and the five components in
# one process, lockstep on simulated time), but nothing moves by itself:
# lifecycle.mode manual, no mission. A person commands each transition with the
# project's CLI (or `ros2 lifecycle set`), in the order of the default mission;
# walkthrough in docs/operator.md ("Manual take-off"). Two differences from
# takeoff_hover.yaml: the supervisor has auto_arm (activating it arms the jets,
# as the mission's ARM command does; the CLI has no safety-command verb) and the
# plant paces simulated time at wall speed at most (real_time_factor 1).
# Run:
#   build/bin/ironflight launch launch_configs/takeoff_operator.yaml
#   # other terminal, same ROS_DOMAIN_ID:
#   build/bin/ironflight lifecycle set /plant configure        # ... every node, then:
#   build/bin/ironflight lifecycle set /plant activate         # simulated time starts
#   build/bin/ironflight lifecycle set /base_estimator activate   # and /thrust_estimator
#   build/bin/ironflight lifecycle set /safety_supervisor activate  # armed (auto_arm)
#   build/bin/ironflight lifecycle set /jet_control activate     # after the supervisor: the turbines start
#   build/bin/ironflight lifecycle set /flight_controller activate  # alpha ramp, lift-off, climb, hover, landing
# Expect: the launcher prints one "ironflight lifecycle set <node> configure" line
# per node and waits; each `lifecycle set` prints "Transitioning successful"; after
# jet control's activation /jets/telemetry goes STARTING then IDLE x4; after the
# flight controller's, /flight/reference runs through the phases to landed. Ctrl-C
# on the launcher brings every node down. Jet control activated long before the
# supervisor latches a dead-man shutdown (docs/operator.md).
name: takeoff_operator
description: "operator manual take-off: the take-off + hover graph waiting for a person to command each transition"
run:
  duration: 0.0
  use_sim_time: true
components:
  - name: plant
    type: ironflight/Plant
    parameter_files: [params/ironflight_mk3_flight.yaml]
    parameters: {real_time_factor: 1.0}  # simulated time at wall speed at most: the operator types between transitions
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
    parameters: {auto_arm: true}  # activating the supervisor arms the jets (no ARM command needed)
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
  mode: manual                # every transition is the operator's (as --manual)
  transition_timeout: 30.0
