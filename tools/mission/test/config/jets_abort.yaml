# Aborted mission for the integration test: the jets are lit, then jet control
# is deactivated while armed; the supervisor's node_inactive rule demands
# jets_shutdown, which abort_on turns into a failed mission during the pause.
name: mission_jets_abort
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
    - {transition: deactivate, components: [jet_control]}
    - {wait: time, timeout: 5}
  abort_on: [jets_shutdown, jet_fault]
  progress_period: 0.5
