# Real-URDF variant (issue 7): take-off and hover of the real iRonCub-Mk3
# model (ami-iit/ironcub-models, BSD-3), which the project does not ship. The
# URDF is read from $IRONFLIGHT_SHARED_DIR/models/ironcub-mk3/model.urdf,
# else ../shared/models/ironcub-mk3/model.urdf (beside the repository; a
# relative path is tried from the working directory, then from
# $IRONFLIGHT_SOURCE_DIR): `$(env NAME DEFAULT)` in a parameter value is the
# environment variable or DEFAULT (docs/launch.md, "Environment in parameter
# values"). Our own configuration for that model is in models/ironcub-mk3/
# (plant.yaml: frames, locked legs/torso/neck, hover arm pose; mpc.yaml: arm
# limits and posture). The turbines are our P250 model
# (models/ironflight-mk3/jets.yaml: jets.ini's kerosene coefficients,
# T_min/T_max and rpm fit are the same numbers).
# The default mission's graph and steps (takeoff_hover.yaml: plant + five
# components, one process, lockstep on simulated time, mission runner) with a
# flight of: alpha ramp 25 s, climb 0.5 m in 5 s, hover 10 s, descent 5 s,
# landing ramp 5 s; then DISARM, emergency stop, turbines off.
#   build/bin/ironflight launch launch_configs/takeoff_hover_real_urdf.yaml [--summary FILE]
# (from the repository root; or IRONFLIGHT_SHARED_DIR=/path/to/shared ...).
# The ctest test test_closed_loop_real_urdf flies it with a 10 s ramp.
# Expect: a progress line per second (takeoff, climb, hover, descent, landing,
# landed), then "result: OK". The flight controller's input_timeout 0.4 (below)
# is what lets it land: with the default 0.05 s it tips over in the landing
# ramp ("FAILED: abort: tipped over"). Figures and commands:
# docs/flight_controller.md, "Flying the real iRonCub-Mk3 URDF".
name: takeoff_hover_real_urdf
description: "closed loop on the real iRonCub-Mk3 URDF: take-off, 0.5 m climb, hover, descent, landing"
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
      plant_config: models/ironcub-mk3/plant.yaml
      model: "$(env IRONFLIGHT_SHARED_DIR ../shared)/models/ironcub-mk3/model.urdf"
  # Sensor placement of the real URDF at the plant's initial pose (torso and
  # neck locked at 0): IMU = root_link; camera = realsense_imu, at
  # (0.1747, 0.0087, 0.2452) m in root_link, turned by the URDF's
  # q = (0.2706, -0.2706, -0.6533, 0.6533) (x, y, z, w). Noise as
  # takeoff_hover_short.yaml (same plant sensor settings).
  - name: base_estimator
    type: ironflight/BasePoseEstimator
    parameters:
      lockstep: true
      imu_in_base: {position: [0.0, 0.0, 0.0], orientation: [0.0, 0.0, 0.0, 1.0]}
      camera_in_base: {position: [0.17474, 0.0087498, 0.245236], orientation: [0.270598, -0.270598, -0.653281, 0.653281]}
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
      model: "$(env IRONFLIGHT_SHARED_DIR ../shared)/models/ironcub-mk3/model.urdf"
      # The URDF has jet FT sensors on the chest jets only (l_jet_ft, r_jet_ft,
      # thrust along their -z); the plant measures the arm jets at the jet
      # frame (models/ironcub-mk3/plant.yaml), -z the thrust axis as well.
      # The plant's locked joints (models/ironcub-mk3/plant.yaml), absent from /joint_states.
      locked_joints: ["l_hip_*", "r_hip_*", "l_knee", "r_knee", "l_ankle_*", "r_ankle_*", "torso_*", "neck_*"]
      ft_frames: [l_arm_jet_turbine, r_arm_jet_turbine, l_jet_ft, r_jet_ft]
      turbine_links: [l_arm_jet_turbine, r_arm_jet_turbine, chest_l_jet_turbine, chest_r_jet_turbine]
      jet_axis_sensor: [0.0, 0.0, -1.0]
      turbine_masses: [2.115, 2.115, 2.485121, 2.485121]   # the URDF's turbine link masses
      force_std: 3.0
      vibration_std_per_newton: 0.0
      rpm_std: 0.2
  - name: jet_control
    type: ironflight/JetControl
    parameters: {lockstep: true}
  - name: safety_supervisor
    type: ironflight/SafetySupervisor
    parameters: {lockstep: true, auto_arm: false}  # the mission arms it
  - name: flight_controller
    type: ironflight/FlightController
    parameters:
      lockstep: true
      model: "$(env IRONFLIGHT_SHARED_DIR ../shared)/models/ironcub-mk3/model.urdf"
      mpc_config: models/ironcub-mk3/mpc.yaml
      jet_frames: [l_arm_jet_turbine, r_arm_jet_turbine, chest_l_jet_turbine, chest_r_jet_turbine]  # jets.ini link-jets
      # 0.05 s by default. In a launched flight /joint_states goes 0.05-0.3 s stale a few times
      # (cause not found; our model's flights show it too), and the controller then sends nothing:
      # a 0.3 s stall at lift-off tips the robot 10 deg on its feet. The MPC plans from
      # the joints it commanded, so joint states a few tenths old only shift the CoM and jet
      # geometry a little; a stale base estimate is the supervisor's estimator_stale rule (0.1 s).
      input_timeout: 0.4
      takeoff_duration: 25.0
      climb_height: 0.5
      climb_duration: 5.0
      square_side: 0.0
      hover_duration: 10.0
      descent_duration: 5.0
      landing_duration: 5.0
      log_period: 0.0
lifecycle:
  mode: autostart
  transition_timeout: 30.0
# The mission runner (docs/mission.md) drives the lifecycle.
mission:
  steps:
    - {transition: configure, components: [all]}
    - {transition: activate, components: [plant, base_estimator, thrust_estimator, jet_control]}
    - {transition: activate, components: [safety_supervisor]}
    - {safety_command: arm}
    - {wait: jets_lit, timeout: 20}
    - {transition: activate, components: [flight_controller]}
    - {wait: landed, timeout: 200}
    - {safety_command: disarm}
    - {safety_command: emergency_stop}
    - {wait: jets_off, timeout: 30}
  abort_on: [jets_shutdown, controller_failed, jet_fault, tipped_over]
  progress_period: 1.0
