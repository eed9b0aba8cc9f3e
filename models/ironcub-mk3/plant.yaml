# Plant parameters for the real iRonCub-Mk3 URDF (ami-iit/ironcub-models,
# BSD-3), which the project does NOT ship: the URDF is read from the shared
# reference folder, $IRONFLIGHT_SHARED_DIR/models/ironcub-mk3/model.urdf, or
# ../shared/models/ironcub-mk3/model.urdf beside the repository (the launch
# config launch_configs/takeoff_hover_real_urdf.yaml passes that path as the
# plant's `model` parameter; urdf_file below is only the default layout).
# Only this configuration is ours: the sensor/contact/jet settings of
# models/ironflight-mk3/plant.yaml with the real model's frames, as
# plant/test/test_common.hpp realModelParameters() (schema: docs/plant.md).
# Units SI, angles rad, rates Hz, throttle %. Relative paths: from this folder.
urdf_file: ../../../shared/models/ironcub-mk3/model.urdf
root_link: root_link
gravity: 9.81
integration_step: 0.0005     # [s] fixed-step semi-explicit Euler
seed: 1

initial:
  base_position: [0.0, 0.0, 0.0]   # z is computed: the feet rest on the ground, sunk by the static penetration
  base_rpy: [0.0, 0.0, 0.0]
  place_on_ground: true
  joint_positions:                 # the hover arm pose (models/ironcub-mk3/mpc.yaml posture):
    l_shoulder_pitch: 0.175        # arm jet axes vertical (-z of l/r_arm_jet_turbine within 0.3 deg of
    r_shoulder_pitch: 0.175        # world z) and the four thrusts balanced about the CoM with the base
    l_shoulder_roll: 0.36          # level: 170 N per arm jet, 158 N per chest jet for 65.95 kg
    r_shoulder_roll: 0.36          # (static solve of the URDF's kinematics, docs/plant.md
    l_shoulder_yaw: 1.3            # "Flying the real iRonCub-Mk3 URDF")
    r_shoulder_yaw: 1.3
    l_elbow: 0.45
    r_elbow: 0.45

joint_control:
  rate: 1000.0               # [Hz] PD position loop
  natural_frequency: 40.0    # [rad/s] kp = I wn^2, kd = 2 zeta I wn (I: joint inertia at start)
  damping_ratio: 0.9
  min_stiffness: 1500.0      # [N m/rad] floor on kp; kd = 2 zeta sqrt(kp I)
  max_natural_frequency: 250.0  # [rad/s] the floor never raises sqrt(kp/I) above this (ZOH stability at 1 kHz)
  max_effort: 200.0          # [N m] caps URDF effort limits (the real URDF says 1e9)
  max_velocity: 3.0          # [rad/s] caps URDF velocity limits (the real URDF says 1e9)
  limit_stiffness: 2000.0    # [N m/rad] joint-limit stops
  limit_damping: 20.0
  # Legs locked (PD-held light feet blow up at 0.5 ms, docs/plant.md
  # "Integrator"); torso and neck locked too: the flight controller moves only
  # the arms, and a PD-held torso under the chest jets' ~320 N would sag by
  # several hundredths of a radian. Locked at 0 (inside every limit), which is
  # what the flight controller assumes for joints absent from /joint_states.
  locked_joints: ["l_hip_*", "r_hip_*", "l_knee", "r_knee", "l_ankle_*", "r_ankle_*", "torso_*", "neck_*"]

jets:
  model_file: ../ironflight-mk3/jets.yaml  # the P250 model: jets.ini's kerosene coefficients, T_min/T_max and rpm fit are the same numbers
  controller_rate: 10.0
  startup_time: 6.0
  shutdown_time_constant: 1.5
  flameout_time_constant: 0.4
  start_failure_time: 3.0
  start_running: false
  command_loss_idle_after: 0.5  # [s] ECU failsafe: no command this long -> idle...
  command_loss_off_after: 2.0   # [s] ...and this long -> turbine off (0: off)
  jets:                      # jets.ini link-jets, thrust along -z of each (jets.ini jet-axis)
    - {frame: l_arm_jet_turbine,   ft_frame: "",       thrust_gain: 1.0}   # no jet FT on the arms in the URDF: measured at the jet frame
    - {frame: r_arm_jet_turbine,   ft_frame: "",       thrust_gain: 1.0}
    - {frame: chest_l_jet_turbine, ft_frame: l_jet_ft, thrust_gain: 1.0}   # the URDF's l_jet_ft sensor (thrust along its -z too)
    - {frame: chest_r_jet_turbine, ft_frame: r_jet_ft, thrust_gain: 1.0}

contact:
  sphere_radius: 0.01
  stiffness: 2.0e6
  dissipation: 30.0
  static_friction: 0.9
  dynamic_friction: 0.7
  tangential_stiffness: 2.0e4
  tangential_damping: 400.0
  ground_height: 0.0
  feet:                      # the URDF's sole corner frames, sphere centre one radius above
    - name: left
      points:
        - {frame: l_sole_1, offset: [0.0, 0.0, 0.01]}
        - {frame: l_sole_2, offset: [0.0, 0.0, 0.01]}
        - {frame: l_sole_3, offset: [0.0, 0.0, 0.01]}
        - {frame: l_sole_4, offset: [0.0, 0.0, 0.01]}
    - name: right
      points:
        - {frame: r_sole_1, offset: [0.0, 0.0, 0.01]}
        - {frame: r_sole_2, offset: [0.0, 0.0, 0.01]}
        - {frame: r_sole_3, offset: [0.0, 0.0, 0.01]}
        - {frame: r_sole_4, offset: [0.0, 0.0, 0.01]}

cables: []                   # the real model has no tether eyelet frame

wind:
  link: chest
  steady_force: [0.0, 0.0, 0.0]
  gust_std: 0.0
  gust_time_constant: 2.0
  vertical_ratio: 0.3
  update_rate: 100.0

sensors:
  imu:
    frame: root_link
    rate: 400.0
    gyro: {white_std: 0.002, bias_std: 0.001, vibration_std_per_newton: 1.0e-5}
    accelerometer: {white_std: 0.02, bias_std: 0.02, vibration_std_per_newton: 2.0e-4}
    orientation_std: 0.002
  camera:
    frame: realsense_imu
    rate: 200.0
    latency: 0.01
    position_std: 0.002
    orientation_std: 0.002
    linear_velocity_std: 0.01
    angular_velocity_std: 0.005
  ft:
    rate: 200.0
    force: {white_std: 0.3, bias_std: 0.5, vibration_std_per_newton: 2.0e-3}
    torque: {white_std: 0.02, bias_std: 0.03, vibration_std_per_newton: 1.0e-4}
  joints:
    rate: 1000.0
    position_std: 1.0e-4
    velocity_std: 2.0e-3
    effort_std: 0.05
  rpm:
    rate: 10.0
    std_krpm: 0.2
