// Typed configuration of a shaking-table rig, as loaded and validated from YAML (see load.hpp).
//
// Units are SI throughout (m, kg, s, Pa, N) except where a name says otherwise (`_g` is in
// units of standard gravity, `_hz` in hertz, `_lpm` in litres per minute). Every struct here is
// plain data: the loader fills it and guarantees the documented ranges, so the layers above
// (plant_sim, hal, control, daemon) may rely on them without re-checking. Each compares member
// by member (==).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "config/safety_config.hpp"

namespace shake::config {

using Vec3 = std::array<double, 3>;

/// Degrees of freedom of a platform, in the order used by every 6-vector in the project.
enum class Dof : std::uint8_t { X = 0, Y = 1, Z = 2, Roll = 3, Pitch = 4, Yaw = 5 };
inline constexpr int kDofs = 6;
const char* dof_name(Dof d);
/// Roll, pitch and yaw: their channels are angular accelerations in rad/s^2, not g.
constexpr bool is_rotation(Dof d) {
  return static_cast<int>(d) >= 3;
}
/// The unit of a channel of DOF `d` in references, drives' responses and files: "g" or "rad/s^2".
const char* channel_unit(Dof d);

// ---- hydraulics ---------------------------------------------------------------------------

struct HydraulicsConfig {
  double supply_pressure_pa = 25e6;  ///< high-pressure supply Ps
  double low_pressure_pa = 5e6;      ///< low-pressure stage of `hydraulics on`
  double return_pressure_pa = 0.0;   ///< tank pressure
  double low_to_high_delay_s = 3.0;  ///< dwell at low pressure before switching to high
  double pressure_ramp_s = 1.0;      ///< time for the supply to ramp between stages
  double bulk_modulus_pa = 0.7e9;    ///< effective bulk modulus of oil + hoses
  double oil_density_kgpm3 = 845.0;
  bool operator==(const HydraulicsConfig&) const = default;
};

/// Servo valve: second-order spool, critically-centred 4-way orifice.
struct ValveConfig {
  double rated_flow_lpm = 400.0;        ///< flow at full opening and the rated pressure drop
  double rated_pressure_drop_pa = 7e6;  ///< total valve drop (both lands) at rated flow
  double natural_frequency_hz = 120.0;
  double damping_ratio = 0.7;
  bool operator==(const ValveConfig&) const = default;
};

/// Hydraulic cylinder hardware shared by all actuators of the rig.
struct ActuatorModelConfig {
  double area_m2 = 0.0075;               ///< effective piston area (double-rod, symmetric)
  double hose_volume_m3 = 1.0e-3;        ///< dead volume per chamber (valve block + hoses)
  double leakage_m3ps_per_pa = 2.0e-12;  ///< cross-piston leakage coefficient
  double coulomb_friction_n = 500.0;
  double viscous_friction_nspm = 2.0e3;
  double friction_smoothing_mps = 1.0e-3;  ///< tanh width of the Coulomb term near v = 0
  double end_stop_stiffness_npm = 5.0e8;   ///< cushion beyond +-stroke/2
  double end_stop_damping_nspm = 2.0e6;
  ValveConfig valve;
  bool operator==(const ActuatorModelConfig&) const = default;
};

/// One actuator: where it acts on the platform and along which line.
struct ActuatorConfig {
  std::string name;        ///< unique in the rig, e.g. "T1_Z1"
  Vec3 position_m{};       ///< attachment point on the platform, table frame, from the COM
  Vec3 direction{};        ///< unit line of action (normalised by the loader)
  double stroke_m = 0.25;  ///< full stroke; the piston is centred at rest (+-stroke/2)
  bool operator==(const ActuatorConfig&) const = default;
};

struct PlatformConfig {
  double mass_kg = 4000.0;
  Vec3 size_m{3.0, 3.0, 0.6};  ///< box whose uniform inertia stands for the platform's
  bool operator==(const PlatformConfig&) const = default;
};

struct TableConfig {
  std::string name;  ///< e.g. "T1"
  Vec3 origin_m{};   ///< platform COM at rest, global frame
  PlatformConfig platform;
  std::vector<ActuatorConfig> actuators;  ///< 8 per table on the shipped rigs (>= 6 required)
  bool operator==(const TableConfig&) const = default;
};

/// The specimen: one rigid body spanning both tables on elastic bearings.
/// The bearings of one table (each of its 4 alike), along x, y, z.
struct BearingSetConfig {
  Vec3 stiffness_npm{};
  Vec3 damping_nspm{};
  bool operator==(const BearingSetConfig&) const = default;
};

/// A flexible specimen: the deck as a uniform Euler-Bernoulli beam along x (its length size_m[0])
/// with Saint-Venant torsion, free at both ends and carried by the bearings; its elastic modes
/// are added to the rigid-body motion (plant_sim/deck_modes.hpp).
struct FlexibleDeckConfig {
  double vertical_bending_stiffness_nm2 = 0.0;  ///< EI about y (bending in z)
  double lateral_bending_stiffness_nm2 = 0.0;   ///< EI about z (bending in y)
  double torsional_stiffness_nm2 = 0.0;         ///< GJ about x
  double modal_damping = 0.03;                  ///< damping ratio of every elastic mode
  int modes_per_kind = 2;                       ///< elastic modes kept of each of the three kinds
  int elements = 24;                            ///< beam elements of the modal analysis
  bool operator==(const FlexibleDeckConfig&) const = default;
};

struct SpecimenConfig {
  double mass_kg = 13000.0;
  Vec3 size_m{12.0, 2.0, 1.5};   ///< box for the inertia
  double com_height_m = 1.2;     ///< above the platform COM plane
  Vec3 bearing_stiffness_npm{};  ///< per bearing, along x, y, z
  Vec3 bearing_damping_nspm{};   ///< per bearing, along x, y, z
  std::array<double, 2> bearing_footprint_m{1.5,
                                            1.5};  ///< 4 bearings per table at (+-fx/2, +-fy/2)
  /// Optional, one per table: that table's bearings instead of the two above (a bridge deck
  /// on a fixed bearing at one pier and a sliding one at the other). Empty: all alike.
  std::vector<BearingSetConfig> table_bearings;
  /// Absent: the specimen is one rigid body.
  std::optional<FlexibleDeckConfig> flexible;

  [[nodiscard]] BearingSetConfig bearings_of(std::size_t table) const {
    if (table < table_bearings.size()) return table_bearings[table];
    return {bearing_stiffness_npm, bearing_damping_nspm};
  }
  bool operator==(const SpecimenConfig&) const = default;
};

// ---- sensors, faults, backend ---------------------------------------------------------------

struct SensorChannelConfig {
  double range = 0.0;      ///< full-scale (+-range) of the ADC, in the sensor's unit
  int bits = 16;           ///< ADC resolution over +-range
  double noise_rms = 0.0;  ///< white noise before quantisation, in the sensor's unit
  bool operator==(const SensorChannelConfig&) const = default;
};

struct SensorsConfig {
  SensorChannelConfig displacement{0.2, 16, 5e-6};  ///< LVDT, m
  SensorChannelConfig pressure{30e6, 16, 2e4};      ///< differential pressure, Pa
  SensorChannelConfig acceleration{5.0, 16, 2e-3};  ///< accelerometer along the actuator, g
  int valve_dac_bits = 16;                          ///< over the -1..1 command range
  bool operator==(const SensorsConfig&) const = default;
};

enum class FaultKind : std::uint8_t {
  SensorDropout,
  SensorBias,
  ValveStuck,
  SupplyLoss,
  IoHang,
  EStop,          ///< the e-stop input goes active (digital input, SensorFrame::estop_active)
  PressureSwitch  ///< the power unit's pressure-OK contact opens (SensorFrame::supply_ok)
};
enum class SensorKind : std::uint8_t { Displacement, Pressure, Acceleration };
/// Stuck: the last reading; NaN; Zero; FullScale: the ADC's top code (a broken transducer or
/// cable drives its conditioner into saturation).
enum class DropoutMode : std::uint8_t { Stuck, NaN, Zero, FullScale };

/// A fault injected into the simulated rig at a given time after the backend activates.
struct FaultEvent {
  double time_s = 0.0;
  FaultKind kind = FaultKind::SensorDropout;
  std::string actuator;                          ///< actuator name (not used by SupplyLoss)
  SensorKind sensor = SensorKind::Displacement;  ///< SensorDropout / SensorBias
  DropoutMode mode = DropoutMode::Stuck;         ///< SensorDropout
  double bias = 0.0;                             ///< SensorBias, in the sensor's unit
  double pressure_pa = 0.0;                      ///< SupplyLoss: supply pressure it falls to
  /// IoHang: wall-clock time the read blocks; any other kind: how long it lasts (0: for good),
  /// as a connector reseated or a valve freed, so that `reset` can be shown to recover.
  double duration_s = 0.0;
  int actuator_index = -1;  ///< resolved by the loader (global index)
  bool operator==(const FaultEvent&) const = default;
};

/// The simulated rig as it differs from the rest of its file: a truth the controller is not told
/// (the servo, the limits and the iteration read the file's values), for testing the controller
/// on a rig that is not its model. Each a factor on the file's value; 1 is the file.
struct PlantScaleConfig {
  double friction = 1.0;            ///< actuator.coulomb_friction_n and viscous_friction_nspm
  double bulk_modulus = 1.0;        ///< hydraulics.bulk_modulus_pa
  double specimen_mass = 1.0;       ///< specimen.mass_kg (its inertia with it)
  double valve_bandwidth = 1.0;     ///< actuator.valve.natural_frequency_hz
  double accelerometer_gain = 1.0;  ///< what every accelerometer reads of its acceleration
  bool operator==(const PlantScaleConfig&) const = default;
};

struct SimBackendConfig {
  int substeps = 10;       ///< integrator steps per servo tick
  std::uint64_t seed = 1;  ///< sensor-noise seed: same seed, bit-identical outputs
  std::vector<FaultEvent> faults;
  PlantScaleConfig plant_scale;
  bool operator==(const SimBackendConfig&) const = default;
};

/// Analogue reference of a Comedi input (comedi AREF_GROUND, AREF_COMMON, AREF_DIFF, AREF_OTHER).
enum class ComediAref : std::uint8_t { Ground, Common, Differential, Other };

/// One analogue channel. Inputs: value = polarity * scale * volts + offset (scale in units
/// per volt). Outputs: volts = null_v + polarity * scale * (command + offset) (scale in volts
/// per unit; null_v the servo amplifier's null, where the spool is centred).
struct ComediChannel {
  std::string device;  ///< e.g. "/dev/comedi0"
  int subdevice = 0;
  int channel = 0;
  int range = 0;  ///< comedi range index
  ComediAref aref = ComediAref::Ground;
  double polarity = 1.0;  ///< +1 normal, -1 inverted (from `polarity: normal|inverted`)
  double scale = 1.0;     ///< engineering units per volt (inputs) or volts per unit (outputs)
  double offset = 0.0;    ///< engineering-unit offset
  double null_v = 0.0;    ///< outputs: volts at a null command
  int line = 0;           ///< 1-based line of the entry in the rig file (0: not from a file)
  bool operator==(const ComediChannel&) const = default;
};

/// One digital line; `active_low`: the asserted state is the line at 0 (wired e-stops).
struct ComediDigital {
  std::string device;
  int subdevice = 0;
  int channel = 0;
  bool active_low = false;
  int line = 0;
  bool operator==(const ComediDigital&) const = default;
};

/// The rig's interlock lines (each optional; a rig without them leaves the frame's defaults).
struct ComediDigitalMap {
  std::optional<ComediDigital> pump_enable;  ///< output: the power unit's pump runs
  std::optional<ComediDigital> hp_solenoid;  ///< output: high-pressure solenoid (off: low)
  std::optional<ComediDigital> estop;        ///< input: e-stop pressed (wired active low)
  std::optional<ComediDigital> pressure_ok;  ///< input: the power unit's pressure-OK contact
  /// output: toggled by every servo tick, the charge pump of an external watchdog relay that
  /// drops the servo amplifiers' enable and the pump when the toggling stops (crash, hang)
  std::optional<ComediDigital> heartbeat;
  double heartbeat_relay_drop_ms = 0;  ///< the relay's drop-out time, as the lab set it
  bool operator==(const ComediDigitalMap&) const = default;
};

/// What the start-up check expects of a device (empty: not checked).
struct ComediDeviceExpect {
  std::string path;
  std::string driver;
  std::string board;
  /// The board's PCI address ("0000:03:00.0"): identical boards are told apart by slot, so
  /// two PCI-6733 cannot swap tables when their minors change order.
  std::string pci_slot;
  /// The board's calibration file (comedi_calibrate / comedi_soft_calibrate --save-file; a
  /// relative path is the rig file's folder's), "none" to run a board that needs one
  /// uncalibrated, "" not given (hal/comedi_calibration.hpp).
  std::string calibration;
  int line = 0;
  int calibration_line = 0;  ///< 1-based line of `calibration` (0: not given)
  bool operator==(const ComediDeviceExpect&) const = default;
};

/// What paces the servo loop on Comedi boards: the CPU's clock (each tick's inputs read by
/// instructions) or the input board's own scan clock (a hardware-timed analogue-input command
/// whose end of scan starts the tick).
/// A commissioning loopback: one mapped output wired (besides its load) to a spare analogue
/// input, so that `shaketabled --loopback` can write test voltages to it, pump off, and read
/// them back through the board's own converters and calibration (hal/comedi_loopback.hpp).
struct ComediLoopback {
  /// `output`: an actuator's name (its valve output) or `supply_pressure` (the power unit's
  /// set-point output), resolved by the loader into `output_kind` and `valve`.
  std::string output;
  enum class Output : std::uint8_t { Valve, SupplyPressure };
  Output output_kind = Output::Valve;
  int valve = 0;              ///< Output::Valve: the actuator's index (its valve_outputs entry)
  ComediChannel input;        ///< device, subdevice, channel, range, aref (its scale is unused)
  double tolerance_v = 0.02;  ///< largest |read - written| that passes
  int line = 0;
  bool operator==(const ComediLoopback&) const = default;
};

enum class ComediPacing : std::uint8_t { Software, Daq };

/// Comedi channel map: one entry per actuator for each quantity, in actuator order.
struct ComediBackendConfig {
  ComediPacing pacing = ComediPacing::Software;
  int pacing_line = 0;  ///< 1-based line of `pacing` (0: not given)
  /// daq: the time between two conversions of a scan (settling across many channels);
  /// 0 lets the board convert as fast as it can.
  int convert_interval_ns = 0;
  std::vector<ComediDeviceExpect> devices;
  std::vector<ComediChannel> valve_outputs;
  std::vector<ComediChannel> displacement_inputs;
  std::vector<ComediChannel> pressure_inputs;
  std::vector<ComediChannel> acceleration_inputs;
  ComediChannel supply_pressure_input;                  ///< supply transducer (Pa per volt)
  std::optional<ComediChannel> supply_pressure_output;  ///< analogue pressure set-point, if any
  ComediDigitalMap digital;
  std::vector<ComediLoopback> loopback;  ///< checked at configure, used by --loopback only
  bool operator==(const ComediBackendConfig&) const = default;
};

enum class BackendKind : std::uint8_t { Sim, Comedi };

struct BackendConfig {
  BackendKind kind = BackendKind::Sim;
  SimBackendConfig sim;
  ComediBackendConfig comedi;
  bool operator==(const BackendConfig&) const = default;
};

// ---- control ---------------------------------------------------------------------------------

/// Three-variable control gains for one DOF (u in valve units, feedback in SI).
struct DofGains {
  double kp = 0.0;    ///< displacement error -> valve, 1/m
  double kv = 0.0;    ///< velocity feedback, s/m
  double ka = 0.0;    ///< acceleration feedback, s^2/m
  double ff_v = 0.0;  ///< command-velocity feed-forward, s/m
  double ff_a = 0.0;  ///< command-acceleration feed-forward, s^2/m
  bool operator==(const DofGains&) const = default;
};

/// Feed-forward of the actuators' Coulomb friction (off at 0 N). Where the commanded piston
/// velocity reverses, the friction force flips by 2 F; the chambers must change their pressure
/// difference by 2 F / A before the piston moves on, and the valve gives that oil ahead of
/// time: the rate of the friction force the command implies, through the oil column's
/// compliance at mid-stroke (servo_controller.hpp).
struct FrictionCompensationConfig {
  double coulomb_n = 0.0;         ///< per actuator, as measured on the rig (0: off)
  double smoothing_mps = 2.0e-3;  ///< width of the reversal in commanded velocity
  bool operator==(const FrictionCompensationConfig&) const = default;
};

struct ServoConfig {
  std::array<DofGains, kDofs> gains{};   ///< per DOF: x y z roll pitch yaw
  double force_balance_gain = 0.0;       ///< null-space load pressure -> valve, 1/Pa
  double valve_limit = 1.0;              ///< clamp of the normalised valve command
  double arm_ramp_s = 1.0;               ///< bumpless ramp from hold to a drive
  double velocity_filter_hz = 200.0;     ///< differentiator roll-off of the LVDT velocity
  double acceleration_filter_hz = 40.0;  ///< low-pass of the acceleration feedback
  /// What `set` may make of each gain at run time (every DOF): [0, max]. Left out, 3 times
  /// the largest configured gain of that kind (feed-forward: at least 2).
  DofGains gain_max{-1, -1, -1, -1, -1};
  /// `set` refuses gains whose loop keeps less than this common factor to instability
  /// (control/tuning/loop_stability.hpp); the shipped gains have 1.94.
  double min_gain_margin = 1.5;
  FrictionCompensationConfig friction_compensation;
  bool operator==(const ServoConfig&) const = default;
};

struct LimitsConfig {
  Vec3 displacement_m{0.1, 0.1, 0.08};  ///< peak translation per axis
  Vec3 velocity_mps{0.6, 0.6, 0.5};
  Vec3 acceleration_g{1.5, 1.5, 1.2};
  double rotation_rad = 0.02;
  double valve_command = 0.95;  ///< predicted peak valve command allowed before a run
  bool operator==(const LimitsConfig&) const = default;
};

struct RealtimeConfig {
  int priority = 80;               ///< SCHED_FIFO priority of the servo thread (51..98)
  int cpu = -1;                    ///< CPU to pin the servo thread to; -1 leaves it free
  bool require = false;            ///< refuse to start without SCHED_FIFO + mlockall
  int max_consecutive_misses = 5;  ///< this many missed periods in a row latch a fault
  bool operator==(const RealtimeConfig&) const = default;
};

/// What the servo thread is sized for (its buffers are fixed at compile time; the loader
/// refuses a rig beyond them rather than let the excess be silently ignored). Channels: every
/// degree of freedom of the largest array.
inline constexpr int kMaxRigTables = 4;
inline constexpr int kMaxRigChannels = 6 * kMaxRigTables;
inline constexpr int kMaxRigActuators = 32;
inline constexpr int kMaxTableActuators = 16;

/// A controlled (iterated) channel: the acceleration of one table DOF, in g for a translation
/// and in rad/s^2 for a rotation (channel_unit()).
struct ChannelConfig {
  std::string name;  ///< "X1", "RX1"
  int table = 0;     ///< index into RigConfig::tables
  Dof dof = Dof::X;  ///< in the config, x y z rx ry rz
  bool operator==(const ChannelConfig&) const = default;
};

struct IdentificationConfig {
  std::array<double, 2> band_hz{0.1, 20.0};
  double duration_s = 120.0;
  double excitation_rms_g = 0.05;      ///< acceleration-equivalent RMS per translation channel
  double excitation_rms_radps2 = 0.3;  ///< angular acceleration RMS per rotation channel
  double fade_s = 2.0;                 ///< fade in/out of the excitation
  double noise_duration_s = 10.0;      ///< background-noise run (outputs held)
  int segment = 4096;                  ///< Welch segment length, samples
  double overlap = 0.5;                ///< Welch overlap fraction (0..0.9)
  double coherence_min = 0.8;          ///< multiple coherence gate in band
  bool refuse_low_coherence = false;   ///< refuse (true) or warn (false) below the gate
  double rcond = 1e-3;                 ///< SVD threshold of the regularised inverse
  std::uint64_t seed = 7;
  bool operator==(const IdentificationConfig&) const = default;
};

/// Adaptive: the paper's per-line complex Broyden with learning runs (two runs per iteration).
/// Traditional: D_k+1 = D_k + alpha J0 E_k. Secant: every run a control run; the secant pairs
/// of consecutive runs estimate the FRF's model error over bands of lines (secant_kernels.hpp).
enum class IterationMethod : std::uint8_t { Adaptive, Traditional, Secant };

/// Every method, in the order the protocol and the config list them.
inline constexpr std::array<IterationMethod, 3> kIterationMethods{
    IterationMethod::Adaptive, IterationMethod::Traditional, IterationMethod::Secant};
/// The one spelling of a method in files, on the socket and on the command line.
const char* iteration_method_name(IterationMethod m);
std::optional<IterationMethod> iteration_method_from_name(std::string_view name);

struct IterationConfig {
  IterationMethod method = IterationMethod::Secant;
  std::array<double, 2> band_hz{0.1, 20.0};
  double gain = 0.5;                ///< traditional alpha (real)
  double learning_gain = 0.2;       ///< adaptive learning-run gain (real)
  double tolerance = 1e-5;          ///< per-line freeze threshold on ||E|| / ||R||
  double max_alpha = 2.0;           ///< clamp on |alpha_k|
  double broyden_min_cos = 1e-6;    ///< skip Broyden where |s^H J y| < this * ||s|| ||J y||
  double noise_floor_factor = 3.0;  ///< lines/responses within this factor of noise are held
  double lead_s = 1.0;              ///< quiet lead-in/lead-out padding
  bool scale_to_limits = false;     ///< scale a drive down to the limits instead of refusing
  /// Line whose alpha_k and impedance diagonal each summary.json entry keeps (the paper's
  /// Figs. 15-17 plot 14.947 Hz).
  double probe_hz = 14.947;
  double secant_band_hz = 1.0;     ///< secant: width of a band of lines sharing one model error
  double secant_first_gain = 1.0;  ///< secant: gain of the first step, before any secant pair
  bool operator==(const IterationConfig&) const = default;
};

struct DaemonConfig {
  std::string socket_path = "/run/shaketabled/shaketabled.sock";
  std::string socket_group;  ///< group owning the socket (mode 0660); empty: none
  std::string data_dir = "/var/lib/shaketabled";
  std::vector<std::string> motion_users;  ///< may move the table (root always may)
  std::vector<std::string> motion_groups;
  double watchdog_progress_s = 1.0;  ///< RT loop must advance within this to ping systemd
  /// The operator socket's connections at once and per user (daemon/lib/admission.hpp).
  int max_connections = 128;
  int max_connections_per_user = 16;
  double first_request_timeout_s = 30.0;  ///< a connection that sends nothing is closed
  bool operator==(const DaemonConfig&) const = default;
};

/// What a campaign keeps of each run besides the iterated channels (daemon/jobs/run_files.hpp).
struct RecordingConfig {
  /// Every actuator's displacement and command, load pressure and valve command, and the
  /// supply pressure, in each run's HDF5 file.
  bool actuator_signals = true;
  int actuator_every = 1;  ///< keep every n-th sample of them (1: the loop rate)
  bool operator==(const RecordingConfig&) const = default;
};

struct RigConfig {
  std::string source_file;  ///< file it was loaded from
  std::string source_text;  ///< that file's text as loaded (a campaign keeps a copy)
  std::string name;
  double fs_hz = 1000.0;
  double gravity_mps2 = 9.80665;
  HydraulicsConfig hydraulics;
  ActuatorModelConfig actuator;
  std::vector<TableConfig> tables;
  std::optional<SpecimenConfig> specimen;  ///< absent on the bare rig
  SensorsConfig sensors;
  BackendConfig backend;
  ServoConfig servo;
  LimitsConfig limits;
  RealtimeConfig realtime;
  SafetyConfig safety;  ///< what the servo thread trips on (safety_config.hpp)
  std::vector<ChannelConfig> channels;
  IdentificationConfig identification;
  IterationConfig iteration;
  RecordingConfig recording;
  DaemonConfig daemon;

  /// Total actuator count over all tables.
  [[nodiscard]] int actuator_count() const;
  /// Global actuator index of `name`, or -1.
  [[nodiscard]] int actuator_index(const std::string& actuator_name) const;
  bool operator==(const RigConfig&) const = default;
};

/// The iterated channels' names, in config order (the columns of every drive and response).
std::vector<std::string> channel_names(const RigConfig& rig);
/// The actuators' names in global actuator order (table by table).
std::vector<std::string> actuator_names(const RigConfig& rig);

}  // namespace shake::config
