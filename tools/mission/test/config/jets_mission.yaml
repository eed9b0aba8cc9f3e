# Tiny mission for tools/mission's integration test: the plant, jet control
# and the safety supervisor in lockstep (no estimators, no flight controller):
# configure, activate, ARM, wait for the turbines lit, DISARM (idle), emergency
# stop (the supervisor's jets_shutdown stops them), wait for them off.
name: mission_jets_only
run:
  use_sim_time: true
components:
  - name: plant
    type: ironflight/Plant
    parameters:
      seed: 1
      tick: 0.001
      lockstep: true
      lockstep_participants: [/jet_control, /safety_supervisor]
      real_time_factor: 0.0
  - name: jet_control
    type: ironflight/JetControl
    parameters: {lockstep: true}
  - name: safety_supervisor
    type: ironflight/SafetySupervisor
    parameters: {lockstep: true, auto_arm: false, rules: tools/mission/test/config/jets_only_rules.yaml}
lifecycle:
  transition_timeout: 30.0
mission:
  steps:
    - {transition: configure, components: [all]}
    - {transition: activate, components: [plant, jet_control]}
    - {transition: activate, components: [safety_supervisor]}
    - {safety_command: arm}
    - {wait: jets_lit, timeout: 20}
    - {safety_command: disarm}            # jets back to idle (jet control does not stop them on disarm)
    - {safety_command: emergency_stop}    # supervisor JETS_SHUTDOWN: jet control stops the turbines
    - {wait: jets_off, timeout: 30}
  abort_on: [jets_shutdown, jet_fault]
  progress_period: 0.5
