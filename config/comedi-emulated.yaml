# The two-table rig of Zhang et al. 2023 (paper Table 1) on Comedi DAQ boards.
# The shipped rig on EMULATED boards: the channel map of comedi-example.yaml, run with
# tests/emulated-rig.sh, which loads tests/comedi_emulator (an NI PCI-6733 x 2 and PCI-6225
# with plant_sim behind them) in place of libcomedi. Keep it the example's twin: only the
# rig name, the emulator's plant (backend.sim, as sim.yaml's) and what a development machine
# needs (realtime and daemon as sim.yaml's) differ.
# Units are SI unless a key's suffix says otherwise (_g: standard gravity, _hz, _lpm).
# Every key is described in docs/configuration.md, section "Configuration reference".
rig:
  name: "two 6-DOF tables with a 13 t specimen (emulated Comedi boards)"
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

actuator:                        # the cylinder + servo valve shared by all 16 actuators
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
    origin_m: [-5.0, 0.0, 0.0]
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
    origin_m: [5.0, 0.0, 0.0]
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

# One 13,000 kg specimen spanning both tables, on 4 bearings per table, as a bridge deck is
# supported: fixed bearings on table 1 (stiff in every direction: the specimen rides on it),
# sliding elastomeric bearings on table 2 (soft in x and y, ~10 % damping), so that the tables
# can move differently (wave passage) without asking more force than the actuators have.
specimen:
  mass_kg: 13000                               # paper Table 1
  size_m: [12.0, 2.0, 1.5]                     # box for the inertia
  com_height_m: 1.2                            # above the platforms' COM plane
  bearing_footprint_m: [1.5, 1.5]              # bearings at (+-0.75, +-0.75) m per table
  table_bearings:                              # per bearing along x, y, z; one entry per table
    - {stiffness_npm: [2.5e7, 2.5e7, 1.0e8], damping_nspm: [4.0e4, 4.0e4, 1.0e5]}  # fixed
    - {stiffness_npm: [1.0e6, 1.0e6, 1.0e8], damping_nspm: [1.0e4, 1.0e4, 1.0e5]}  # sliding

sensors:                         # noise RMS and ADC range per transducer kind
  displacement: {range: 0.2, bits: 16, noise_rms: 5.0e-6}   # LVDT, m
  pressure: {range: 30.0e6, bits: 16, noise_rms: 2.0e4}     # differential pressure, Pa
  acceleration: {range: 5.0, bits: 16, noise_rms: 2.0e-3}   # accelerometer, g
  valve_dac_bits: 16

backend:
  kind: comedi
  sim:                           # the plant behind the emulated boards (the backend ignores it)
    substeps: 3
    seed: 1
  comedi:
    pacing: software             # or daq: the input board's hardware-timed scan paces the loop
    # The start-up check: each device must be this board (comedi_get_driver_name / _board_name).
    # calibration: the board's file, as the emulated comedi_calibrate (the PCI-6733s' caldacs)
    # and comedi_soft_calibrate (the PCI-6225's polynomials) wrote it; beside this file.
    devices:
      - {path: /dev/comedi0, driver: ni_pcimio, board: pci-6733,    # T1 valves, 8 AO
         calibration: calibration/emulated-comedi0.cal}
      - {path: /dev/comedi1, driver: ni_pcimio, board: pci-6733,    # T2 valves, 8 AO
         calibration: calibration/emulated-comedi1.cal}
      - {path: /dev/comedi2, driver: ni_pcimio, board: pci-6225,    # 80 AI, 2 AO, 24 DIO
         calibration: calibration/emulated-comedi2.cal}
    # scale: volts per unit command (outputs) or engineering units per volt (inputs); per
    # channel also aref (ground|common|differential|other), polarity (normal|inverted) and,
    # for outputs, null_v (volts at a null command: the servo amplifier's null).
    valve_outputs:               # +-10 V servo-amplifier input = full spool opening
      - {device: /dev/comedi0, subdevice: 1, channel: 0, range: 0, scale: 10.0}   # T1_Z1
      - {device: /dev/comedi0, subdevice: 1, channel: 1, range: 0, scale: 10.0}   # T1_Z2
      - {device: /dev/comedi0, subdevice: 1, channel: 2, range: 0, scale: 10.0}   # T1_Z3
      - {device: /dev/comedi0, subdevice: 1, channel: 3, range: 0, scale: 10.0}   # T1_Z4
      - {device: /dev/comedi0, subdevice: 1, channel: 4, range: 0, scale: 10.0}   # T1_X1
      - {device: /dev/comedi0, subdevice: 1, channel: 5, range: 0, scale: 10.0}   # T1_X2
      - {device: /dev/comedi0, subdevice: 1, channel: 6, range: 0, scale: 10.0}   # T1_Y1
      - {device: /dev/comedi0, subdevice: 1, channel: 7, range: 0, scale: 10.0}   # T1_Y2
      - {device: /dev/comedi1, subdevice: 1, channel: 0, range: 0, scale: 10.0}   # T2_Z1
      - {device: /dev/comedi1, subdevice: 1, channel: 1, range: 0, scale: 10.0}   # T2_Z2
      - {device: /dev/comedi1, subdevice: 1, channel: 2, range: 0, scale: 10.0}   # T2_Z3
      - {device: /dev/comedi1, subdevice: 1, channel: 3, range: 0, scale: 10.0}   # T2_Z4
      - {device: /dev/comedi1, subdevice: 1, channel: 4, range: 0, scale: 10.0}   # T2_X1
      - {device: /dev/comedi1, subdevice: 1, channel: 5, range: 0, scale: 10.0}   # T2_X2
      - {device: /dev/comedi1, subdevice: 1, channel: 6, range: 0, scale: 10.0}   # T2_Y1
      - {device: /dev/comedi1, subdevice: 1, channel: 7, range: 0, scale: 10.0}   # T2_Y2
    displacement_inputs:   # m/V: +-10 V = +-125 mm
      - {device: /dev/comedi2, subdevice: 0, channel: 0, range: 0, scale: 0.0125}   # T1_Z1
      - {device: /dev/comedi2, subdevice: 0, channel: 1, range: 0, scale: 0.0125}   # T1_Z2
      - {device: /dev/comedi2, subdevice: 0, channel: 2, range: 0, scale: 0.0125}   # T1_Z3
      - {device: /dev/comedi2, subdevice: 0, channel: 3, range: 0, scale: 0.0125}   # T1_Z4
      - {device: /dev/comedi2, subdevice: 0, channel: 4, range: 0, scale: 0.0125}   # T1_X1
      - {device: /dev/comedi2, subdevice: 0, channel: 5, range: 0, scale: 0.0125}   # T1_X2
      - {device: /dev/comedi2, subdevice: 0, channel: 6, range: 0, scale: 0.0125}   # T1_Y1
      - {device: /dev/comedi2, subdevice: 0, channel: 7, range: 0, scale: 0.0125}   # T1_Y2
      - {device: /dev/comedi2, subdevice: 0, channel: 8, range: 0, scale: 0.0125}   # T2_Z1
      - {device: /dev/comedi2, subdevice: 0, channel: 9, range: 0, scale: 0.0125}   # T2_Z2
      - {device: /dev/comedi2, subdevice: 0, channel: 10, range: 0, scale: 0.0125}   # T2_Z3
      - {device: /dev/comedi2, subdevice: 0, channel: 11, range: 0, scale: 0.0125}   # T2_Z4
      - {device: /dev/comedi2, subdevice: 0, channel: 12, range: 0, scale: 0.0125}   # T2_X1
      - {device: /dev/comedi2, subdevice: 0, channel: 13, range: 0, scale: 0.0125}   # T2_X2
      - {device: /dev/comedi2, subdevice: 0, channel: 14, range: 0, scale: 0.0125}   # T2_Y1
      - {device: /dev/comedi2, subdevice: 0, channel: 15, range: 0, scale: 0.0125}   # T2_Y2
    pressure_inputs:   # Pa/V: +-10 V = +-30 MPa
      - {device: /dev/comedi2, subdevice: 0, channel: 16, range: 0, scale: 3000000.0}   # T1_Z1
      - {device: /dev/comedi2, subdevice: 0, channel: 17, range: 0, scale: 3000000.0}   # T1_Z2
      - {device: /dev/comedi2, subdevice: 0, channel: 18, range: 0, scale: 3000000.0}   # T1_Z3
      - {device: /dev/comedi2, subdevice: 0, channel: 19, range: 0, scale: 3000000.0}   # T1_Z4
      - {device: /dev/comedi2, subdevice: 0, channel: 20, range: 0, scale: 3000000.0}   # T1_X1
      - {device: /dev/comedi2, subdevice: 0, channel: 21, range: 0, scale: 3000000.0}   # T1_X2
      - {device: /dev/comedi2, subdevice: 0, channel: 22, range: 0, scale: 3000000.0}   # T1_Y1
      - {device: /dev/comedi2, subdevice: 0, channel: 23, range: 0, scale: 3000000.0}   # T1_Y2
      - {device: /dev/comedi2, subdevice: 0, channel: 24, range: 0, scale: 3000000.0}   # T2_Z1
      - {device: /dev/comedi2, subdevice: 0, channel: 25, range: 0, scale: 3000000.0}   # T2_Z2
      - {device: /dev/comedi2, subdevice: 0, channel: 26, range: 0, scale: 3000000.0}   # T2_Z3
      - {device: /dev/comedi2, subdevice: 0, channel: 27, range: 0, scale: 3000000.0}   # T2_Z4
      - {device: /dev/comedi2, subdevice: 0, channel: 28, range: 0, scale: 3000000.0}   # T2_X1
      - {device: /dev/comedi2, subdevice: 0, channel: 29, range: 0, scale: 3000000.0}   # T2_X2
      - {device: /dev/comedi2, subdevice: 0, channel: 30, range: 0, scale: 3000000.0}   # T2_Y1
      - {device: /dev/comedi2, subdevice: 0, channel: 31, range: 0, scale: 3000000.0}   # T2_Y2
    acceleration_inputs:   # g/V: +-10 V = +-5 g
      - {device: /dev/comedi2, subdevice: 0, channel: 32, range: 0, scale: 0.5}   # T1_Z1
      - {device: /dev/comedi2, subdevice: 0, channel: 33, range: 0, scale: 0.5}   # T1_Z2
      - {device: /dev/comedi2, subdevice: 0, channel: 34, range: 0, scale: 0.5}   # T1_Z3
      - {device: /dev/comedi2, subdevice: 0, channel: 35, range: 0, scale: 0.5}   # T1_Z4
      - {device: /dev/comedi2, subdevice: 0, channel: 36, range: 0, scale: 0.5}   # T1_X1
      - {device: /dev/comedi2, subdevice: 0, channel: 37, range: 0, scale: 0.5}   # T1_X2
      - {device: /dev/comedi2, subdevice: 0, channel: 38, range: 0, scale: 0.5}   # T1_Y1
      - {device: /dev/comedi2, subdevice: 0, channel: 39, range: 0, scale: 0.5}   # T1_Y2
      - {device: /dev/comedi2, subdevice: 0, channel: 40, range: 0, scale: 0.5}   # T2_Z1
      - {device: /dev/comedi2, subdevice: 0, channel: 41, range: 0, scale: 0.5}   # T2_Z2
      - {device: /dev/comedi2, subdevice: 0, channel: 42, range: 0, scale: 0.5}   # T2_Z3
      - {device: /dev/comedi2, subdevice: 0, channel: 43, range: 0, scale: 0.5}   # T2_Z4
      - {device: /dev/comedi2, subdevice: 0, channel: 44, range: 0, scale: 0.5}   # T2_X1
      - {device: /dev/comedi2, subdevice: 0, channel: 45, range: 0, scale: 0.5}   # T2_X2
      - {device: /dev/comedi2, subdevice: 0, channel: 46, range: 0, scale: 0.5}   # T2_Y1
      - {device: /dev/comedi2, subdevice: 0, channel: 47, range: 0, scale: 0.5}   # T2_Y2
    supply_pressure_input: {device: /dev/comedi2, subdevice: 0, channel: 48, range: 0, scale: 3.0e6}  # Pa per V, HPU pressure line
    supply_pressure_output: {device: /dev/comedi2, subdevice: 1, channel: 0, range: 0, scale: 4.0e-7}  # V per Pa to the HPU
    digital:                     # the interlock lines (port 0 of the PCI-6225: P0.0-7)
      pump_enable: {device: /dev/comedi2, subdevice: 2, channel: 0}    # relay: pump runs
      hp_solenoid: {device: /dev/comedi2, subdevice: 2, channel: 1}    # high-pressure solenoid
      estop: {device: /dev/comedi2, subdevice: 2, channel: 3, active_low: true}   # wired NC chain
      pressure_ok: {device: /dev/comedi2, subdevice: 2, channel: 4}    # HPU pressure-OK contact
    # Commissioning: each valve output and the HPU set-point wired (beside its load) to a spare
    # input of the PCI-6225, for `shaketabled --loopback` (docs/commissioning.md, "Loopback").
    loopback:
      - {output: T1_Z1, input: {device: /dev/comedi2, subdevice: 0, channel: 49}}
      - {output: T1_Z2, input: {device: /dev/comedi2, subdevice: 0, channel: 50}}
      - {output: T1_Z3, input: {device: /dev/comedi2, subdevice: 0, channel: 51}}
      - {output: T1_Z4, input: {device: /dev/comedi2, subdevice: 0, channel: 52}}
      - {output: T1_X1, input: {device: /dev/comedi2, subdevice: 0, channel: 53}}
      - {output: T1_X2, input: {device: /dev/comedi2, subdevice: 0, channel: 54}}
      - {output: T1_Y1, input: {device: /dev/comedi2, subdevice: 0, channel: 55}}
      - {output: T1_Y2, input: {device: /dev/comedi2, subdevice: 0, channel: 56}}
      - {output: T2_Z1, input: {device: /dev/comedi2, subdevice: 0, channel: 57}}
      - {output: T2_Z2, input: {device: /dev/comedi2, subdevice: 0, channel: 58}}
      - {output: T2_Z3, input: {device: /dev/comedi2, subdevice: 0, channel: 59}}
      - {output: T2_Z4, input: {device: /dev/comedi2, subdevice: 0, channel: 60}}
      - {output: T2_X1, input: {device: /dev/comedi2, subdevice: 0, channel: 61}}
      - {output: T2_X2, input: {device: /dev/comedi2, subdevice: 0, channel: 62}}
      - {output: T2_Y1, input: {device: /dev/comedi2, subdevice: 0, channel: 63}}
      - {output: T2_Y2, input: {device: /dev/comedi2, subdevice: 0, channel: 64}}
      - {output: supply_pressure, input: {device: /dev/comedi2, subdevice: 0, channel: 65}}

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

limits:                          # peaks a drive may reach, checked before every run
  displacement_m: [0.10, 0.10, 0.08]
  velocity_mps: [0.8, 0.8, 0.6]
  acceleration_g: [1.5, 1.5, 1.2]
  rotation_rad: 0.02
  valve_command: 0.95

realtime:
  priority: 80                   # SCHED_FIFO of the servo thread (51..98)
  cpu: -1                        # -1: no pinning
  require: false                 # a development machine: warn without SCHED_FIFO
  max_consecutive_misses: 250    # a desktop's clock, as sim.yaml's

safety:                          # the servo thread's trips (docs/safety.md); what is
                                 # left out is derived from the rest of this file, as noted
  stroke: {margin_m: 0.005, reaction_s: 0.004, action: abort}   # deceleration_mps2: force/mass,
                                 # oil_column_hz: trapped oil/mass (measure both on the rig)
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
  plausibility:                  # thresholds: docs/safety.md; a real rig's geometry is not
                                 # linear: the parity needs the margin docs/safety.md gives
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

channels:                        # the six iterated channels (table translations, in g)
  - {name: X1, table: 0, dof: x}
  - {name: Y1, table: 0, dof: y}
  - {name: Z1, table: 0, dof: z}
  - {name: X2, table: 1, dof: x}
  - {name: Y2, table: 1, dof: y}
  - {name: Z2, table: 1, dof: z}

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
  # no socket_group: the socket is its owner's only (0600), as sim.yaml's
  data_dir: /var/lib/shaketabled
  motion_users: []
  motion_groups: []
  watchdog_progress_s: 1.0
