// The emulated boards' hardware-timed input (emulator.hpp, SHAKE_EMU_SCAN_CLOCK): comedi_command,
// comedi_command_test and comedi_cancel as ni_pcimio answers them for an M-series AI subdevice,
// the buffer as a pipe (comedi_fileno is its read end), and ppoll and read interposed for that
// fd only: ppoll makes the `tick` clock scan on demand, read fails with EPIPE after an overflow
// as comedi's read does. Every other fd goes straight to libc.
#include <comedilib.h>
#include <dlfcn.h>
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "emu_rig.hpp"
#include "emulator.hpp"

#define SHAKE_EMU_API extern "C" __attribute__((visibility("default")))

namespace shake::emu {
namespace {

constexpr unsigned kTimebaseNs = 50;  // ni_pcimio's 20 MHz timebase
constexpr int kMaxFd = 4096;
std::array<std::atomic<EmuDevice*>, kMaxFd> g_fd_device{};

using ReadFn = ssize_t (*)(int, void*, size_t);
using PpollFn = int (*)(pollfd*, nfds_t, const timespec*, const sigset_t*);
ReadFn real_read() {
  static const auto f = reinterpret_cast<ReadFn>(dlsym(RTLD_NEXT, "read"));
  return f;
}
PpollFn real_ppoll() {
  static const auto f = reinterpret_cast<PpollFn>(dlsym(RTLD_NEXT, "ppoll"));
  return f;
}
__attribute__((constructor)) void resolve_libc() {
  real_read();
  real_ppoll();
}

EmuDevice* device_of_fd(int fd) {
  return fd >= 0 && fd < kMaxFd ? g_fd_device[static_cast<std::size_t>(fd)].load() : nullptr;
}

EmuSubdevice* ai_of(EmuDevice& d, unsigned sub) {
  if (sub >= d.board.subdevices.size()) return nullptr;
  EmuSubdevice& s = d.board.subdevices[sub];
  return s.type == COMEDI_SUBD_AI && s.ai_speed_ns > 0 ? &s : nullptr;
}

void end_buffer(EmuCommand& c) {
  if (c.write_fd >= 0) close(c.write_fd);  // the reader's ppoll wakes (POLLHUP)
  c.write_fd = -1;
}

/// One scan of the running command (the emulator's mutex held): the plant's tick, then every
/// channel of the list through the converter into the buffer.
void scan(EmuDevice& d) {
  EmuCommand& c = d.command;
  if (!c.running || c.write_fd < 0) return;
  if (c.stall_at >= 0 && c.scans >= c.stall_at) {  // the scan clock stopped
    c.stall_fired = true;
    return;
  }
  if (c.overrun_at >= 0 && c.scans >= c.overrun_at) {
    c.overrun_at = -1;
    c.overrun = true;  // comedi stops an acquisition whose buffer overflowed
    end_buffer(c);
    return;
  }
  Emulator& e = Emulator::instance();
  if (e.rig() != nullptr) e.rig()->before_scan();
  EmuSubdevice& s = d.board.subdevices[c.cmd.subdev];
  const bool wide = (s.flags & SDF_LSAMPL) != 0;
  std::array<unsigned char, 4 * 256> bytes{};
  std::size_t n = 0;
  for (unsigned chanspec : c.chanlist) {
    const lsampl_t raw = adc(s, CR_CHAN(chanspec), CR_RANGE(chanspec));
    if (wide) {
      std::memcpy(bytes.data() + n, &raw, sizeof raw);
      n += sizeof raw;
    } else {
      const auto v = static_cast<sampl_t>(raw);
      std::memcpy(bytes.data() + n, &v, sizeof v);
      n += sizeof v;
    }
  }
  const ssize_t w = write(c.write_fd, bytes.data(), n);
  if (w != static_cast<ssize_t>(n)) {  // the buffer is full: the reader fell behind
    c.overrun = true;
    end_buffer(c);
    return;
  }
  c.written += n;
  ++c.scans;
}

std::int64_t monotonic_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

/// `wall`: the board's oscillator. A thread woken late makes every scan that fell due, as the
/// board's DMA would have delivered them on time while nobody looked.
void wall_clock(EmuDevice* d, std::int64_t period_ns) {
  // A board's clock is hardware: nothing on the CPU delays it. Above the servo thread's
  // SCHED_FIFO priority where the process may (root, CAP_SYS_NICE); else as it comes.
  const sched_param above_servo{90};
  pthread_setschedparam(pthread_self(), SCHED_FIFO, &above_servo);
  std::int64_t next = monotonic_ns() + period_ns;
  while (!d->command.clock_stop.load()) {
    const timespec at{static_cast<time_t>(next / 1'000'000'000),
                      static_cast<long>(next % 1'000'000'000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr) == EINTR) {
    }
    if (d->command.clock_stop.load()) break;
    const std::lock_guard lock(Emulator::instance().mutex());
    for (const std::int64_t now = monotonic_ns(); next <= now; next += period_ns) scan(*d);
  }
}

/// adv_pci1710.c's pci171x_ai_cmdtest: scans back to back (scan_begin TRIG_FOLLOW only), the
/// conversions timed by the 8254 cascade on its 10 MHz base (100 ns steps); 0 or the step.
int test_pci171x_command(const EmuSubdevice& s, comedi_cmd& cmd) {
  int err = 0;
  const auto src = [&](unsigned& v, unsigned allowed) {
    const unsigned kept = v & allowed;
    if (kept == 0 || kept != v) err = 1;
    v = kept;
  };
  src(cmd.start_src, TRIG_NOW | TRIG_EXT);
  src(cmd.scan_begin_src, TRIG_FOLLOW);
  src(cmd.convert_src, TRIG_TIMER | TRIG_EXT);
  src(cmd.scan_end_src, TRIG_COUNT);
  src(cmd.stop_src, TRIG_COUNT | TRIG_NONE);
  if (err != 0) return 1;
  if (cmd.convert_src == TRIG_TIMER && cmd.convert_arg < static_cast<unsigned>(s.ai_speed_ns)) {
    cmd.convert_arg = static_cast<unsigned>(s.ai_speed_ns);
    return 3;
  }
  if (cmd.convert_src == TRIG_TIMER && cmd.convert_arg % 100 != 0) {
    cmd.convert_arg = (cmd.convert_arg + 50) / 100 * 100;
    return 4;
  }
  if (cmd.chanlist == nullptr || cmd.chanlist_len == 0 ||
      cmd.chanlist_len > static_cast<unsigned>(s.n_channels)) {
    return 5;
  }
  return 0;
}

/// ni_pcimio's ai_cmdtest, for the parts the backend uses; 0 or the step that changed `cmd`.
int test_command(EmuDevice& d, comedi_cmd& cmd) {
  EmuSubdevice* s = ai_of(d, cmd.subdev);
  if (s == nullptr) return fail(EIO);
  if (s->rules == EmuSubdevice::CommandRules::Pci171x) return test_pci171x_command(*s, cmd);
  int err = 0;
  const auto src = [&](unsigned& v, unsigned allowed) {
    const unsigned kept = v & allowed;
    if (kept == 0 || kept != v) err = 1;
    v = kept;
  };
  src(cmd.start_src, TRIG_NOW | TRIG_INT | TRIG_EXT);
  src(cmd.scan_begin_src, TRIG_TIMER | TRIG_EXT);
  src(cmd.convert_src, TRIG_TIMER | TRIG_EXT);
  src(cmd.scan_end_src, TRIG_COUNT);
  src(cmd.stop_src, TRIG_COUNT | TRIG_NONE);
  if (err != 0) return 1;
  const auto fix = [&](unsigned& v, unsigned want) {
    if (v != want) err = 3;
    v = want;
  };
  const auto at_least = [&](unsigned& v, unsigned min) {
    if (v < min) {
      v = min;
      err = 3;
    }
  };
  fix(cmd.start_arg, 0);
  at_least(cmd.convert_arg, static_cast<unsigned>(s->ai_speed_ns));
  at_least(cmd.scan_begin_arg, static_cast<unsigned>(s->ai_speed_ns) * cmd.chanlist_len);
  fix(cmd.scan_end_arg, cmd.chanlist_len);
  if (cmd.stop_src == TRIG_NONE) fix(cmd.stop_arg, 0);
  if (err != 0) return 3;
  const auto round = [&](unsigned& v) {
    const unsigned r = (v + kTimebaseNs / 2) / kTimebaseNs * kTimebaseNs;
    if (r != v) err = 4;
    v = r;
  };
  if (cmd.scan_begin_src == TRIG_TIMER) round(cmd.scan_begin_arg);
  if (cmd.convert_src == TRIG_TIMER) round(cmd.convert_arg);
  // ni_ai_cmdtest step 4: a timed scan holds its conversions (scan_begin_arg at least
  // convert_arg x scan_end_arg; the driver raises it).
  if (cmd.scan_begin_src == TRIG_TIMER && cmd.convert_src == TRIG_TIMER &&
      cmd.scan_begin_arg < cmd.convert_arg * cmd.scan_end_arg) {
    cmd.scan_begin_arg = cmd.convert_arg * cmd.scan_end_arg;
    err = 4;
  }
  if (err != 0) return 4;
  if (cmd.chanlist == nullptr || cmd.chanlist_len == 0 || cmd.chanlist_len > 256) return 5;
  for (unsigned i = 0; i < cmd.chanlist_len; ++i) {
    if (CR_CHAN(cmd.chanlist[i]) >= static_cast<unsigned>(s->n_channels) ||
        CR_RANGE(cmd.chanlist[i]) >= s->ranges.size()) {
      return 5;
    }
  }
  return 0;
}

}  // namespace

int command_fd(EmuDevice& d) {
  EmuCommand& c = d.command;
  if (c.read_fd >= 0) return c.read_fd;
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return -1;
  c.read_fd = fds[0];
  c.write_fd = fds[1];
  fcntl(c.write_fd, F_SETFL, O_NONBLOCK);  // a full buffer is an overrun, not a wait
  if (c.read_fd < kMaxFd) g_fd_device[static_cast<std::size_t>(c.read_fd)].store(&d);
  return c.read_fd;
}

void forget_command_fd(EmuDevice& d) {
  EmuCommand& c = d.command;
  if (c.read_fd >= 0 && c.read_fd < kMaxFd) {
    g_fd_device[static_cast<std::size_t>(c.read_fd)].store(nullptr);
  }
  if (c.read_fd >= 0) close(c.read_fd);
  end_buffer(c);
  c.read_fd = -1;
}

void stop_command(EmuDevice& d) {
  EmuCommand& c = d.command;
  c.clock_stop = true;
  if (c.clock.joinable()) c.clock.join();
  const std::lock_guard lock(Emulator::instance().mutex());
  c.running = false;
}

}  // namespace shake::emu

using shake::emu::EmuDevice;
using shake::emu::Emulator;

namespace {

/// comedi_fops.c: `s->lock && s->lock != file` (the caller holds no emulator lock).
bool locked_by_another(comedi_t* it, unsigned subdevice) {
  const std::lock_guard lock(Emulator::instance().mutex());
  const auto& subs = it->dev->board.subdevices;
  if (subdevice >= subs.size()) return false;
  return subs[subdevice].locked_against(it);
}

}  // namespace

SHAKE_EMU_API int comedi_fileno(comedi_t* it) {
  if (it == nullptr || it->dev == nullptr) return shake::emu::fail(EBADF);
  const std::lock_guard lock(Emulator::instance().mutex());
  const int fd = shake::emu::command_fd(*it->dev);
  return fd >= 0 ? fd : shake::emu::fail(errno);
}

SHAKE_EMU_API int comedi_command_test(comedi_t* it, comedi_cmd* cmd) {
  if (it == nullptr || it->dev == nullptr || cmd == nullptr) return shake::emu::fail(EINVAL);
  const std::lock_guard lock(Emulator::instance().mutex());
  return shake::emu::test_command(*it->dev, *cmd);
}

// comedilib's lib/cmd.c: every source offered (TRIG_ANY) to the board's command test, whose
// step 1 masks each to what the board supports.
SHAKE_EMU_API int comedi_get_cmd_src_mask(comedi_t* it, unsigned int subdevice, comedi_cmd* cmd) {
  if (it == nullptr || it->dev == nullptr || cmd == nullptr) return shake::emu::fail(EINVAL);
  *cmd = comedi_cmd{};
  cmd->subdev = subdevice;
  cmd->flags = 0;
  cmd->start_src = cmd->scan_begin_src = cmd->convert_src = cmd->scan_end_src = cmd->stop_src =
      TRIG_ANY;
  const std::lock_guard lock(Emulator::instance().mutex());
  const int rc = shake::emu::test_command(*it->dev, *cmd);
  return rc < 0 ? rc : 0;
}

SHAKE_EMU_API int comedi_command(comedi_t* it, comedi_cmd* cmd) {
  if (it == nullptr || it->dev == nullptr || cmd == nullptr) return shake::emu::fail(EINVAL);
  EmuDevice& d = *it->dev;
  if (locked_by_another(it, cmd->subdev)) return shake::emu::fail(EACCES);
  // comedi_fops.c, do_cmd_ioctl: a command runs on the subdevice for another file: EBUSY.
  if (d.command.running && d.command.owner != it) return shake::emu::fail(EBUSY);
  shake::emu::stop_command(d);
  Emulator& e = Emulator::instance();
  const std::lock_guard lock(e.mutex());
  comedi_cmd checked = *cmd;
  if (shake::emu::test_command(d, checked) != 0) return shake::emu::fail(EINVAL);
  if (d.failing) return shake::emu::fail(EIO);
  shake::emu::EmuCommand& c = d.command;
  // A fresh buffer on the same fd (the backend holds it; the last one may have overflowed).
  if (c.read_fd >= 0) {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) return shake::emu::fail(errno);
    // The backend's file status flags (O_NONBLOCK) belong to the old pipe: carry them over.
    const int flags = fcntl(c.read_fd, F_GETFL);
    dup2(fds[0], c.read_fd);
    close(fds[0]);
    if (flags >= 0) fcntl(c.read_fd, F_SETFL, flags);
    shake::emu::end_buffer(c);
    c.write_fd = fds[1];
    fcntl(c.write_fd, F_SETFL, O_NONBLOCK);
  } else if (shake::emu::command_fd(d) < 0) {
    return shake::emu::fail(errno);
  }
  if (c.stall_fired) c.stall_at = -1;
  c.stall_fired = false;
  c.cmd = checked;
  c.chanlist.assign(cmd->chanlist, cmd->chanlist + cmd->chanlist_len);
  c.cmd.chanlist = c.chanlist.data();
  c.written = 0;
  c.taken = 0;
  c.overrun = false;
  c.scans = 0;
  c.running = true;
  c.owner = it;
  ++c.commands;
  if (e.scan_clock().wall) {
    c.clock_stop = false;
    // A scan that follows the last one lasts its conversions (adv_pci1710's mode 1).
    const double scan_ns = c.cmd.scan_begin_src == TRIG_FOLLOW
                               ? static_cast<double>(c.cmd.convert_arg) * c.cmd.scan_end_arg
                               : static_cast<double>(c.cmd.scan_begin_arg);
    const auto period = static_cast<std::int64_t>(std::llround(scan_ns * e.scan_clock().scale));
    c.clock = std::thread(shake::emu::wall_clock, &d, period);
  }
  return 0;
}

SHAKE_EMU_API int comedi_cancel(comedi_t* it, unsigned int subdevice) {
  if (it == nullptr || it->dev == nullptr) return shake::emu::fail(EINVAL);
  // comedi_fops.c, do_cancel_ioctl: EACCES on another's lock, EBUSY on another's command.
  if (locked_by_another(it, subdevice)) return shake::emu::fail(EACCES);
  if (it->dev->command.running && it->dev->command.owner != it) return shake::emu::fail(EBUSY);
  shake::emu::stop_command(*it->dev);
  return 0;
}

// The buffer's side of the backend's system calls (interposed; other fds untouched).
extern "C" __attribute__((visibility("default"))) ssize_t read(int fd, void* buf, size_t n) {
  EmuDevice* d = shake::emu::device_of_fd(fd);
  // comedi_fops.c, comedi_read: the file reads its read subdevice's buffer, and one that is not
  // running this file's command is EINVAL (nothing is taken from the buffer).
  if (d != nullptr && d->command.running && d->command.owner != nullptr &&
      read_subdevice_of(*static_cast<const comedi_t_struct*>(d->command.owner)) !=
          static_cast<int>(d->command.cmd.subdev)) {
    errno = EINVAL;
    return -1;
  }
  const ssize_t r = shake::emu::real_read()(fd, buf, n);
  if (d == nullptr) return r;
  shake::emu::spend(Emulator::instance().cost(), 0);  // SHAKE_EMU_COST: a driver call
  if (r > 0) d->command.taken += static_cast<unsigned long>(r);
  if (r == 0 && d->command.overrun.load()) {
    errno = EPIPE;  // comedi_read after COMEDI_CB_OVERFLOW, once the buffer is drained
    return -1;
  }
  return r;
}

extern "C" __attribute__((visibility("default"))) int ppoll(pollfd* fds, nfds_t n,
                                                            const timespec* timeout,
                                                            const sigset_t* sigmask) {
  Emulator& e = Emulator::instance();
  for (nfds_t i = 0; i < n; ++i) {
    EmuDevice* d = shake::emu::device_of_fd(fds[i].fd);
    if (d == nullptr) continue;
    shake::emu::spend(e.cost(), 0);  // SHAKE_EMU_COST: a driver call
    if (e.scan_clock().wall) continue;
    // `tick`: the board's clock is the loop's; a reader waiting on an empty buffer gets a scan.
    const std::lock_guard lock(e.mutex());
    if (d->command.written.load() == d->command.taken.load()) shake::emu::scan(*d);
  }
  return shake::emu::real_ppoll()(fds, n, timeout, sigmask);
}
