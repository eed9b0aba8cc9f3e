# The plant alone (open loop, as launch_configs/plant_hover_open_loop.yaml) and
# example/AltitudeFilter beside it, from the plugin this project builds.
#   IRONFLIGHT_PLUGIN_PATH=build ironflight launch launch/altitude_filter.yaml
#   (another shell) ironflight topic echo /altitude
name: altitude_filter
description: "Simbody plant and an out-of-tree low-pass altitude filter"
run:
  duration: 3.0
plugins:
  - altitude_filter            # libaltitude_filter.so on $IRONFLIGHT_PLUGIN_PATH (or a path)
components:
  - name: plant
    type: ironflight/Plant
    parameters:
      model: models/ironflight-mk3/ironflight_mk3.urdf     # the install's share/ironflight/models
      plant_config: models/ironflight-mk3/plant.yaml
      seed: 1
      tick: 0.001
      lockstep: true
      lockstep_participants: []
      real_time_factor: 1.0
      ground_truth_rate: 100.0
      faults:
        - "wind:gust_x:1.0:0.5:40"
  - name: altitude_filter
    type: example/AltitudeFilter
    parameters:
      time_constant: 0.1
lifecycle:
  mode: autostart
  transition_timeout: 20.0
  sequence:
    - {transition: configure, components: [altitude_filter, plant]}
    - {transition: activate, components: [altitude_filter, plant]}
