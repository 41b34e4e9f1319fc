// The comedilib functions the Comedi backend calls, over the emulated devices (emulator.hpp).
// Loaded with LD_PRELOAD, these definitions take the place of libcomedi's; the pure ones that
// touch no device (comedi_to_physical, comedi_from_physical, comedi_get_softcal_converter,
// comedi_to_phys) are not defined here, so the real library's arithmetic runs.
#include <comedilib.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

#include "emu_rig.hpp"
#include "emulator.hpp"

#define SHAKE_EMU_API extern "C" __attribute__((visibility("default")))

namespace {

using shake::emu::EmuDevice;
using shake::emu::Emulator;
using shake::emu::EmuSubdevice;

using shake::emu::adc;
using shake::emu::fail;
using shake::emu::g_errno;

EmuSubdevice* sub_of(comedi_t* it, unsigned subdevice) {
  if (it == nullptr || it->dev == nullptr) return nullptr;
  auto& subs = it->dev->board.subdevices;
  return subdevice < subs.size() ? &subs[subdevice] : nullptr;
}

}  // namespace

thread_local int shake::emu::g_errno = 0;

int shake::emu::fail(int e) {
  g_errno = e;
  return -1;
}

lsampl_t shake::emu::adc(EmuSubdevice& s, unsigned chan, unsigned range) {
  if (s.stuck[chan] != 0) return s.last_raw[chan];
  const comedi_range& r = s.ranges[range];
  const double v = (s.volts[chan] - s.offset_v) / s.gain;
  double raw = std::round((v - r.min) / (r.max - r.min) * static_cast<double>(s.maxdata));
  if (!(raw >= 0)) raw = 0;  // NaN and below: the low rail
  if (raw > s.maxdata) raw = s.maxdata;
  s.last_raw[chan] = static_cast<lsampl_t>(raw);
  return s.last_raw[chan];
}

namespace {

/// One instruction; outputs set `wrote`.
int run(comedi_t* it, comedi_insn& insn, bool& wrote) {
  EmuSubdevice* s = sub_of(it, insn.subdev);
  if (s == nullptr || s->type == COMEDI_SUBD_UNUSED) return fail(EINVAL);
  // comedi_fops.c, parse_insn: "are we locked? (ioctl lock)" -> EACCES for another file.
  if (s->locked_against(it)) return fail(EACCES);
  const unsigned chan = CR_CHAN(insn.chanspec);
  const unsigned range = CR_RANGE(insn.chanspec);
  if (insn.insn == INSN_BITS) {
    if (s->type != COMEDI_SUBD_DIO || insn.n < 2) return fail(EINVAL);
    const std::uint32_t mask = insn.data[0] & s->directions;  // only lines set as outputs
    if (mask != 0) {
      s->bits = (s->bits & ~mask) | (insn.data[1] & mask);
      wrote = true;
    }
    insn.data[1] = s->bits;
    return 0;
  }
  if (chan >= static_cast<unsigned>(s->n_channels)) return fail(EINVAL);
  if (s->type == COMEDI_SUBD_DIO) {
    for (unsigned k = 0; k < insn.n; ++k) {
      if (insn.insn == INSN_READ) insn.data[k] = (s->bits >> chan) & 1u;
    }
    if (insn.insn == INSN_WRITE && insn.n > 0 && ((s->directions >> chan) & 1u) != 0) {
      s->bits = insn.data[insn.n - 1] != 0 ? s->bits | (1u << chan) : s->bits & ~(1u << chan);
      wrote = true;
    }
    return 0;
  }
  if (range >= s->ranges.size()) return fail(EINVAL);
  if (insn.insn == INSN_READ && s->type == COMEDI_SUBD_AI) {
    for (unsigned k = 0; k < insn.n; ++k) insn.data[k] = adc(*s, chan, range);
    return 0;
  }
  if (insn.insn == INSN_WRITE && s->type == COMEDI_SUBD_AO) {
    for (unsigned k = 0; k < insn.n; ++k) {
      const lsampl_t raw = insn.data[k] > s->maxdata ? s->maxdata : insn.data[k];
      s->volts[chan] =
          shake::emu::nominal_volts(s->ranges[range], s->maxdata, raw) * s->gain + s->offset_v;
    }
    wrote = true;
    return 0;
  }
  return fail(EINVAL);
}

/// The tick's input read: an analogue read (the plant steps before it, see emulator.hpp).
bool reads_analog(comedi_t* it, const comedi_insn* insns, unsigned n) {
  for (unsigned i = 0; i < n; ++i) {
    const EmuSubdevice* s = sub_of(it, insns[i].subdev);
    if (s != nullptr && insns[i].insn == INSN_READ && s->type == COMEDI_SUBD_AI) return true;
  }
  return false;
}

/// A list or a per-channel call: the fault, the plant's tick, the instructions.
int execute(comedi_t* it, comedi_insn* insns, unsigned n, bool list) {
  Emulator& e = Emulator::instance();
  // The modelled driver time is the caller's, spent before the board's lock: a scan clock
  // thread must not wait behind it.
  unsigned channels = 0;
  for (unsigned i = 0; i < n; ++i) channels += insns[i].insn == INSN_BITS ? 1 : insns[i].n;
  shake::emu::spend(e.cost(), channels);
  const std::lock_guard lock(e.mutex());
  if (it == nullptr || it->dev == nullptr || !it->dev->open) return fail(EBADF);
  EmuDevice& d = *it->dev;
  const unsigned long index = list ? d.insnlists++ : d.insnlists;
  if (!list) ++d.channel_calls;
  d.insns += n;
  if (d.fail_from >= 0 && static_cast<long>(index) >= d.fail_from) d.failing = true;
  if (d.failing) return fail(EIO);
  if (e.rig() != nullptr && reads_analog(it, insns, n)) e.rig()->before_inputs_read();
  bool wrote = false;
  for (unsigned i = 0; i < n; ++i) {
    // comedi_fops.c, do_insnlist_i: the first failing instruction fails the whole list
    // (the ioctl returns its error, comedilib -1), after the ones before it took effect.
    if (run(it, insns[i], wrote) < 0) {
      if (wrote) ++d.writes;
      return -1;
    }
  }
  if (wrote) ++d.writes;
  if (wrote) e.relay().observe();
  if (wrote && e.rig() != nullptr) e.rig()->outputs_written();
  return list ? static_cast<int>(n) : 1;
}

}  // namespace

SHAKE_EMU_API comedi_t* comedi_open(const char* fn) {
  Emulator& e = Emulator::instance();
  const std::lock_guard lock(e.mutex());
  e.ensure_started();
  EmuDevice* d = fn != nullptr ? e.find(fn) : nullptr;
  if (d == nullptr || d->missing) {
    fail(ENOENT);
    return nullptr;
  }
  if (d->failing && d->fail_sticky) {
    fail(EIO);
    return nullptr;
  }
  if (d->failing) {  // a reopened board answers again (the non-sticky fault)
    d->failing = false;
    d->fail_from = -1;
  }
  d->open = true;
  ++d->open_handles;
  ++d->opens;
  return new comedi_t_struct{d};
}

SHAKE_EMU_API int comedi_close(comedi_t* it) {
  Emulator& e = Emulator::instance();
  // A close ends the acquisition this file started, as the driver's release does
  // (comedi_fops.c, comedi_close: do_cancel where s->busy == file).
  if (it != nullptr && it->dev != nullptr &&
      (it->dev->command.owner == nullptr || it->dev->command.owner == it)) {
    shake::emu::stop_command(*it->dev);
  }
  const std::lock_guard lock(e.mutex());
  if (it == nullptr) return fail(EBADF);
  if (it->dev != nullptr) {
    // ... and drops this file's locks (comedi_close: s->lock == file -> NULL).
    for (auto& s : it->dev->board.subdevices) {
      if (s.locked_by == it) s.locked_by = nullptr;
    }
    if (--it->dev->open_handles <= 0) {
      it->dev->open_handles = 0;
      it->dev->open = false;
      shake::emu::dump_pins(*it->dev);  // what the board holds once the program let go
    }
  }
  delete it;
  return 0;
}

SHAKE_EMU_API int comedi_lock(comedi_t* it, unsigned int subdevice) {
  Emulator& e = Emulator::instance();
  const std::lock_guard lock(e.mutex());
  EmuSubdevice* s = sub_of(it, subdevice);
  if (s == nullptr) return fail(EINVAL);
  // comedi_fops.c, do_lock_ioctl: busy (a command runs) or locked, by anyone: EBUSY.
  const bool busy = it->dev->command.running && it->dev->command.cmd.subdev == subdevice;
  if (busy || s->locked_by != nullptr) return fail(EBUSY);
  s->locked_by = it;
  return 0;
}

SHAKE_EMU_API int comedi_unlock(comedi_t* it, unsigned int subdevice) {
  Emulator& e = Emulator::instance();
  const std::lock_guard lock(e.mutex());
  EmuSubdevice* s = sub_of(it, subdevice);
  if (s == nullptr) return fail(EINVAL);
  // comedi_fops.c, do_unlock_ioctl: EBUSY while a command runs, EACCES for another's lock.
  if (it->dev->command.running && it->dev->command.cmd.subdev == subdevice) return fail(EBUSY);
  if (s->locked_against(it)) return fail(EACCES);
  s->locked_by = nullptr;
  return 0;
}

SHAKE_EMU_API int comedi_errno(void) {
  return g_errno;
}

SHAKE_EMU_API const char* comedi_strerror(int errnum) {
  return std::strerror(errnum);  // comedilib's text for system errors
}

SHAKE_EMU_API void comedi_perror(const char* s) {
  std::fprintf(stderr, "%s: %s\n", s != nullptr ? s : "comedi", std::strerror(g_errno));
}

SHAKE_EMU_API const char* comedi_get_driver_name(comedi_t* it) {
  return it != nullptr && it->dev != nullptr ? it->dev->board.driver.c_str() : nullptr;
}

SHAKE_EMU_API const char* comedi_get_board_name(comedi_t* it) {
  return it != nullptr && it->dev != nullptr ? it->dev->board.board.c_str() : nullptr;
}

SHAKE_EMU_API int comedi_get_n_subdevices(comedi_t* it) {
  if (it == nullptr || it->dev == nullptr) return fail(EBADF);
  return static_cast<int>(it->dev->board.subdevices.size());
}

SHAKE_EMU_API int comedi_get_subdevice_type(comedi_t* it, unsigned int subdevice) {
  const EmuSubdevice* s = sub_of(it, subdevice);
  return s != nullptr ? s->type : fail(EINVAL);
}

SHAKE_EMU_API int comedi_get_subdevice_flags(comedi_t* it, unsigned int subdevice) {
  const EmuSubdevice* s = sub_of(it, subdevice);
  return s != nullptr ? s->flags : fail(EINVAL);
}

namespace {
/// The device's default read subdevice: ni_pcimio sets dev->read_subdev to its AI subdevice,
/// the first (here: the only) one that takes input commands.
int default_read_subdevice(const EmuDevice& d) {
  for (std::size_t i = 0; i < d.board.subdevices.size(); ++i) {
    if ((d.board.subdevices[i].flags & SDF_CMD_READ) != 0) return static_cast<int>(i);
  }
  return -1;
}
}  // namespace

int read_subdevice_of(const comedi_t& it) {
  return it.read_subdev >= 0 ? it.read_subdev : default_read_subdevice(*it.dev);
}

SHAKE_EMU_API int comedi_get_read_subdevice(comedi_t* it) {
  if (it == nullptr || it->dev == nullptr) return fail(EINVAL);
  return read_subdevice_of(*it);
}

// comedi_fops.c, do_setrsubd_ioctl: a subdevice that takes no input command is EINVAL, and a
// file still reading another subdevice's running command is EBUSY.
SHAKE_EMU_API int comedi_set_read_subdevice(comedi_t* it, unsigned int subdevice) {
  if (it == nullptr || it->dev == nullptr) return fail(EINVAL);
  const std::lock_guard lock(Emulator::instance().mutex());
  EmuDevice& d = *it->dev;
  if (subdevice >= d.board.subdevices.size()) return fail(EINVAL);
  const int old = read_subdevice_of(*it);
  if (old == static_cast<int>(subdevice)) return 0;
  if ((d.board.subdevices[subdevice].flags & SDF_CMD_READ) == 0) return fail(EINVAL);
  if (d.command.running && d.command.owner == it && static_cast<int>(d.command.cmd.subdev) == old) {
    return fail(EBUSY);
  }
  it->read_subdev = static_cast<int>(subdevice);
  return 0;
}

SHAKE_EMU_API int comedi_get_n_channels(comedi_t* it, unsigned int subdevice) {
  const EmuSubdevice* s = sub_of(it, subdevice);
  return s != nullptr ? s->n_channels : fail(EINVAL);
}

SHAKE_EMU_API lsampl_t comedi_get_maxdata(comedi_t* it, unsigned int subdevice, unsigned int chan) {
  const EmuSubdevice* s = sub_of(it, subdevice);
  if (s == nullptr || chan >= static_cast<unsigned>(s->n_channels)) {
    fail(EINVAL);
    return 0;
  }
  return s->maxdata;
}

SHAKE_EMU_API int comedi_get_n_ranges(comedi_t* it, unsigned int subdevice, unsigned int chan) {
  const EmuSubdevice* s = sub_of(it, subdevice);
  if (s == nullptr || chan >= static_cast<unsigned>(s->n_channels)) return fail(EINVAL);
  return static_cast<int>(s->ranges.size());
}

SHAKE_EMU_API comedi_range* comedi_get_range(comedi_t* it, unsigned int subdevice,
                                             unsigned int chan, unsigned int range) {
  EmuSubdevice* s = sub_of(it, subdevice);
  if (s == nullptr || chan >= static_cast<unsigned>(s->n_channels) || range >= s->ranges.size()) {
    fail(EINVAL);
    return nullptr;
  }
  return &s->ranges[range];
}

SHAKE_EMU_API int comedi_dio_config(comedi_t* it, unsigned int subd, unsigned int chan,
                                    unsigned int dir) {
  const std::lock_guard lock(Emulator::instance().mutex());
  EmuSubdevice* s = sub_of(it, subd);
  if (s == nullptr || s->type != COMEDI_SUBD_DIO || chan >= static_cast<unsigned>(s->n_channels)) {
    return fail(EINVAL);
  }
  // An INSN_CONFIG through parse_insn (comedi_fops.c): another file's lock refuses it too.
  if (s->locked_against(it)) return fail(EACCES);
  s->directions =
      dir == COMEDI_OUTPUT ? s->directions | (1u << chan) : s->directions & ~(1u << chan);
  return 0;
}

SHAKE_EMU_API int comedi_do_insnlist(comedi_t* it, comedi_insnlist* il) {
  if (il == nullptr) return fail(EFAULT);
  return execute(it, il->insns, il->n_insns, true);
}

SHAKE_EMU_API int comedi_do_insn(comedi_t* it, comedi_insn* insn) {
  if (insn == nullptr) return fail(EFAULT);
  return execute(it, insn, 1, false);
}

SHAKE_EMU_API int comedi_data_read(comedi_t* it, unsigned int subd, unsigned int chan,
                                   unsigned int range, unsigned int aref, lsampl_t* data) {
  comedi_insn insn{};
  insn.insn = INSN_READ;
  insn.n = 1;
  insn.data = data;
  insn.subdev = subd;
  insn.chanspec = CR_PACK(chan, range, aref);
  return execute(it, &insn, 1, false);
}

SHAKE_EMU_API int comedi_data_write(comedi_t* it, unsigned int subd, unsigned int chan,
                                    unsigned int range, unsigned int aref, lsampl_t data) {
  comedi_insn insn{};
  insn.insn = INSN_WRITE;
  insn.n = 1;
  insn.data = &data;
  insn.subdev = subd;
  insn.chanspec = CR_PACK(chan, range, aref);
  return execute(it, &insn, 1, false);
}

// ---- calibration ------------------------------------------------------------------------
// The soft-calibrated subdevices get a calibration "file" that corrects the emulated gain and
// offset exactly; comedilib's own comedi_get_softcal_converter then reads it.

namespace {
constexpr const char* kCalPrefix = "emulated-calibration:";

comedi_polynomial_t* linear(double c0, double c1) {
  auto* p = static_cast<comedi_polynomial_t*>(std::calloc(1, sizeof(comedi_polynomial_t)));
  p->order = 1;
  p->coefficients[0] = c0;
  p->coefficients[1] = c1;
  return p;
}
}  // namespace

SHAKE_EMU_API char* comedi_get_default_calibration_path(comedi_t* it) {
  if (it == nullptr || it->dev == nullptr) return nullptr;
  const std::string path = kCalPrefix + it->dev->path;
  return strdup(path.c_str());
}

SHAKE_EMU_API comedi_calibration_t* comedi_parse_calibration_file(const char* path) {
  Emulator& e = Emulator::instance();
  const std::lock_guard lock(e.mutex());
  const std::size_t n = std::strlen(kCalPrefix);
  if (path == nullptr || std::strncmp(path, kCalPrefix, n) != 0) return nullptr;
  EmuDevice* d = e.find(path + n);
  if (d == nullptr) return nullptr;
  auto* cal = static_cast<comedi_calibration_t*>(std::calloc(1, sizeof(comedi_calibration_t)));
  cal->driver_name = strdup(d->board.driver.c_str());
  cal->board_name = strdup(d->board.board.c_str());
  unsigned count = 0;
  for (const auto& s : d->board.subdevices) {
    if ((s.flags & SDF_SOFT_CALIBRATED) != 0) count += static_cast<unsigned>(s.ranges.size());
  }
  cal->settings = static_cast<comedi_calibration_setting_t*>(
      std::calloc(count == 0 ? 1 : count, sizeof(comedi_calibration_setting_t)));
  for (unsigned sub = 0; sub < d->board.subdevices.size(); ++sub) {
    const EmuSubdevice& s = d->board.subdevices[sub];
    if ((s.flags & SDF_SOFT_CALIBRATED) == 0) continue;
    for (unsigned r = 0; r < s.ranges.size(); ++r) {
      comedi_calibration_setting_t& set = cal->settings[cal->num_settings++];
      set.subdevice = sub;
      set.num_channels = static_cast<unsigned>(s.n_channels);
      set.channels = static_cast<unsigned*>(std::calloc(set.num_channels, sizeof(unsigned)));
      for (unsigned c = 0; c < set.num_channels; ++c) set.channels[c] = c;
      set.num_ranges = 1;
      set.ranges = static_cast<unsigned*>(std::calloc(1, sizeof(unsigned)));
      set.ranges[0] = r;
      const double lsb = (s.ranges[r].max - s.ranges[r].min) / static_cast<double>(s.maxdata);
      if (s.type == COMEDI_SUBD_AI) {
        // volts = nominal(raw) * gain + offset
        set.soft_calibration.to_phys = linear(s.ranges[r].min * s.gain + s.offset_v, lsb * s.gain);
      } else {
        // raw = ((volts - offset) / gain - min) / lsb
        set.soft_calibration.from_phys =
            linear((-s.offset_v / s.gain - s.ranges[r].min) / lsb, 1.0 / (s.gain * lsb));
      }
    }
  }
  return cal;
}

SHAKE_EMU_API void comedi_cleanup_calibration(comedi_calibration_t* cal) {
  if (cal == nullptr) return;
  for (unsigned i = 0; i < cal->num_settings; ++i) {
    std::free(cal->settings[i].channels);
    std::free(cal->settings[i].ranges);
    std::free(cal->settings[i].soft_calibration.to_phys);
    std::free(cal->settings[i].soft_calibration.from_phys);
  }
  std::free(cal->settings);
  std::free(cal->driver_name);
  std::free(cal->board_name);
  std::free(cal);
}

SHAKE_EMU_API int comedi_get_hardcal_converter(comedi_t* it, unsigned subdevice, unsigned channel,
                                               unsigned range,
                                               enum comedi_conversion_direction direction,
                                               comedi_polynomial_t* poly) {
  const EmuSubdevice* s = sub_of(it, subdevice);
  if (s == nullptr || poly == nullptr || channel >= static_cast<unsigned>(s->n_channels) ||
      range >= s->ranges.size() || (s->flags & SDF_SOFT_CALIBRATED) != 0) {
    return fail(EINVAL);
  }
  // Hardware-calibrated: the nominal range is exact.
  const comedi_range& r = s->ranges[range];
  const double lsb = (r.max - r.min) / static_cast<double>(s->maxdata);
  *poly = comedi_polynomial_t{};
  poly->order = 1;
  if (direction == COMEDI_TO_PHYSICAL) {
    poly->coefficients[0] = r.min;
    poly->coefficients[1] = lsb;
  } else {
    poly->coefficients[0] = -r.min / lsb;
    poly->coefficients[1] = 1.0 / lsb;
  }
  return 0;
}
