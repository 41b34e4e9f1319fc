// The emulator's controls for tests (emu_control.h).
#include "emu_control.h"

#include <fstream>
#include <string>

#include "emu_rig.hpp"
#include "emulator.hpp"

#define SHAKE_EMU_API extern "C" __attribute__((visibility("default")))

namespace {

using shake::emu::EmuDevice;
using shake::emu::Emulator;
using shake::emu::EmuSubdevice;

EmuSubdevice* sub(const char* dev, unsigned s, unsigned chan) {
  Emulator& e = Emulator::instance();
  e.ensure_started();
  EmuDevice* d = e.find(dev);
  if (d == nullptr || s >= d->board.subdevices.size()) return nullptr;
  EmuSubdevice& x = d->board.subdevices[s];
  return chan < static_cast<unsigned>(x.n_channels) ? &x : nullptr;
}

}  // namespace

SHAKE_EMU_API void shake_emu_reset(const char* faults) {
  Emulator& e = Emulator::instance();
  const std::lock_guard lock(e.mutex());
  e.reset(faults);
}

SHAKE_EMU_API void shake_emu_fault(const char* fault) {
  Emulator& e = Emulator::instance();
  const std::lock_guard lock(e.mutex());
  e.ensure_started();
  e.add_fault(fault);
}

SHAKE_EMU_API void shake_emu_set_volts(const char* dev, unsigned s, unsigned chan, double v) {
  const std::lock_guard lock(Emulator::instance().mutex());
  if (EmuSubdevice* x = sub(dev, s, chan); x != nullptr && !x->volts.empty()) x->volts[chan] = v;
}

SHAKE_EMU_API double shake_emu_volts(const char* dev, unsigned s, unsigned chan) {
  const std::lock_guard lock(Emulator::instance().mutex());
  const EmuSubdevice* x = sub(dev, s, chan);
  return x != nullptr && !x->volts.empty() ? x->volts[chan] : __builtin_nan("");
}

SHAKE_EMU_API void shake_emu_set_line(const char* dev, unsigned s, unsigned chan, int level) {
  const std::lock_guard lock(Emulator::instance().mutex());
  if (EmuSubdevice* x = sub(dev, s, chan)) {
    x->bits = level != 0 ? x->bits | (1u << chan) : x->bits & ~(1u << chan);
  }
}

SHAKE_EMU_API int shake_emu_line(const char* dev, unsigned s, unsigned chan) {
  const std::lock_guard lock(Emulator::instance().mutex());
  const EmuSubdevice* x = sub(dev, s, chan);
  return x != nullptr ? static_cast<int>((x->bits >> chan) & 1u) : -1;
}

SHAKE_EMU_API unsigned long shake_emu_count(const char* dev, int what) {
  Emulator& e = Emulator::instance();
  const std::lock_guard lock(e.mutex());
  e.ensure_started();
  const EmuDevice* d = e.find(dev);
  if (d == nullptr) return 0;
  switch (what) {
    case 0:
      return d->insnlists;
    case 1:
      return d->channel_calls;
    case 2:
      return d->insns;
    case 4:
      return static_cast<unsigned long>(d->command.scans);
    case 5:
      return d->command.commands;
    default:
      return d->opens;
  }
}

SHAKE_EMU_API int shake_emu_command(const char* dev, comedi_cmd* cmd, unsigned* chanlist,
                                    unsigned max) {
  Emulator& e = Emulator::instance();
  const std::lock_guard lock(e.mutex());
  e.ensure_started();
  const EmuDevice* d = e.find(dev);
  if (d == nullptr || !d->command.running) return -1;
  *cmd = d->command.cmd;
  cmd->chanlist = nullptr;
  const auto n = static_cast<unsigned>(d->command.chanlist.size());
  for (unsigned i = 0; i < n && i < max; ++i) chanlist[i] = d->command.chanlist[i];
  return static_cast<int>(n);
}

SHAKE_EMU_API long shake_emu_tick(void) {
  Emulator& e = Emulator::instance();
  const std::lock_guard lock(e.mutex());
  e.ensure_started();
  return e.rig() != nullptr ? static_cast<long>(e.rig()->plant().tick()) : -1;
}

SHAKE_EMU_API int shake_emu_relay(void) {
  Emulator& e = Emulator::instance();
  const std::lock_guard lock(e.mutex());
  e.ensure_started();
  if (!e.relay().configured()) return -1;
  return e.relay().energised() ? 1 : 0;
}

SHAKE_EMU_API int shake_emu_save_calibration(const char* dev, const char* file) {
  std::string text;
  {
    Emulator& e = Emulator::instance();
    const std::lock_guard lock(e.mutex());
    e.ensure_started();
    const EmuDevice* d = e.find(dev);
    if (d == nullptr) return -1;
    text = shake::emu::calibration_file_text(d->board);
  }
  if (text.empty()) return -1;
  std::ofstream out(file);
  out << text;
  return out.good() ? 0 : -1;
}
