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
  if (chan < s.wired.size() && s.wired[chan].from != nullptr) {
    s.volts[chan] = s.wired[chan].from->volts[s.wired[chan].channel];  // the wire: no loss
  }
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
  const bool digital =
      s->type == COMEDI_SUBD_DIO || s->type == COMEDI_SUBD_DI || s->type == COMEDI_SUBD_DO;
  if (insn.insn == INSN_BITS) {
    if (!digital || insn.n < 2) return fail(EINVAL);
    const std::uint32_t mask = insn.data[0] & s->directions;  // only lines set as outputs
    if (mask != 0) {
      s->bits = (s->bits & ~mask) | (insn.data[1] & mask);
      wrote = true;
    }
    insn.data[1] = s->bits;
    return 0;
  }
  if (chan >= static_cast<unsigned>(s->n_channels)) return fail(EINVAL);
  if (digital) {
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
      s->last_raw[chan] = raw;
      s->volts[chan] = shake::emu::output_volts(it->dev->board, insn.subdev, chan, range, raw);
    }
    wrote = true;
    return 0;
  }
  if (s->type == COMEDI_SUBD_CALIB && s->maxdata > 0) {
    // ni_mio_common.c's ni_calib_insn_read / _write: the caldac registers. comedi_fops.c
    // refuses a sample above maxdata (EINVAL) before the driver sees it.
    if (insn.insn == INSN_READ) {
      for (unsigned k = 0; k < insn.n; ++k) insn.data[k] = s->last_raw[chan];
      return 0;
    }
    if (insn.insn == INSN_WRITE) {
      for (unsigned k = 0; k < insn.n; ++k) {
        if (insn.data[k] > s->maxdata) return fail(EINVAL);
      }
      if (insn.n == 0) return 0;
      s->last_raw[chan] = insn.data[insn.n - 1];
      // The trim acts on the pin at once: the output it trims moves without a new sample.
      shake::emu::EmuBoard& b = it->dev->board;
      for (unsigned sub = 0; sub < b.subdevices.size(); ++sub) {
        EmuSubdevice& ao = b.subdevices[sub];
        const unsigned trimmed = chan / 2;
        if (ao.type != COMEDI_SUBD_AO || trimmed >= ao.gain_error.size()) continue;
        ao.volts[trimmed] =
            shake::emu::output_volts(b, sub, trimmed, 0, ao.last_raw[trimmed]);
      }
      wrote = true;
      return 0;
    }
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
  if (d.failing) return fail(d.fail_errno);
  if (e.rig() != nullptr && reads_analog(it, insns, n)) e.rig()->before_inputs_read();
  const bool times_out = d.etime_at >= 0 && static_cast<long>(index) == d.etime_at;
  bool wrote = false;
  for (unsigned i = 0; i < n; ++i) {
    if (times_out && reads_analog(it, &insns[i], 1)) {
      d.etime_at = -1;
      if (wrote) ++d.writes;
      return fail(ETIME);
    }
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
    fail(d->fail_errno);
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
// Only what touches a device is emulated: comedilib's own comedi_parse_calibration_file,
// comedi_cleanup_calibration and comedi_get_softcal_converter (lib/calib.c, calib_yacc.y) read
// the calibration files, as on a real rig.

namespace {
// lib/calib.c's valid_channel / valid_range / valid_aref: an empty list matches every value.
bool listed(const unsigned* values, unsigned n, unsigned want) {
  if (n == 0) return true;
  for (unsigned i = 0; i < n; ++i) {
    if (values[i] == want) return true;
  }
  return false;
}
}  // namespace

// lib/calib.c: LOCALSTATEDIR/lib/comedi/calibrations/<driver>_<board>_comedi<minor>.
SHAKE_EMU_API char* comedi_get_default_calibration_path(comedi_t* it) {
  if (it == nullptr || it->dev == nullptr) return nullptr;
  const std::string& path = it->dev->path;
  const std::string minor = path.substr(path.find_last_not_of("0123456789") + 1);
  const std::string file = "/var/lib/comedi/calibrations/" + it->dev->board.driver + "_" +
                           it->dev->board.board + "_comedi" + minor;
  return strdup(file.c_str());
}

// lib/calib.c's comedi_apply_parsed_calibration: the file must name this driver and board
// (check_cal_file); every setting of the subdevice whose channels, ranges and arefs admit the
// channel has its caldacs written with comedi_data_write; none found is -1.
SHAKE_EMU_API int comedi_apply_parsed_calibration(comedi_t* it, unsigned int subdev,
                                                  unsigned int channel, unsigned int range,
                                                  unsigned int aref,
                                                  const comedi_calibration_t* calibration) {
  std::string driver, board;
  {
    const std::lock_guard lock(Emulator::instance().mutex());
    if (it == nullptr || it->dev == nullptr || calibration == nullptr) return fail(EINVAL);
    driver = it->dev->board.driver;
    board = it->dev->board.board;
  }
  if (calibration->driver_name == nullptr || driver != calibration->driver_name ||
      calibration->board_name == nullptr || board != calibration->board_name) {
    return -1;
  }
  bool found = false;
  for (unsigned i = 0; i < calibration->num_settings; ++i) {
    const comedi_calibration_setting_t& s = calibration->settings[i];
    if (s.subdevice != subdev || !listed(s.ranges, s.num_ranges, range) ||
        !listed(s.channels, s.num_channels, channel) || !listed(s.arefs, s.num_arefs, aref)) {
      continue;
    }
    for (unsigned k = 0; k < s.num_caldacs; ++k) {
      const comedi_caldac_t& c = s.caldacs[k];
      if (comedi_data_write(it, c.subdevice, c.channel, 0, 0, c.value) < 0) return -1;
    }
    found = true;
  }
  return found ? 0 : -1;
}

SHAKE_EMU_API int comedi_get_hardcal_converter(comedi_t* it, unsigned subdevice, unsigned channel,
                                               unsigned range,
                                               enum comedi_conversion_direction direction,
                                               comedi_polynomial_t* poly) {
  // lib/calib.c: the range table's line for any subdevice (a soft-calibrated one included),
  // -1 only without a range or maxdata.
  const EmuSubdevice* s = sub_of(it, subdevice);
  if (s == nullptr || poly == nullptr || channel >= static_cast<unsigned>(s->n_channels) ||
      range >= s->ranges.size() || s->maxdata == 0) {
    return fail(EINVAL);
  }
  const comedi_range& r = s->ranges[range];
  const auto maxdata = static_cast<double>(s->maxdata);
  *poly = comedi_polynomial_t{};
  poly->order = 1;
  if (direction == COMEDI_TO_PHYSICAL) {
    poly->expansion_origin = 0.0;
    poly->coefficients[0] = r.min;
    poly->coefficients[1] = (r.max - r.min) / maxdata;
  } else {
    poly->expansion_origin = r.min;
    poly->coefficients[0] = 0.0;
    poly->coefficients[1] = maxdata / (r.max - r.min);
  }
  return 0;
}
