# The plant alone, open loop: ironflight/Plant is the lockstep coordinator with
# no participants, so it publishes /clock every 1 ms tick without waiting for
# anyone, paced at real time. Nothing commands the jets or joints: the robot
# stands on the ground in its hover arm pose, slack crane rope above it, and a
# scheduled wind gust pushes it at t = 1 s (see /ground_truth/contact/*).
# Topics and parameters: docs/plant_node.md.
#   build/bin/ironflight launch launch_configs/plant_hover_open_loop.yaml --duration 3
#   (another shell) build/bin/ironflight topic echo /ground_truth/base
name: plant_hover_open_loop
description: "Simbody plant alone: /clock, sensors and ground truth, no controller"
run:
  duration: 10.0
components:
  - name: plant
    type: ironflight/Plant
    parameters:
      model: models/ironflight-mk3/ironflight_mk3.urdf
      plant_config: models/ironflight-mk3/plant.yaml
      seed: 1
      tick: 0.001                  # [s] /clock period
      lockstep: true
      lockstep_participants: []    # e.g. ["/flight_controller", "/base_estimator"]
      real_time_factor: 1.0        # 0 = as fast as possible
      ground_truth_rate: 1000.0    # [Hz]
      faults:                      # "target:kind:start[:duration[:magnitude]]" or a map
        - "wind:gust_x:1.0:0.5:40"  # 40 N along world +x for 0.5 s
        - {target: camera, kind: intermittent, start: 2.0, duration: 0.5, magnitude: 0.3}
lifecycle:
  mode: autostart
  transition_timeout: 20.0
