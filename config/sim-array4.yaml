# An array of four 6-DOF tables under one flexible 26 m bridge deck, every degree of freedom
# of every table iterated (24 channels): the tables, actuators, servo and safety settings of
# sim-flexible.yaml (the paper's rig), two more tables and a longer deck. For the scale of
# issue 27 (docs/iteration.md, "Four tables").
# Units are SI unless a key's suffix says otherwise (_g: standard gravity, _hz, _lpm).
# Every key is described in docs/configuration.md, section "Configuration reference".
rig:
  name: "four 6-DOF tables with a flexible 28 t bridge deck (simulated)"
  fs_hz: 1000                    # servo loop rate (paper: sample time 0.001 s)
  gravity_mps2: 9.80665

hydraulics:
  supply_pressure_pa: 25.0e6     # paper Table 1
  low_pressure_pa: 5.0e6         # first stage of `hydraulics on`
  return_pressure_pa: 0.0
  low_to_high_delay_s: 3.0       # dwell at low pressure before high pressure
  pressure_ramp_s: 1.0           # supply ramp time between stages
  bulk_modulus_pa: 0.7e9         # effective, oil + hoses
  oil_density_kgpm3: 845         # paper Table 1

actuator:                        # the cylinder + servo valve shared by all 32 actuators
  area_m2: 0.0075                # paper Table 1 (symmetric double-rod)
  hose_volume_m3: 1.0e-3         # dead volume per chamber
  leakage_m3ps_per_pa: 2.0e-12   # cross-piston leakage
  coulomb_friction_n: 500
  viscous_friction_nspm: 2000
  friction_smoothing_mps: 1.0e-3 # tanh width of Coulomb friction near zero velocity
  end_stop_stiffness_npm: 5.0e8  # cushion beyond +-stroke/2
  end_stop_damping_nspm: 2.0e6
  valve:
    rated_flow_lpm: 400          # paper Table 1
    rated_pressure_drop_pa: 7.0e6
    natural_frequency_hz: 120    # paper Table 1
    damping_ratio: 0.7

# Table frame: x along the rig (table 1 -> table 2), z up, origin at the platform's COM.
# Each actuator: attachment point on the platform, unit line of action, full stroke.
tables:
  - name: T1
    origin_m: [-15.0, 0.0, 0.0]
    platform: {mass_kg: 4000, size_m: [3.0, 3.0, 0.6]}   # paper Table 1: 4000 kg
    actuators:
      - {name: T1_Z1, position_m: [1.2, 1.2, -0.3], direction: [0, 0, 1], stroke_m: 0.25}
      - {name: T1_Z2, position_m: [-1.2, 1.2, -0.3], direction: [0, 0, 1], stroke_m: 0.25}
      - {name: T1_Z3, position_m: [-1.2, -1.2, -0.3], direction: [0, 0, 1], stroke_m: 0.25}
      - {name: T1_Z4, position_m: [1.2, -1.2, -0.3], direction: [0, 0, 1], stroke_m: 0.25}
      - {name: T1_X1, position_m: [-1.5, 1.0, 0.0], direction: [1, 0, 0], stroke_m: 0.25}
      - {name: T1_X2, position_m: [-1.5, -1.0, 0.0], direction: [1, 0, 0], stroke_m: 0.25}
      - {name: T1_Y1, position_m: [1.0, -1.5, 0.0], direction: [0, 1, 0], stroke_m: 0.25}
      - {name: T1_Y2, position_m: [-1.0, -1.5, 0.0], direction: [0, 1, 0], stroke_m: 0.25}
  - name: T2
    origin_m: [-5.0, 0.0, 0.0]
    platform: {mass_kg: 4000, size_m: [3.0, 3.0, 0.6]}   # paper Table 1: 4000 kg
    actuators:
      - {name: T2_Z1, position_m: [1.2, 1.2, -0.3], direction: [0, 0, 1], stroke_m: 0.25}
      - {name: T2_Z2, position_m: [-1.2, 1.2, -0.3], direction: [0, 0, 1], stroke_m: 0.25}
      - {name: T2_Z3, position_m: [-1.2, -1.2, -0.3], direction: [0, 0, 1], stroke_m: 0.25}
      - {name: T2_Z4, position_m: [1.2, -1.2, -0.3], direction: [0, 0, 1], stroke_m: 0.25}
      - {name: T2_X1, position_m: [-1.5, 1.0, 0.0], direction: [1, 0, 0], stroke_m: 0.25}
      - {name: T2_X2, position_m: [-1.5, -1.0, 0.0], direction: [1, 0, 0], stroke_m: 0.25}
      - {name: T2_Y1, position_m: [1.0, -1.5, 0.0], direction: [0, 1, 0], stroke_m: 0.25}
      - {name: T2_Y2, position_m: [-1.0, -1.5, 0.0], direction: [0, 1, 0], stroke_m: 0.25}
  - name: T3
    origin_m: [5.0, 0.0, 0.0]
    platform: {mass_kg: 4000, size_m: [3.0, 3.0, 0.6]}   # paper Table 1: 4000 kg
    actuators:
      - {name: T3_Z1, position_m: [1.2, 1.2, -0.3], direction: [0, 0, 1], stroke_m: 0.25}
      - {name: T3_Z2, position_m: [-1.2, 1.2, -0.3], direction: [0, 0, 1], stroke_m: 0.25}
      - {name: T3_Z3, position_m: [-1.2, -1.2, -0.3], direction: [0, 0, 1], stroke_m: 0.25}
      - {name: T3_Z4, position_m: [1.2, -1.2, -0.3], direction: [0, 0, 1], stroke_m: 0.25}
      - {name: T3_X1, position_m: [-1.5, 1.0, 0.0], direction: [1, 0, 0], stroke_m: 0.25}
      - {name: T3_X2, position_m: [-1.5, -1.0, 0.0], direction: [1, 0, 0], stroke_m: 0.25}
      - {name: T3_Y1, position_m: [1.0, -1.5, 0.0], direction: [0, 1, 0], stroke_m: 0.25}
      - {name: T3_Y2, position_m: [-1.0, -1.5, 0.0], direction: [0, 1, 0], stroke_m: 0.25}
  - name: T4
    origin_m: [15.0, 0.0, 0.0]
    platform: {mass_kg: 4000, size_m: [3.0, 3.0, 0.6]}   # paper Table 1: 4000 kg
    actuators:
      - {name: T4_Z1, position_m: [1.2, 1.2, -0.3], direction: [0, 0, 1], stroke_m: 0.25}
      - {name: T4_Z2, position_m: [-1.2, 1.2, -0.3], direction: [0, 0, 1], stroke_m: 0.25}
      - {name: T4_Z3, position_m: [-1.2, -1.2, -0.3], direction: [0, 0, 1], stroke_m: 0.25}
      - {name: T4_Z4, position_m: [1.2, -1.2, -0.3], direction: [0, 0, 1], stroke_m: 0.25}
      - {name: T4_X1, position_m: [-1.5, 1.0, 0.0], direction: [1, 0, 0], stroke_m: 0.25}
      - {name: T4_X2, position_m: [-1.5, -1.0, 0.0], direction: [1, 0, 0], stroke_m: 0.25}
      - {name: T4_Y1, position_m: [1.0, -1.5, 0.0], direction: [0, 1, 0], stroke_m: 0.25}
      - {name: T4_Y2, position_m: [-1.0, -1.5, 0.0], direction: [0, 1, 0], stroke_m: 0.25}
# One 28,000 kg deck spanning the four tables on 4 bearings per table: fixed bearings on
# table 2 (the deck rides on it), sliding elastomeric bearings on the others (soft in x and y),
# so that the tables may move apart (wave passage) without asking more force than they have.
specimen:
  mass_kg: 28000
  size_m: [32.0, 2.0, 1.5]                     # box for the inertia
  com_height_m: 1.2                            # above the platforms' COM plane
  bearing_footprint_m: [1.5, 1.5]              # bearings at (+-0.75, +-0.75) m per table
  table_bearings:                              # per bearing along x, y, z; one entry per table
    - {stiffness_npm: [1.0e6, 1.0e6, 1.0e8], damping_nspm: [1.0e4, 1.0e4, 1.0e5]}  # sliding
    - {stiffness_npm: [2.5e7, 2.5e7, 1.0e8], damping_nspm: [4.0e4, 4.0e4, 1.0e5]}  # fixed
    - {stiffness_npm: [1.0e6, 1.0e6, 1.0e8], damping_nspm: [1.0e4, 1.0e4, 1.0e5]}  # sliding
    - {stiffness_npm: [1.0e6, 1.0e6, 1.0e8], damping_nspm: [1.0e4, 1.0e4, 1.0e5]}  # sliding
  flexible:                                    # a beam: docs/iteration.md, "A flexible specimen"
    vertical_bending_stiffness_nm2: 8.8e7      # EI about y (8 x sim-flexible's: a longer deck)
    lateral_bending_stiffness_nm2: 1.4e8       # EI about z
    torsional_stiffness_nm2: 1.0e8             # GJ
    modal_damping: 0.03                        # every elastic mode
    modes_per_kind: 3
    elements: 32

sensors:                         # noise RMS and ADC range per transducer kind
  displacement: {range: 0.2, bits: 16, noise_rms: 5.0e-6}   # LVDT, m
  pressure: {range: 30.0e6, bits: 16, noise_rms: 2.0e4}     # differential pressure, Pa
  acceleration: {range: 5.0, bits: 16, noise_rms: 2.0e-3}   # accelerometer, g
  valve_dac_bits: 16

backend:
  kind: sim
  sim:
    substeps: 3                  # RK4 steps per 1 ms tick (plant_sim/plant.hpp: why 3)
    seed: 1
    faults: []                   # e.g. {time_s: 5, kind: sensor_dropout, actuator: T1_X1, sensor: displacement, mode: nan}

servo:                           # three-variable control per DOF (valve units per SI unit)
  gains:                         # tuned on sim.yaml, specimen on (docs/servo.md, "Servo tuning")
    x:     {kp: 12.0, ka: 0.015, ff_v: 0.6, ff_a: 0.015}
    y:     {kp: 12.0, ka: 0.014, ff_v: 0.6, ff_a: 0.014}
    z:     {kp: 12.0, ka: 0.005, ff_v: 0.6, ff_a: 0.003}
    roll: {kp: 5.0}
    pitch: {kp: 5.0}
    yaw: {kp: 5.0}
  force_balance_gain: 2.0e-8     # valve per Pa of null-space load pressure
  valve_limit: 1.0
  arm_ramp_s: 1.0
  velocity_filter_hz: 200
  acceleration_filter_hz: 250     # low-pass of the acceleration feedback
  # The actuators' Coulomb friction as `shakectl friction` measured it on sim.yaml's loaded
  # rig (median of the 16 actuators, 496.5 N; docs/servo.md, "Friction feed-forward"):
  # its feed-forward gives the oil of each reversal as the command reverses (docs/configuration.md).
  friction_compensation: {coulomb_n: 497, smoothing_mps: 0.002}

limits:                          # peaks a drive may reach, checked before every run
  displacement_m: [0.10, 0.10, 0.08]
  velocity_mps: [0.8, 0.8, 0.6]
  acceleration_g: [1.5, 1.5, 1.2]
  rotation_rad: 0.02
  valve_command: 0.95

realtime:
  priority: 80                   # SCHED_FIFO of the servo thread (51..98)
  cpu: -1                        # -1: no pinning
  require: false                 # true: refuse to start without SCHED_FIFO and mlockall
  # A desktop's real clock (no PREEMPT_RT): wake-ups of 10-100 ms happen; a simulated rig
  # tolerates a quarter second (the Comedi example, for the target PC: 5 ms).
  max_consecutive_misses: 250

safety:                          # the servo thread's trips (docs/safety.md); what is
                                 # left out is derived from the rest of this file, as noted
  stroke: {margin_m: 0.005, reaction_s: 0.004, action: abort}   # deceleration_mps2: force/mass
                                 # (35.7 loaded), oil_column_hz: trapped oil/mass (14.0 loaded)
  actuator:                      # per actuator; limits derived from the supply
    velocity_mps: {action: stop}       # 1.25 x the largest limits.velocity_mps
    pressure_pa: {action: stop}        # 0.9 (supply - return): the force
    force_fight_pa: {action: abort}    # 0.32 (supply - return), null-space load pressure
    valve_saturation_s: {limit: 0.25, action: stop}
  dof:                           # per table DOF; limits 1.1 x displacement, 1.25 x velocity,
    displacement_m: {action: stop}     # 1.5 x acceleration and rotation of `limits`
    rotation_rad: {action: stop}
    velocity_mps: {action: stop}
    acceleration_g: {action: stop}
  sync_error_m: {limit: 0.015, action: stop}   # the tables' tracking errors apart (specimen)
  plausibility:                  # thresholds: docs/safety.md, from the sensor noise and the physics
    action: abort                # sensor faults: valves null at once (never stop)
    valve_action: hydraulics_off # a stuck valve cannot be nulled by the servo
    frozen_ticks: 50             # identical readings in a row (0: off, for quiet channels)
    displacement_parity_m: 1.0e-3
    acceleration_parity_g: 0.05
    kinematic_m: 2.0e-3
    flow_mps: 0.04
    flow_gain_tolerance: 0.1
    persistence_s: 0.005
  supply: {min_fraction: 0.85, action: abort}
  rest_velocity_mps: 0.01

channels:                        # every DOF of every table: 12 in g, 12 in rad/s^2
  - {name: X1, table: 0, dof: x}
  - {name: Y1, table: 0, dof: y}
  - {name: Z1, table: 0, dof: z}
  - {name: RX1, table: 0, dof: rx}
  - {name: RY1, table: 0, dof: ry}
  - {name: RZ1, table: 0, dof: rz}
  - {name: X2, table: 1, dof: x}
  - {name: Y2, table: 1, dof: y}
  - {name: Z2, table: 1, dof: z}
  - {name: RX2, table: 1, dof: rx}
  - {name: RY2, table: 1, dof: ry}
  - {name: RZ2, table: 1, dof: rz}
  - {name: X3, table: 2, dof: x}
  - {name: Y3, table: 2, dof: y}
  - {name: Z3, table: 2, dof: z}
  - {name: RX3, table: 2, dof: rx}
  - {name: RY3, table: 2, dof: ry}
  - {name: RZ3, table: 2, dof: rz}
  - {name: X4, table: 3, dof: x}
  - {name: Y4, table: 3, dof: y}
  - {name: Z4, table: 3, dof: z}
  - {name: RX4, table: 3, dof: rx}
  - {name: RY4, table: 3, dof: ry}
  - {name: RZ4, table: 3, dof: rz}

identification:
  band_hz: [0.1, 20.0]
  duration_s: 120
  excitation_rms_g: 0.05
  fade_s: 2.0
  noise_duration_s: 10
  segment: 4096
  overlap: 0.5
  coherence_min: 0.8
  refuse_low_coherence: false
  rcond: 1.0e-3
  seed: 7

iteration:
  method: secant                 # adaptive (the paper's) | traditional | secant
  band_hz: [0.1, 20.0]           # paper: 0.1-20 Hz
  gain: 0.5                      # traditional alpha
  learning_gain: 0.2             # paper: 0.2
  tolerance: 1.0e-5              # paper: 1e-5
  max_alpha: 2.0
  broyden_min_cos: 1.0e-6
  noise_floor_factor: 3.0
  lead_s: 1.0
  scale_to_limits: false
  secant_band_hz: 1.0            # lines sharing one model error (docs/iteration.md)
  secant_first_gain: 1.0         # first step, before any secant pair

recording:                         # what each run's HDF5 file keeps besides the channels
  actuator_signals: true           # actuator displacements and commands, load and supply
                                   # pressures, valve commands
  actuator_every: 1                # every n-th sample of them (1: the loop rate)

daemon:
  socket_path: /run/shaketabled/shaketabled.sock
  # no socket_group: the socket is its owner's only (0600), and the user who starts the
  # daemon may move the simulated table; the Comedi example names a group
  data_dir: /var/lib/shaketabled
  motion_users: []
  motion_groups: []
  watchdog_progress_s: 1.0
