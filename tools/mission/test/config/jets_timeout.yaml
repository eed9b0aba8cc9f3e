# Failing mission for the integration test: the jets are never armed, so
# "wait jets_lit" must time out after 2 simulated seconds.
name: mission_jets_timeout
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
    - {wait: jets_lit, timeout: 2}
    - {safety_command: disarm}
    - {wait: jets_off, timeout: 30}
  abort_on: [jets_shutdown, jet_fault]
  progress_period: 0.5
