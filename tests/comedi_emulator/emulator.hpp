// The emulated Comedi devices of one process: the boards of a rig file, the simulated rig
// behind them and the injected faults (docs/commissioning.md, "The emulated board").
//
// Set up from the environment at the first comedi_open, or again by shake_emu_reset():
//   SHAKE_EMU_RIG     the rig YAML: its backend.comedi.devices give the boards (by board name),
//                     its channel map says which pin is which signal of plant_sim
//   SHAKE_EMU_PLANT   0: no plant (a test sets input pins and reads output pins itself)
//   SHAKE_EMU_FAULTS  ';'-separated faults:
//     missing=DEV             comedi_open(DEV) fails (ENOENT), as without the board
//     board=DEV:NAME          DEV reports board NAME
//     fail_ioctl=DEV@N        from DEV's N-th instruction list on, every list fails (EIO)
//                             until DEV is closed and reopened (a reset recovers)
//     fail_ioctl_sticky=DEV@N the same, and reopening DEV fails too (still broken)
//     etime_at=DEV@N          the N-th instruction list's analogue read never completes its
//                             conversion: that list fails with ETIME (ni_mio_common.c's
//                             ni_ai_insn_read gives up on the FIFO so), the instructions
//                             before it in the list having run; the next list works
//     unplug_at=DEV@N         from DEV's N-th instruction list on the board is gone: every
//                             list fails with ENODEV, and so does reopening it (comedi_fops.c
//                             on a detached device)
//     stuck=DEV:SUB:CHAN      that input repeats its last sample for ever
//     estop_at=N              the e-stop line (rig file's digital.estop) asserts at plant
//                             tick N and the pump stops (the interlock's own action)
//     estop_release_at=N      and is released again at plant tick N (the button pulled out,
//                             the cut wire reconnected)
//     loopback_open=K         the K-th backend.comedi.loopback's wire is cut: its input
//                             reads 0 V (each loopback's input pin otherwise carries its
//                             output pin's volts, as the lab's wire does)
//   SHAKE_EMU_DUMP    a folder: at each comedi_close, the device's output pins are written
//                     to DUMP/<device name>.pins ("ao SUB CHAN VOLTS", "dio SUB BITS", "writes N"),
//                     so a test can see what the boards hold after the daemon has exited
//   SHAKE_EMU_COST    "ioctl_us=X,chan_us=Y": each instruction list or per-channel call
//                     busy-waits X us plus Y us per channel (bench: a board's cost modelled)
//   SHAKE_EMU_SCAN_CLOCK  what times a hardware-timed scan (comedi_command, emu_command.cpp):
//                     `tick` (default): the board's clock is the plant's tick: a reader that
//                     waits (ppoll) on an empty buffer gets the next scan at once (virtual
//                     time); `wall` or `wall:S`: a board thread scans every scan_begin_arg
//                     (times S: an oscillator S times slower) on CLOCK_MONOTONIC
// Faults of the hardware-timed scan (SHAKE_EMU_FAULTS), counted in scans from the command:
//     scan_overrun_at=DEV@N   at scan N the buffer overflows: the acquisition stops and read()
//                             fails with EPIPE once the buffer is drained, as comedi's does
//     scan_stall_at=DEV@N     after scan N the board's scan clock stops (no more scans)
//   each once: the next command (a reconfigure, what `reset` does) scans normally
// The plant ticks at the first analogue input read after outputs were written: one servo
// tick (read, law, write) is one plant tick, in the plant's own time (as fast as the caller
// runs); with a hardware-timed scan running, it ticks at each scan instead. A backend's configure()
// writes the valves' null once, so its first read already sees the plant one tick on.
#pragma once

#include <comedilib.h>

#include <atomic>
#include <cerrno>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "config/rig_config.hpp"
#include "emu_board.hpp"
#include "watchdog_relay.hpp"

namespace shake::emu {

class RigLink;

/// A hardware-timed scan (comedi_command) and its buffer: a pipe, whose read end is the
/// device's comedi_fileno, so that the backend's ppoll and read are real system calls.
struct EmuCommand {
  bool running = false;
  comedi_cmd cmd{};
  std::vector<unsigned> chanlist;
  int read_fd = -1, write_fd = -1;
  std::atomic<unsigned long> written{0}, taken{0};  ///< bytes into / out of the buffer
  std::atomic<bool> overrun{false};
  long scans = 0;  ///< since the command started
  unsigned long commands = 0;
  long stall_at = -1, overrun_at = -1;  ///< injected, in scans from the command's start
  bool stall_fired = false;             ///< a fired stall is gone at the next command (reset)
  std::thread clock;                    ///< `wall`: the board's scan clock
  std::atomic<bool> clock_stop{false};
  const void* owner = nullptr;  ///< the handle that started it (comedi_fops.c: s->busy)
};

struct EmuDevice {
  std::string path;
  EmuCommand command;
  EmuBoard board;
  bool open = false;     ///< some handle has it open
  int open_handles = 0;  ///< comedi_open calls not yet closed (each is its own file)
  bool missing = false;
  long fail_from = -1;       ///< instruction-list index from which lists fail (-1: never)
  bool fail_sticky = false;  ///< reopening fails too
  bool failing = false;      ///< failing now
  int fail_errno = EIO;      ///< what a failing list (and a sticky reopen) returns
  long etime_at = -1;        ///< instruction-list index whose analogue read times out (-1: none)
  unsigned long insnlists = 0, insns = 0, channel_calls = 0, opens = 0;
  unsigned long writes = 0;  ///< calls that changed an output pin or a line's direction
};

struct Cost {
  double ioctl_us = 0, chan_us = 0;
};

struct ScanClock {
  bool wall = false;
  double scale = 1.0;
};

class Emulator {
 public:
  static Emulator& instance();
  std::mutex& mutex() { return mutex_; }

  /// (Re)builds everything from the environment, `faults` replacing SHAKE_EMU_FAULTS if given.
  void reset(const char* faults);
  void ensure_started();

  EmuDevice* find(const std::string& path);
  std::vector<std::unique_ptr<EmuDevice>>& devices() { return devices_; }
  [[nodiscard]] const Cost& cost() const { return cost_; }
  [[nodiscard]] const ScanClock& scan_clock() const { return scan_clock_; }
  RigLink* rig() { return rig_.get(); }
  WatchdogRelay& relay() { return relay_; }
  void add_fault(const std::string& spec);
  /// The analogue subdevice of DEV:SUB holding channel CHAN, or null.
  EmuSubdevice* pin_subdevice(const std::string& device, int subdevice, int channel);
  [[nodiscard]] const std::string& setup_error() const { return setup_error_; }

 private:
  Emulator() = default;
  std::mutex mutex_;
  bool started_ = false;
  std::vector<std::unique_ptr<EmuDevice>> devices_;
  std::unique_ptr<RigLink> rig_;
  WatchdogRelay relay_;
  Cost cost_;
  ScanClock scan_clock_;
  std::string setup_error_;
  long estop_at_ = -1;
  /// backend.comedi.loopback: each input pin wired to its output pin (the lab's wire).
  void wire_loopbacks(const config::ComediBackendConfig& m);
  /// Per loopback, in the rig file's order: its input pin (null: not on an emulated board).
  struct Pin {
    EmuSubdevice* sub = nullptr;
    unsigned channel = 0;
  };
  std::vector<Pin> loopback_inputs_;
};

/// comedilib's errno of this thread; fail() sets it and returns -1.
extern thread_local int g_errno;
int fail(int e);
/// The converter: the raw sample of an analogue input pin (a stuck input repeats itself).
lsampl_t adc(EmuSubdevice& s, unsigned chan, unsigned range);
/// Ends the device's hardware-timed scan, if any (comedi_cancel, comedi_close, reset). Takes
/// the emulator's mutex itself: call it without.
void stop_command(EmuDevice& d);
/// The device's buffer (pipe), created once per device; forget closes it (emulator's mutex held).
int command_fd(EmuDevice& d);
void forget_command_fd(EmuDevice& d);

/// SHAKE_EMU_DUMP: the output pins of `d` to a file (nothing if unset).
void dump_pins(const EmuDevice& d);

/// Busy-waits the modelled cost of one driver call touching `channels` channels.
void spend(const Cost& c, unsigned channels);

}  // namespace shake::emu

/// comedilib's handle: the emulated device it opened.
struct comedi_t_struct {
  shake::emu::EmuDevice* dev;
  int read_subdev = -1;  ///< COMEDI_SETRSUBD of this file; -1: the device's default
};

/// The subdevice whose buffer read() on this file takes (COMEDI_SETRSUBD, else the default).
int read_subdevice_of(const comedi_t_struct& it);
