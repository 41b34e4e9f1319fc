// ComediScan: the hardware-timed analogue-input command of `pacing: daq` on one subdevice.
//
// setup() builds the command (start_src TRIG_NOW, scan_begin_src TRIG_TIMER at the loop
// period, convert_src TRIG_TIMER at the configured interval or as fast as the board allows,
// else TRIG_NOW, scan_end_arg =
// the mapped inputs, stop_src TRIG_NONE, CMDF_WAKE_EOS so that the reader wakes at each end
// of scan) and checks it with comedi_command_test; an error names the device and what the
// board changed. start() makes the scanned subdevice the file's read subdevice (as
// comedilib's demo/cmd.c does: read() takes the buffer of that subdevice, comedi_fops.c), then
// runs it; the buffer then fills one scan per period by the board's
// own clock. wait() blocks (ppoll on comedi_fileno, then read()) until at least one complete
// scan is there and keeps the newest: older complete scans are skipped periods. A buffer
// overflow (read() fails with EPIPE), an acquisition that ended (read() returns 0) and no scan
// by the watchdog deadline (two periods after a scan was last taken) are failures; the RT path
// keeps only their kind and errno (describe() words them off the servo thread).
#pragma once

#include <comedilib.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace shake::hal {

class ComediScan {
 public:
  enum class Failure : std::uint8_t { None, Stalled, Overrun, Ended, Io };

  struct Wait {
    bool ok = true;
    bool waited = false;        ///< blocked for the scan (it ended during the wait)
    std::uint64_t skipped = 0;  ///< complete scans older than the one kept
    std::uint32_t calls = 0;    ///< ppoll() and read() calls made
  };

  /// The command for `chanspecs` on `subdevice` of `dev` at one scan per `period_ns`, the
  /// conversions `convert_ns` apart (0: as fast as the board converts); the board's own
  /// command_test judges it, and an interval it would round is refused with the one it
  /// offers. Nothing runs yet. Non-RT.
  [[nodiscard]] std::optional<std::string> setup(comedi_t* dev, const std::string& path,
                                                 unsigned subdevice,
                                                 const std::vector<unsigned>& chanspecs,
                                                 std::int64_t period_ns,
                                                 std::int64_t convert_ns = 0);
  /// comedi_command. Non-RT.
  [[nodiscard]] std::optional<std::string> start();
  /// comedi_cancel (idempotent). Non-RT, and not concurrently with wait().
  void cancel() noexcept;

  /// Blocks until a complete scan is there (RT: ppoll and read on the device, no allocation).
  Wait wait() noexcept;
  /// The newest complete scan, one word per channel in chanspec order (valid after setup()).
  [[nodiscard]] lsampl_t* word(int slot) { return &scan_[static_cast<std::size_t>(slot)]; }
  [[nodiscard]] std::size_t channels() const { return scan_.size(); }
  [[nodiscard]] const comedi_cmd& command() const { return cmd_; }
  [[nodiscard]] std::int64_t convert_ns() const { return cmd_.convert_arg; }

  [[nodiscard]] Failure failure() const { return failure_; }
  /// The failure in words (device, what happened, the errno's text). Non-RT.
  [[nodiscard]] std::string describe() const;

 private:
  bool fail(Failure f, int err) noexcept;
  /// Moves the complete scans in staging to scan_ (keeping the newest) and the partial rest
  /// to the front; returns how many complete scans there were.
  std::uint64_t take_scans() noexcept;

  comedi_t* dev_ = nullptr;
  std::string path_;
  int fd_ = -1;
  bool running_ = false;
  comedi_cmd cmd_{};
  std::vector<unsigned> chanlist_;
  std::size_t sample_bytes_ = 2;  ///< sampl_t, or lsampl_t on an SDF_LSAMPL subdevice
  std::size_t scan_bytes_ = 0;
  std::int64_t period_ns_ = 0;
  std::int64_t last_scan_ns_ = 0;       ///< when a scan was last taken (the watchdog's start)
  std::vector<unsigned char> staging_;  ///< bytes read, a partial scan at the front between waits
  std::size_t staged_ = 0;
  std::vector<lsampl_t> scan_;
  Failure failure_ = Failure::None;
  int errno_ = 0;
};

}  // namespace shake::hal
