# Nominal robustness (docs/campaigns.md): 200 short flights of
# launch_configs/campaign_hover_short.yaml, a Latin hypercube over the plant's
# noise seed, steady wind and gusts, a payload on the chest and the links'
# inertia, each jet's thrust gain and spool time constant, sensor noise and
# camera latency. The controller and estimators keep their nominal model.
# Run:
#   build/bin/ironflight campaign run launch_configs/campaigns/robustness.yaml -j 2
name: robustness
description: "200 nominal flights: wind, mass, inertia, jet spread, sensor noise, camera latency"
base: ../campaign_hover_short.yaml
timeout: 900
samples: {count: 200, method: latin_hypercube, seed: 24}
parameters:
  seed: {min: 1, max: 1000000}
  wind.steady_force_x: {min: -5.0, max: 5.0}       # [N] world x
  wind.steady_force_y: {min: -5.0, max: 5.0}       # [N] world y
  wind.gust_std: {min: 0.0, max: 3.0}              # [N] per axis (Gauss-Markov, plant.yaml's time constant)
  robot.mass_offset: {min: -0.5, max: 1.5}         # [kg] at the chest's centre of mass
  robot.inertia_scale: {min: 0.95, max: 1.05}      # every link's inertia
  jet_0.thrust_gain: {min: 0.97, max: 1.03}
  jet_1.thrust_gain: {min: 0.97, max: 1.03}
  jet_2.thrust_gain: {min: 0.97, max: 1.03}
  jet_3.thrust_gain: {min: 0.97, max: 1.03}
  jet_0.time_constant_scale: {min: 1.0, max: 1.2}  # spool dynamics slower by this factor
  jet_1.time_constant_scale: {min: 1.0, max: 1.2}
  jet_2.time_constant_scale: {min: 1.0, max: 1.2}
  jet_3.time_constant_scale: {min: 1.0, max: 1.2}
  sensors.noise_scale: {min: 0.5, max: 1.5}        # every sensor noise figure of plant.yaml
  sensors.camera_latency: {min: 0.005, max: 0.02}  # [s] (plant.yaml: 0.01)
figures:
  - tracking.com_rmse_m.x
  - tracking.com_rmse_m.y
  - tracking.com_rmse_m.z
  - tracking.com_max_error_m.x
  - tracking.com_max_error_m.y
  - tracking.com_max_error_m.z
  - tracking.max_attitude_error_deg
  - estimation.base_position_rmse_m
  - estimation.base_orientation_max_error_deg
  - flight.max_com_z_m
  - controller.deadline_misses
  - safety_events.count
