# Multi-rate LPV MPC for the real iRonCub-Mk3 URDF (flight controller
# `mpc_config` in launch_configs/takeoff_hover_real_urdf.yaml): the default
# components/flight_controller/lib/config/mpc.yaml (`base`, loaded first) with
# this model's joint limits and hover posture; keys and units:
# docs/flight_controller.md. The default's joint_increment weight (800) serves
# this model as well: test_closed_loop_real_urdf's largest attitude error was
# 1.37 deg with it and 1.24 deg with the 200 used until 2026-12-18.
base: ../../components/flight_controller/lib/config/mpc.yaml   # relative to this file
joints:                  # order: l_shoulder_pitch/roll/yaw, l_elbow, r_...
  # The URDF's limits (pitch [-3.05, 0.35], roll [0.21, 2.84], yaw [-0.87, 1.40],
  # elbow [-0.05, 1.31]) less a margin of more than limit_tolerance.
  position_min: [-1.5, 0.24, -0.8, 0.0,  -1.5, 0.24, -0.8, 0.0]
  position_max: [ 0.32, 1.5,  1.37, 1.28,  0.32, 1.5,  1.37, 1.28]
  # Hover pose of this URDF (models/ironcub-mk3/plant.yaml initial pose): arm
  # jets vertical, thrust 170 N per arm jet and 158 N per chest jet balance the
  # 65.95 kg about the CoM with the base level.
  posture: [0.175, 0.36, 1.3, 0.45, 0.175, 0.36, 1.3, 0.45]
