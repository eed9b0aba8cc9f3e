# Multi-rate LPV MPC for the real iRonCub-Mk3 URDF (flight controller
# `mpc_config` in launch_configs/takeoff_hover_real_urdf.yaml). The default
# components/flight_controller/lib/config/mpc.yaml with this model's joint
# limits and hover posture; keys and units: docs/flight_controller.md.
jets_file: ../ironflight-mk3/jets.yaml   # the P250 model (jets.ini has the same coefficients)
horizon:
  fine_steps: 7
  first_step: 0.005
  fine_duration: 0.1
  coarse_steps: 10
  coarse_step: 0.1
  throttle_period: 0.1
  mpc_period: 0.005
  joint_control_nodes: 10
joints:                  # order: l_shoulder_pitch/roll/yaw, l_elbow, r_...
  # The URDF's limits (pitch [-3.05, 0.35], roll [0.21, 2.84], yaw [-0.87, 1.40],
  # elbow [-0.05, 1.31]) less a margin of more than limit_tolerance.
  position_min: [-1.5, 0.24, -0.8, 0.0,  -1.5, 0.24, -0.8, 0.0]
  position_max: [ 0.32, 1.5,  1.37, 1.28,  0.32, 1.5,  1.37, 1.28]
  velocity_max: 1.0      # [rad/s]
  max_increment: 0.0
  limit_tolerance: 0.02  # [rad]
  # Hover pose of this URDF (models/ironcub-mk3/plant.yaml initial pose): arm
  # jets vertical, thrust 170 N per arm jet and 158 N per chest jet balance the
  # 65.95 kg about the CoM with the base level.
  posture: [0.175, 0.36, 1.3, 0.45, 0.175, 0.36, 1.3, 0.45]
throttle_min: 0.0
throttle_max: 100.0
weights:
  com_position: [1000, 1000, 1000]
  linear_momentum: 0.05
  rpy: [1000, 1000, 200]
  angular_momentum: 5.0
  com_error_integral: [3000, 3000, 3000]
  rpy_error_integral: 10
  thrust_rate: 0.0
  joint_increment: 200
  joint_posture: 5.0
  throttle_smoothness: 0.05
  thrust_slack_linear: 1000
  thrust_slack_quadratic: 1000
gravity: 9.81
com_integral_limit: 2.0
rpy_integral_limit: 0.3
fallback_max_duration: 0.1
max_abs_pitch: 1.2
grounded_below_alpha: 0.3   # as the default mpc.yaml (docs/flight_controller.md, "Landing, second look")
grounded_posture_rate: 0.1   # [rad/s] as the default mpc.yaml: grounded, the arms walk to the posture
qp:
  max_iterations: 50
  eps_abs: 1.0e-6
  eps_rel: 1.0e-6
