# The flight stack's setup for our own model (models/ironflight-mk3), shared by
# the take-off and fault launch configs: a ROS 2 parameter file, included by a
# component's `parameter_files:` (docs/launch.md); a launch config's inline
# `parameters:` override these values. Lockstep on simulated time: the plant
# waits every tick for the five components listed in lockstep_participants.
/plant:
  ros__parameters:
    seed: 1
    tick: 0.001
    lockstep: true
    lockstep_participants: [/base_estimator, /thrust_estimator, /jet_control, /safety_supervisor, /flight_controller]
    real_time_factor: 0.0          # as fast as the CPU allows (1.0: paced to the wall clock)
# Sensor placement and noise of models/ironflight-mk3 (URDF frames at the
# plant's initial pose, plant.yaml noise with the vibration part at hover
# thrust ~650 N; same derivation as tests/estimation_closed_loop).
/base_estimator:
  ros__parameters:
    lockstep: true
    imu_in_base: {position: [0.0, 0.0, 0.02], orientation: [0.0, 0.0, 0.0, 1.0]}
    camera_in_base: {position: [0.09, 0.0, 0.64], orientation: [0.0, 0.0, 0.0, 1.0]}
    gravity_world: [0.0, 0.0, -9.81]
    gyro_noise_density: 4.25e-4
    accel_noise_density: 7.5e-3
    nominal_imu_rate_hz: 400.0
    camera_position_std: 0.002
    camera_orientation_std: 0.002
    camera_linear_velocity_std: 0.01
    camera_angular_velocity_std: 0.005
    ahrs_tilt_std: 0.01
    fusion_delay: 0.02
/thrust_estimator:
  ros__parameters:
    lockstep: true
    jet_axis_sensor: [0.0, 0.0, -1.0]
    # FT sensor orientations: from /joint_states and the model (defaults: model, ft_frames)
    turbine_masses: [2.115, 2.115, 2.485, 2.485]
    force_std: 3.0   # [N] FT noise in flight (docs/estimator_components.md: 1.6 left 1 % of the arm-jet samples gated)
    vibration_std_per_newton: 0.0
    rpm_std: 0.2
/jet_control:
  ros__parameters:
    lockstep: true
/safety_supervisor:
  ros__parameters:
    lockstep: true
/flight_controller:
  ros__parameters:
    lockstep: true
