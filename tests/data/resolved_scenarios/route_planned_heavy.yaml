name: route_planned_heavy
description: 'Multibody: a planned route told 6.5 kg with 6.5 kg on from the start:
  the way round the carpet, turns under the load'
profile: default
model: multibody
duration: 100.0
random_seed: 0
robot:
  mass_kg: 5.305
  com_height_m: 0.26
  control_period_s: 0.01
  mu: 0.07
  mu_file: ''
  mu_floor: ''
  floor_map: true
load:
  mass_kg: 0.0
  time: 7.65
  events:
  - time: 0.0
    mass_kg: 6.5
    ramp: 0.0
    drop: false
    drop_height: 0.03
walk:
  step_period: 0.75
  double_support: 0.15
  step_length: 0.03
  foot_width: 0.1
  n_steps: 0
  initial_stand: 1.5
  zmp_forward_offset: 0.015
  foot_lift: 0.018
preview:
  period: 0.01
  horizon: 1.5
  com_height: 0.26
  robot_mass: 5.305
  gravity: 9.81
  Qe: 1.0
  Qx: 0.0
  R: 1.0e-06
  lever_arm:
    source: hand_height
    value: 0.0
  friction_coefficient: 0.07
  table_max_mass_kg: 8.0
scheduler:
  mode: interpolate
  trigger: change
  trigger_time: 0.0
  mass_source: estimate
  given_mass_kg: 0.0
  compensate_friction: true
  compensate_inertia: true
  ramp_duration: 2.0
  ramp_reference_kg: 4.0
  stable_count: 3
  stable_tolerance_kg: 0.3
  min_change_kg: 0.5
  retarget_tolerance_kg: 0.15
  initial_mass_kg: 0.0
  slope_deg: 0.0
  cart_mass_kg: 0.0
observer:
  robot_mass: 5.305
  com_height: 0.26
  lever_arm:
    source: hand_height
    value: 0.0
  use_measured_height: true
  vertical_load: measured
  time_constant: 0.1
  estimate: kalman
  kf_jerk_std: 30.0
  kf_force_std: 2.0
  kf_com_std: 0.002
  kf_zmp_std: 0.01
  kf_acc_std: 0.1
  gravity: 9.81
  slope_deg: 0.0
estimator:
  mode: changes
  window_steps: 4
  skip_steps: 0
  friction_coefficient: 0.07
  slope_deg: 0.0
  min_mass_kg: 0.0
  max_mass_kg: 12.0
  change_threshold_kg: 0.6
  change_sigma_factor: 5.0
  change_per_side: true
  calibration_file: <diagrams>/events/calibration.json
  gravity: 9.81
  rolling_gate: true
  rolling_speed_low_mps: 0.002
  rolling_speed_high_mps: 0.008
  min_step_weight: 0.25
  first_step_provisional: true
  provisional_steps: 2
  change_pair_sigma_factor: 2.5
  blend_step_provisional: true
  publish_confirmed: false
  max_step_turn_deg: 6.0
  turn_settle_steps: 1
  mass_calibration: []
reduced:
  robot_mass: 5.305
  com_height: 0.26
  friction_coefficient: 0.07
  lever_arm:
    source: com_height
    value: 0.0
  cart_mass: 0.0
  slope_deg: 0.0
  zmp_noise: 0.0
  com_noise: 0.0
  acc_noise: 0.0
  gravity: 9.81
multibody:
  torso_height: 0.3128
  com_iterations: 2
  shoulder_pitch: 0.95
  shoulder_roll: 0.0
  elbow_yaw: 0.0
  elbow_roll: 0.7
  hands_follow_com: true
  fdc_gain: 0.0002
  fdc_leak: 0.1
  fdc_limit: 0.005
  steer_gain_p: 0.5
  steer_gain_i: 2.0
  steer_limit: 0.25
  plant:
    time_step: 0.002
    use_sampled_output_ports: true
    penetration_allowance: 0.001
    stiction_tolerance: 0.0001
    contact_model: point
    discrete_contact_approximation: lagged
    sap_near_rigid_threshold: 1.0
    contact_surface_representation: polygon
    adjacent_bodies_collision_filters: true
  kp: 1000.0
  kd: 6.3
  ankle_kp: 300.0
  ankle_kd: 3.0
  foot_friction: 1.0
  with_cart: true
  rolling_omega_eps: 0.05
  fall_height: 0.2
  fall_tilt_deg: 30.0
  shove_time: -1.0
  shove_duration: 0.1
  shove_force: [0.0, 0.0]
  backlash_compensation_rad: 0.0
cart:
  name: cart
  chassis_mass: 1.2
  wheel_mass: 0.05
  wheel_radius: 0.03
  wheel_width: 0.02
  wheelbase: 0.24
  track: 0.2
  table_size: [0.32, 0.24, 0.015]
  table_height: 0.2
  handle_height: 0.247
  handle_offset_x: -0.2
  handle_width: 0.24
  handle_body_mass: 0.005
  handle_travel_z: 0.08
  handle_travel_y: 0.1
  handle_roll_limit: 0.6
  load_size: [0.1, 0.1, 0.1]
  load_mass: 0.0
  wheel_friction: 1.0
floor:
  kind: flat
  rolling_coefficient: 0.07
  carpet_rolling_coefficient: 0.15
  friction: 1.0
  slope_deg: 0.0
  slope_start_x: 0.6
  patches: []
  obstacles: []
sensors:
  fsr:
    period: 0.01
    noise_std: 0.3
    bias: [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    gain_error: []
    gain_error_range: 0.0
    quantization: 0.025
    clip_negative: false
    max_force: .inf
    min_load: 0.5
    latency_ticks: 0
    nonlinearity: 0.0
    hysteresis: 0.0
    full_scale: 25.0
    sole: spheres
  imu:
    period: 0.01
    gyro_noise_std: 0.01
    gyro_bias: []
    accel_noise_std: 0.05
    accel_bias: [0.05, 0.05, 0.05]
    orientation_noise_std: 0.0017453292519943296
    orientation_bias: [0.004363323129985824, 0.008726646259971648, 0.0]
    latency_ticks: 0
  encoders:
    resolution: 0.0015339807878856412
    offset: []
  tare:
    enabled: true
    source: plan
    swing_margin: 0.2
    load_threshold: 3.0
    guard: 3
    min_samples: 5
    period: 0.01
  faults: []
  fault_detection: true
  fsr_saturation: false
adapt:
  enabled: true
  margin_kg: 0.25
  map_file: ''
trim:
  enabled: true
  gain: 0.5
  min_mass_kg: 1.0
  max_trim_m: 0.01
  baseline_steps: 8
  delay_steps: 2
  settle_steps: 1
  time_constant_s: 0.25
plant:
  masses:
    mass_rel: 0.0
    com_offset_m: 0.0
  servos:
    enabled: false
    kp: 0.0
    kd: 0.0
    ankle_kp: 0.0
    ankle_kd: 0.0
    rotor_inertia_leg: 0.0
    rotor_inertia_arm: 0.0
    viscous_leg: 0.0
    viscous_arm: 0.0
    coulomb_leg: 0.0
    coulomb_arm: 0.0
    coulomb_omega_eps: 0.2
    backlash_rad: 0.0
    backlash_arms: true
    backlash_spread: 0.0
  sensors:
    fsr_latency_ticks: 0
    imu_latency_ticks: 0
    fsr_nonlinearity: 0.0
    fsr_hysteresis: 0.0
    fsr_gain_error_range: 0.0
    fsr_max_force: .inf
  sole: spheres
  cart:
    viscous_drag: 0.0
    bearing_torque: 0.0
    casters: true
    caster_trail: 0.015
    caster_damping: 0.001
    caster_initial_angle_deg: 0.0
    caster_fork_mass: 0.005
    handle_vertical_stiffness: 0.0
    handle_preload: 0.0
    handle_vertical_damping: 0.0
    c_rr_spread: 0.0
    load_exponent: 0.0
    speed_reference: 0.0
    breakaway: 0.0
    breakaway_omega: 0.2
  floor_seed: -1
  robot_seed: -1
route:
  waypoints: []
  velocity: []
  limits:
    max_step_length: 0.04
    max_turn_per_step_deg: 10.0
    min_turn_radius: 0.1
    min_foot_separation: 0.088
  plan:
    map: <diagrams>/maps/carpet_detour.yml
    goal_x: 4.2
    goal_y: 0.0
    goal_heading_deg: 0.0
    load_kg: 6.5
    replan: true
    replan_threshold_kg: 1.0
    replan_confirm: 2
    lead_steps: 2
  end_at_last_goal: true
