# Short closed-loop take-off (development and tests): the Simbody plant and
# the five components in one process, lockstep on simulated time. Alpha ramp
# 10 s, climb 0.5 m in 5 s, hover 3 s, descent 5 s, landing ramp 5 s.
#   build/bin/ironflight launch launch_configs/takeoff_hover_short.yaml
name: takeoff_hover_short
description: "closed loop: plant + estimators + jet control + supervisor + MPC, short take-off and hover"
run:
  duration: 0.0
  use_sim_time: true
components:
  - name: plant
    type: ironflight/Plant
    parameters:
      seed: 1
      tick: 0.001
      lockstep: true
      lockstep_participants: [/base_estimator, /thrust_estimator, /jet_control, /safety_supervisor, /flight_controller]
      real_time_factor: 0.0
  # Sensor placement and noise of models/ironflight-mk3 (URDF frames at the
  # plant's initial pose, plant.yaml noise with the vibration part at hover
  # thrust ~650 N; same derivation as tests/estimation_closed_loop).
  - name: base_estimator
    type: ironflight/BasePoseEstimator
    parameters:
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
  - name: thrust_estimator
    type: ironflight/ThrustEstimator
    parameters:
      lockstep: true
      jet_axis_sensor: [0.0, 0.0, -1.0]
      # FT sensor orientations: from /joint_states and the model (defaults: model, ft_frames)
      turbine_masses: [2.115, 2.115, 2.485, 2.485]
      force_std: 3.0   # [N] FT noise in flight (docs/estimator_components.md: 1.6 left 1 % of the arm-jet samples gated)
      vibration_std_per_newton: 0.0
      rpm_std: 0.2
  - name: jet_control
    type: ironflight/JetControl
    parameters: {lockstep: true}
  - name: safety_supervisor
    type: ironflight/SafetySupervisor
    parameters: {lockstep: true, auto_arm: true}
  - name: flight_controller
    type: ironflight/FlightController
    parameters:
      lockstep: true
      takeoff_duration: 10.0
      climb_height: 0.5
      climb_duration: 5.0
      square_side: 0.0
      hover_duration: 3.0
      descent_duration: 5.0
      landing_duration: 5.0
      log_period: 0.25
lifecycle:
  mode: autostart
  transition_timeout: 30.0
  sequence:
    - {transition: configure, components: [plant, base_estimator, thrust_estimator, jet_control, safety_supervisor, flight_controller]}
    - {transition: activate, components: [plant, base_estimator, thrust_estimator, jet_control, flight_controller, safety_supervisor]}
