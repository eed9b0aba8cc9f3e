# Multi-rate LPV MPC of the flight controller (ironflight::flight_control).
# Every key is optional; see mpc_parameters.hpp for meanings and units.
jets_file: models/ironflight-mk3/jets.yaml
horizon:
  fine_steps: 7          # warped steps, growing from first_step, summing to fine_duration
  first_step: 0.005      # [s]
  fine_duration: 0.1     # [s]
  coarse_steps: 10
  coarse_step: 0.1       # [s]
  throttle_period: 0.1   # [s] jet control applies throttles at 10 Hz
  mpc_period: 0.005      # [s] 200 Hz
  joint_control_nodes: 10  # joints move over the first 10 nodes (0.4 s), held after; 0 = all
joints:                  # order: l_shoulder_pitch/roll/yaw, l_elbow, r_...
  position_min: [-1.5, -0.1, -0.8, 0.1, -1.5, -0.1, -0.8, 0.1]
  position_max: [ 0.5,  1.5,  0.8, 1.6,  0.5,  1.5,  0.8, 1.6]
  velocity_max: 1.0      # [rad/s]
  max_increment: 0.0     # [rad] per step, 0 = only the rate limit
  limit_tolerance: 0.02  # [rad]
  posture: [0.1, 0.15, 0.0, 0.1, 0.1, 0.15, 0.0, 0.1]   # the hover arm pose of models/ironflight-mk3/plant.yaml (arm jets vertical, 59 % of the weight on them)
throttle_min: 0.0
throttle_max: 100.0
weights:                 # cost ½ Σ w e² per node
  com_position: [1000, 1000, 1000]
  linear_momentum: 0.05
  rpy: [1000, 1000, 200]
  angular_momentum: 5.0
  com_error_integral: [3000, 3000, 3000]
  rpy_error_integral: 10
  thrust_rate: 0.0
  joint_increment: 800   # 200 let estimate noise swing the hover arms (~0.3 rad in 0.25 s) and their reaction yawed the base: largest attitude error 2.2-2.7 deg, 1.1-1.4 with 800 (docs/flight_controller.md)
  joint_posture: 5.0     # weak pull to the hover pose: the arms may move in flight (50 kept them put and the arm jets saturated in hover on the plant)
  throttle_smoothness: 0.05
  thrust_slack_linear: 1000
  thrust_slack_quadratic: 1000
gravity: 9.81
com_integral_limit: 2.0
rpy_integral_limit: 0.3
fallback_max_duration: 0.1   # [s]
max_abs_pitch: 1.2           # [rad]
grounded_below_alpha: 0.3    # nodes with alpha below this are grounded (the feet carry most of the weight): arms walk to the posture, no CoM xy cost; 0 = never
grounded_posture_rate: 0.1    # [rad/s] there the arms walk to the posture (jets vertical) instead of staying where the flight left them; 0 = hold still
qp:
  max_iterations: 50
  eps_abs: 1.0e-6
  eps_rel: 1.0e-8   # 1e-6 left 30 of 18408 cycles of a recorded mission above a residual of 1e-6 (1 with 1e-8), at the same median: most cycles are exact active-set solutions (bench_mpc, docs/flight_controller.md)
  warm_start_active_set: true   # first try the warm start's active set (one factorisation when it still holds; docs/qp.md): bench_mpc median 2.7 -> 0.5 ms
