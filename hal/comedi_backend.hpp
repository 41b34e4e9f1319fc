// ComediBackend: the HAL over Comedi DAQ boards (comedilib C API).
//
// configure() opens every device of backend.comedi once, checks it against the config (the
// start-up check, comedi_startup_check.hpp: every mismatch listed, nothing bound), chooses each
// channel's converter (comedi_conversion.hpp: the board's calibration where it has one) and
// lays out, per device, one instruction list of its inputs and one of its outputs
// (comedi_device_io.hpp). The tick is then one comedi_do_insnlist per device and direction
// (4 ioctls on the shipped rig, where per-channel reads took 65) and the arithmetic below:
//   inputs:   value = polarity * scale * volts + offset;  NaN at either end of the converter
//             (the safety monitor trips on it: a saturated LVDT is not a full-stroke reading)
//   outputs:  volts = null_v + polarity * scale * (command + offset), held inside the range
// Digital lines (backend.comedi.digital, each optional): the e-stop input (active low) and the
// pressure-OK input go into every frame; the pump-enable and high-pressure solenoid outputs
// follow the supply set-point while Active (pump: set-point > 0; solenoid: above the low
// pressure) and are off in every other state.
// Pacing (backend.comedi.pacing): `software` reads the inputs by instructions when the CPU's
// clock starts the tick; `daq` runs a hardware-timed scan of every analogue input on their
// one input subdevice (comedi_scan.hpp), started at configure: the end of each scan starts
// the tick (paces(), wait_next_period()), read() takes that scan from the buffer, and the
// digital inputs and all outputs stay instruction lists. A buffer overflow and a scan clock
// that stops (no scan within two periods: the board's watchdog) latch Error, valves to null.
// Safe state (valves at null_v, pump and solenoid off) on deactivate, on an I/O error (where
// the board still answers), on release and destruction. A crash runs no code: the boards
// hold their last output; docs/safety.md, "What the software cannot do", says what the
// interlock must then do.
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hal/backend.hpp"
#include "hal/comedi_conversion.hpp"
#include "hal/comedi_device_io.hpp"
#include "hal/comedi_front_end.hpp"
#include "hal/comedi_scan.hpp"

namespace shake::hal {

class ComediBackend final : public Backend {
 public:
  ComediBackend() = default;
  /// `read_only` (--probe): configure and read only; nothing is ever written to a board, not
  /// even the null of the valves, and no digital line is given a direction.
  explicit ComediBackend(bool read_only) : read_only_(read_only) {}
  /// Where configure() reads /sys for `pci_slot` ("": this machine; tests give a tree).
  void set_sysfs_root(std::string root) { sysfs_root_ = std::move(root); }
  ~ComediBackend() override;

  /// One mapped channel as configure() bound it, for --probe and tests. Non-RT.
  struct ChannelReport {
    std::string key;     ///< e.g. "backend.comedi.displacement_inputs[3] (T1_Z4)"
    std::string device;  ///< path
    unsigned subdevice = 0, channel = 0, range = 0;
    double range_min_v = 0, range_max_v = 0;
    CalSource cal = CalSource::Nominal;
    std::string cal_file;  ///< the board's calibration file ("": none)
    bool output = false;
  };
  [[nodiscard]] const std::vector<ChannelReport>& channels() const { return reports_; }

  /// The last read() of each mapped input, in volts and in its unit, in channels() order
  /// (outputs read NaN). Non-RT.
  struct Reading {
    double volts = 0, value = 0;
  };
  [[nodiscard]] std::vector<Reading> readings() const;
  /// The devices as opened: path, driver and board names.
  struct DeviceReport {
    std::string path, driver, board;
    comedi_t* handle = nullptr;
    const BoardCalibration* calibration = nullptr;
  };
  [[nodiscard]] std::vector<DeviceReport> devices() const;
  /// A commissioning loopback as configure bound it (backend.comedi.loopback). Non-RT.
  struct LoopbackReport {
    std::string key;         ///< "backend.comedi.loopback[2]"
    std::string output_key;  ///< the output's key, e.g. "backend.comedi.valve_outputs[0] (T1_Z1)"
    std::string input_place; ///< "/dev/comedi2 subdevice 0 channel 56"
    double out_min_v = 0, out_max_v = 0, in_min_v = 0, in_max_v = 0;
    double null_v = 0;       ///< the output's safe-state volts (a valve's null, no pressure)
    double tolerance_v = 0;
  };
  [[nodiscard]] const std::vector<LoopbackReport>& loopbacks() const { return loopback_reports_; }
  /// Inactive, software pacing, not read-only: writes `volts` to loopback `i`'s output (every
  /// other output in its safe state), reads its input `samples` times, and puts the outputs
  /// back in their safe state. `mean_v`: the readings' mean (NaN when one read at either end
  /// of the converter). Nullopt, or what failed. Non-RT (comedi_loopback.hpp runs it).
  [[nodiscard]] std::optional<std::string> loopback_measure(std::size_t i, double volts,
                                                            int samples, double& mean_v);
  /// `pacing: daq`: the hardware-timed scan as the board accepted it (null otherwise).
  [[nodiscard]] const ComediScan* scan() const { return scan_.get(); }
  [[nodiscard]] bool paces() const override { return scan_ != nullptr && !read_only_; }

 protected:
  std::optional<std::string> do_configure(const config::RigConfig& rig,
                                          std::vector<std::string>& names) override;
  void do_release() override;
  std::optional<std::string> do_activate() override;
  void do_hold_null() noexcept override;
  IoStatus do_read(SensorFrame& frame) override;
  PeriodWait do_wait_next_period() override;
  IoStatus do_write(const std::array<double, kMaxActuators>& valve, int count) override;
  [[nodiscard]] std::string describe_rt_failure() const override;

 private:
  struct AnalogIn {
    int device = 0, slot = 0, report = -1;
    bool scanned = false;  ///< pacing: daq: `slot` is its place in the hardware-timed scan
    lsampl_t* raw = nullptr;
    Conversion conv;
    double gain = 1, offset = 0;
  };
  struct AnalogOut {
    int device = 0, slot = 0;
    lsampl_t* raw = nullptr;
    Conversion conv;
    double gain = 1, offset = 0, null_v = 0;
  };
  struct Digital {
    int device = 0, slot = 0;
    lsampl_t* word = nullptr;  ///< INSN_BITS data: [0] mask, [1] bits
    unsigned bit = 0;
    bool active_low = false;
  };

  /// The device's index, opening it on first use; -2: it failed to open now (the problem is
  /// the last of problems_), -1: it failed before.
  int device_index(const std::string& path);
  /// Binds one analogue channel (`in` or `out`); a problem goes to problems_. false: none bound.
  /// Records a bound channel for the map-wide front-end check (check_front_end).
  void note_use(const std::string& where, int dev, int subdevice, int channel, bool analog,
                config::ComediAref aref);
  /// Neither `in` nor `out`: the channel is only checked and its converter made, into
  /// `checked` (a loopback's input).
  bool bind_analog(const std::string& key, const config::ComediChannel& c, AnalogIn* in,
                   AnalogOut* out, Conversion* checked = nullptr);
  void bind_inputs(const char* key, const std::vector<config::ComediChannel>& map,
                   const std::vector<std::string>& names, std::vector<AnalogIn>& out);
  /// backend.comedi.loopback: each input checked like the mapped ones (not read by the tick),
  /// each output taken from the bound outputs. A problem goes to problems_.
  void bind_loopbacks(const config::ComediBackendConfig& m);
  void bind_digital(const char* key, const std::optional<config::ComediDigital>& d, bool output,
                    std::optional<Digital>& out);
  void resolve_pointers();
  /// pacing: daq: the scan of every analogue input, checked by the board. A problem goes to
  /// problems_.
  void setup_scan(const config::ComediBackendConfig& m);
  void set_outputs(const std::array<double, kMaxActuators>& valve, int count, bool hydraulics,
                   double supply_pa) noexcept;
  bool write_devices() noexcept;
  /// RT: a digital output asserted or not (its active_low applied) in its INSN_BITS word.
  static void set_line(const std::optional<Digital>& d, bool on) noexcept;
  void note_failure(int device, bool write) noexcept;

  std::vector<std::unique_ptr<ComediDeviceIo>> devices_;
  std::vector<BoardCalibration> calibrations_;       // per device
  std::vector<config::ComediDeviceExpect> expected_;  // the config's devices, while configuring
  std::vector<std::string> device_keys_;             // per device: the keys it carries
  std::vector<ChannelReport> reports_;
  std::vector<std::string> problems_;  // configure: every mismatch, reported together
  std::string sysfs_root_;
  std::vector<ChannelUse> uses_;       // configure: every mapped channel, for the front end
  std::vector<std::string> unopened_;  // configure: devices that would not open
  // configure: per device path, the subdevices the config uses, locked when it opens
  std::vector<std::pair<std::string, std::vector<unsigned>>> lock_plan_;
  [[nodiscard]] std::optional<std::string> lock_subdevices(ComediDeviceIo& dev);
  /// The calibration `entry` (the device's place `index` in the config, or null when it is
  /// not listed) names for `dev`, into `cal`; a problem goes to problems_. Locks the caldacs.
  void load_calibration(ComediDeviceIo& dev, const config::ComediDeviceExpect* entry, int index,
                        BoardCalibration& cal);
  /// comedi_lock of one subdevice; what refused it, named.
  [[nodiscard]] static std::optional<std::string> lock_one(ComediDeviceIo& dev, unsigned sub);
  std::string file_;
  std::vector<AnalogIn> displacement_, pressure_, acceleration_;
  AnalogIn supply_in_;
  std::vector<AnalogOut> valves_;
  std::optional<AnalogOut> supply_out_;
  std::optional<Digital> estop_, pressure_ok_, pump_, hp_solenoid_, heartbeat_;
  struct Loopback {
    int out_device = 0, in_device = 0;
    unsigned out_sub = 0, out_chanspec = 0, in_sub = 0, in_chanspec = 0;
    Conversion out_conv, in_conv;
  };
  std::vector<Loopback> loopbacks_;
  std::vector<LoopbackReport> loopback_reports_;
  bool heartbeat_level_ = false;  ///< flipped by every tick's write (the relay's charge pump)
  // pacing: daq: the inputs' place in the scan (device, subdevice, chanspec), the scan itself,
  // and whether the last wait left a scan that read() has not taken yet.
  struct ScanEntry {
    int device = 0;
    unsigned subdevice = 0, chanspec = 0;
    std::string key;
  };
  bool daq_ = false;
  std::vector<ScanEntry> scan_entries_;
  std::unique_ptr<ComediScan> scan_;
  int scan_device_ = -1;
  bool scan_fresh_ = false;
  std::atomic<bool> failed_on_scan_{false};
  double low_pressure_pa_ = 0;
  bool read_only_ = false;
  double period_s_ = 1e-3;
  std::uint64_t reads_ = 0;
  // The RT failure: which device, which direction, comedilib's errno (described off-thread).
  std::atomic<int> failed_device_{-1};
  std::atomic<bool> failed_on_write_{false};
  std::atomic<int> failed_errno_{0};
};

}  // namespace shake::hal
