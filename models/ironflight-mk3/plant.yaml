# Plant parameters of the ironflight-mk3 model (schema: docs/plant.md).
# Units SI, angles rad, rates Hz, throttle %. Relative paths: from this folder.
urdf_file: ironflight_mk3.urdf
root_link: root_link
gravity: 9.81
integration_step: 0.0005     # [s] fixed-step semi-explicit Euler
seed: 1                      # every noise stream and the gusts derive from it

initial:
  base_position: [0.0, 0.0, 0.0]   # z is computed: the feet rest on the ground, sunk by the static penetration
  base_rpy: [0.0, 0.0, 0.0]
  place_on_ground: true
  joint_positions:                 # hover-like arm pose; others start at 0
    l_shoulder_pitch: 0.1          # with the elbow at 0.1: arm jets vertical in the sagittal plane (no fore-aft push)
    r_shoulder_pitch: 0.1
    l_shoulder_roll: 0.15
    r_shoulder_roll: 0.15
    l_shoulder_yaw: 0.0
    r_shoulder_yaw: 0.0
    l_elbow: 0.1
    r_elbow: 0.1

joint_control:
  rate: 1000.0               # [Hz] PD position loop
  natural_frequency: 40.0    # [rad/s] kp = I wn^2, kd = 2 zeta I wn (I: joint inertia at start)
  damping_ratio: 0.9
  min_stiffness: 1500.0      # [N m/rad] floor on kp; kd = 2 zeta sqrt(kp I)
  max_natural_frequency: 250.0  # [rad/s] the floor never raises sqrt(kp/I) above this (ZOH stability at 1 kHz)
  max_effort: 200.0          # [N m] caps URDF effort limits
  max_velocity: 3.0          # [rad/s] caps URDF velocity limits (reference slew)
  limit_stiffness: 2000.0    # [N m/rad] joint-limit stops
  limit_damping: 20.0
  locked_joints: []          # e.g. ["l_hip_*", "r_knee"]

jets:
  model_file: jets.yaml      # the P250 model (libs/jet_model)
  controller_rate: 10.0      # [Hz] ECU throttle sampling
  startup_time: 6.0          # [s] off -> idle
  shutdown_time_constant: 1.5
  flameout_time_constant: 0.4
  start_failure_time: 3.0
  start_running: false
  command_loss_idle_after: 0.5  # [s] ECU failsafe: no command this long -> idle...
  command_loss_off_after: 2.0   # [s] ...and this long -> turbine off (0: off)
  jets:
    - {frame: l_arm_jet_turbine,   ft_frame: l_arm_jet_ft,   thrust_gain: 1.0}
    - {frame: r_arm_jet_turbine,   ft_frame: r_arm_jet_ft,   thrust_gain: 1.0}
    - {frame: chest_l_jet_turbine, ft_frame: chest_l_jet_ft, thrust_gain: 1.0}
    - {frame: chest_r_jet_turbine, ft_frame: chest_r_jet_ft, thrust_gain: 1.0}

contact:
  sphere_radius: 0.01
  stiffness: 2.0e6           # fn = k d^1.5 (1 + 1.5 c d')
  dissipation: 30.0          # [s/m]
  static_friction: 0.9
  dynamic_friction: 0.7
  tangential_stiffness: 2.0e4  # [N/m] per sphere: stiction spring to a ground anchor
  tangential_damping: 400.0    # [N s/m] per sphere
  ground_height: 0.0
  feet:                      # sphere centres on the sole corners
    - name: left
      points:
        - {frame: l_foot, offset: [0.14, 0.045, -0.09]}
        - {frame: l_foot, offset: [0.14, -0.045, -0.09]}
        - {frame: l_foot, offset: [-0.06, 0.045, -0.09]}
        - {frame: l_foot, offset: [-0.06, -0.045, -0.09]}
    - name: right
      points:
        - {frame: r_foot, offset: [0.14, 0.045, -0.09]}
        - {frame: r_foot, offset: [0.14, -0.045, -0.09]}
        - {frame: r_foot, offset: [-0.06, 0.045, -0.09]}
        - {frame: r_foot, offset: [-0.06, -0.045, -0.09]}

cables:
  - name: crane
    anchor: [0.0, 0.0, 4.0]       # crane hook 4 m up; x, y replaced by the eyelet's (anchor_above_attach)
    anchor_above_attach: true
    attach_frame: tether_eyelet
    rest_length: -1.0             # < 0: initial distance + initial_slack
    initial_slack: 0.1            # taut only beyond ~0.7 m from the crane axis near the ground (a 2 m hook left
                                  # the rope taut 0.5 m up and 0.7 m out: it pulled the robot out of the square)
    stiffness: 20000.0            # [N/m]
    damping: 300.0                # [N s/m], only while taut

wind:
  link: chest
  steady_force: [0.0, 0.0, 0.0]   # [N] world
  gust_std: 0.0                   # [N]
  gust_time_constant: 2.0
  vertical_ratio: 0.3
  update_rate: 100.0

sensors:
  imu:
    frame: root_link_imu
    rate: 400.0
    gyro: {white_std: 0.002, bias_std: 0.001, vibration_std_per_newton: 1.0e-5}
    accelerometer: {white_std: 0.02, bias_std: 0.02, vibration_std_per_newton: 2.0e-4}
    orientation_std: 0.002
  camera:
    frame: head_tracking_camera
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
