# A run without a mission, for tools/mission's integration test of an
# interrupted launcher: the plant, jet control and the safety supervisor in
# lockstep, brought up by the lifecycle sequence; the supervisor arms itself
# (auto_arm) and jet control lights the turbines. The test interrupts the
# launcher once they burn: it must shut them down before exiting.
name: jets_autostart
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
      real_time_factor: 1.0
  - name: jet_control
    type: ironflight/JetControl
    parameters: {lockstep: true}
  - name: safety_supervisor
    type: ironflight/SafetySupervisor
    parameters: {lockstep: true, auto_arm: true, rules: tools/mission/test/config/jets_only_rules.yaml}
lifecycle:
  transition_timeout: 30.0
  sequence:
    - {transition: configure, components: [plant, jet_control, safety_supervisor]}
    - {transition: activate, components: [jet_control, safety_supervisor, plant]}
