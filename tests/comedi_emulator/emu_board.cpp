#include "emu_board.hpp"

#include <cmath>
#include <cstdio>

namespace shake::emu {

namespace {

comedi_range volts(double lo, double hi) {
  return comedi_range{lo, hi, UNIT_volt};
}

EmuSubdevice analog(int type, int channels, std::vector<comedi_range> ranges, int flags) {
  EmuSubdevice s;
  s.type = type;
  s.flags = flags;
  s.n_channels = channels;
  s.maxdata = 65535;  // 16 bits
  s.ranges = std::move(ranges);
  s.volts.assign(static_cast<std::size_t>(channels), 0.0);
  s.stuck.assign(static_cast<std::size_t>(channels), 0);
  s.last_raw.assign(static_cast<std::size_t>(channels), 32768);
  return s;
}

EmuSubdevice digital(int lines, int type = COMEDI_SUBD_DIO) {
  EmuSubdevice s;
  s.type = type;
  s.flags = type == COMEDI_SUBD_DI   ? SDF_READABLE | SDF_GROUND | SDF_COMMON
            : type == COMEDI_SUBD_DO ? SDF_WRITABLE | SDF_GROUND | SDF_COMMON
                                     : SDF_READABLE | SDF_WRITABLE;
  // adv_pci1710.c: a DI subdevice's io_bits 0 (all inputs), a DO's all ones (all outputs).
  if (type == COMEDI_SUBD_DO) s.directions = (lines >= 32 ? 0u : (1u << lines)) - 1u;
  s.n_channels = lines;
  s.maxdata = 1;
  s.ranges = {volts(0.0, 5.0)};
  return s;
}

/// ni_mio_common.c's subdevices 3 and 4 (the 8255 DIO these boards lack, the former counter).
void unused_up_to(EmuBoard& b, std::size_t count) {
  while (b.subdevices.size() < count) b.subdevices.emplace_back();
}

/// ni_mio_common.c's calibration subdevice: caldac_setup for an E series (8-bit caldacs, all
/// set to maxdata / 2 at attach), an internal PWM with maxdata 0 for an M series.
EmuSubdevice calibration(int channels, lsampl_t maxdata, int flags) {
  EmuSubdevice s;
  s.type = COMEDI_SUBD_CALIB;
  s.flags = flags;
  s.n_channels = channels;
  s.maxdata = maxdata;
  s.ranges = {comedi_range{0.0, 1.0, UNIT_none}};
  s.last_raw.assign(static_cast<std::size_t>(channels), maxdata / 2);
  return s;
}

}  // namespace

// Each board as the kernel's comedi drivers present it (comedi/drivers/ni_pcimio.c's board
// table, ni_mio_common.c's ni_E_init for the subdevices and their flags, ni_ai_cmdtest for
// the command rules in emu_command.cpp), not as the backend expects it.
bool make_board(const std::string& board, int unit, EmuBoard& out) {
  out = EmuBoard{};
  out.driver = "ni_pcimio";
  out.board = board;
  if (board == "pci-6733") {  // ni_pcimio.c pci_6733_model: no AI, 8 AO of 16 bits, caldacs
    EmuSubdevice unused;      // ni_pcimio lists the absent AI subdevice as unused
    out.subdevices.push_back(unused);
    // Calibrated in hardware: the converter is nominal, the pins off by each channel's own
    // gain and offset until the caldacs hold the board's calibration (ad8804_debug x 2: 32
    // caldacs of 8 bits, pci_6733_model's .caldac).
    EmuSubdevice ao =
        analog(COMEDI_SUBD_AO, 8, {volts(-10.0, 10.0)}, SDF_WRITABLE | SDF_GROUND | SDF_CMD_WRITE);
    for (int c = 0; c < 8; ++c) {
      ao.offset_error_v.push_back(0.0123 + 0.0047 * c - 0.0091 * unit);
      ao.gain_error.push_back(0.0041 - 0.00073 * c + 0.00152 * unit);
    }
    out.subdevices.push_back(ao);
    out.subdevices.push_back(digital(8));  // ni_pcimio.c pci_6733_model: num_p0_dio_channels 8
    unused_up_to(out, 5);
    out.caldac_subdevice = 5;  // NI_CALIBRATION_SUBDEV
    out.subdevices.push_back(calibration(32, 255, SDF_WRITABLE | SDF_INTERNAL));
    return true;
  }
  if (board == "pci1710") {  // adv_pci1710.c boardtypes[BOARD_PCI1710] and pci1710_attach
    out.driver = "adv_pci1710";
    EmuSubdevice ai = analog(COMEDI_SUBD_AI, 16,
                             {volts(-5, 5), volts(-2.5, 2.5), volts(-1.25, 1.25),
                              volts(-0.625, 0.625), volts(-10, 10), volts(0, 10), volts(0, 5),
                              volts(0, 2.5), volts(0, 1.25)},
                             SDF_READABLE | SDF_COMMON | SDF_GROUND | SDF_DIFF | SDF_CMD_READ);
    ai.maxdata = 0x0fff;
    ai.last_raw.assign(16, 0x0800);
    ai.ai_speed_ns = 10000;  // ai_ns_min: 100 kS/s
    ai.rules = EmuSubdevice::CommandRules::Pci171x;
    out.subdevices.push_back(ai);
    EmuSubdevice ao = analog(COMEDI_SUBD_AO, 2, {volts(0, 5), volts(0, 10)},
                             SDF_WRITABLE | SDF_GROUND | SDF_COMMON);  // range_pci171x_da
    ao.maxdata = 0x0fff;
    out.subdevices.push_back(ao);
    out.subdevices.push_back(digital(16, COMEDI_SUBD_DI));
    out.subdevices.push_back(digital(16, COMEDI_SUBD_DO));
    return true;
  }
  if (board == "pci-6225") {  // ni_pcimio.c pci_6225_model: 80 AI at ai_speed 4000 ns, 2 AO
    // M series: soft-calibrated; the raw converter is off by a gain and an offset that the
    // polynomials of its calibration file correct.
    EmuSubdevice ai =
        analog(COMEDI_SUBD_AI, 80,
               {volts(-10.0, 10.0), volts(-5.0, 5.0), volts(-1.0, 1.0), volts(-0.2, 0.2)},
               SDF_READABLE | SDF_GROUND | SDF_COMMON | SDF_DIFF | SDF_OTHER | SDF_CMD_READ |
                   SDF_SOFT_CALIBRATED);
    ai.ai_speed_ns = 4000;  // 250 kS/s aggregate
    ai.gain = 1.003;
    ai.offset_v = 0.004;
    out.subdevices.push_back(ai);
    EmuSubdevice ao = analog(COMEDI_SUBD_AO, 2, {volts(-10.0, 10.0)},
                             SDF_WRITABLE | SDF_GROUND | SDF_SOFT_CALIBRATED);
    ao.gain = 0.998;
    ao.offset_v = -0.003;
    out.subdevices.push_back(ao);
    // ni_pcimio.c's pci_6225_model: num_p0_dio_channels = 32, what comedi lists; NI's 622x
    // specifications put 8 of them on the connector (P0.0-7; the rest of its DIO are PFI
    // lines, another subdevice). The backend refuses a line above 7 on this board.
    out.subdevices.push_back(digital(32));
    unused_up_to(out, 5);
    out.subdevices.push_back(calibration(1, 0, SDF_INTERNAL));  // the M series' PWM
    return true;
  }
  return false;
}

double output_volts(const EmuBoard& b, unsigned subdevice, unsigned chan, unsigned range,
                    lsampl_t raw) {
  const EmuSubdevice& s = b.subdevices[subdevice];
  const double nominal = nominal_volts(s.ranges[range], s.maxdata, raw);
  if (b.caldac_subdevice < 0 || chan >= s.gain_error.size()) return nominal * s.gain + s.offset_v;
  const auto& caldacs = b.subdevices[static_cast<std::size_t>(b.caldac_subdevice)].last_raw;
  const double mid = static_cast<double>(b.subdevices[static_cast<std::size_t>(b.caldac_subdevice)].maxdata / 2);
  const double offset_code = static_cast<double>(caldacs[2 * chan]) - mid;
  const double gain_code = static_cast<double>(caldacs[2 * chan + 1]) - mid;
  return nominal * (1.0 + s.gain_error[chan] + gain_code * kCaldacGainStep) +
         s.offset_error_v[chan] + offset_code * kCaldacOffsetStepV;
}

namespace {

std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  std::string s = buf;
  // The parser's lexer reads a number without a point or exponent as an integer.
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string polynomial(double c0, double c1) {
  return "{ expansion_origin => 0.0, coefficients => [ " + number(c0) + ", " + number(c1) +
         ", ], }";
}

}  // namespace

std::string calibration_file_text(const EmuBoard& b) {
  std::string settings;
  for (unsigned sub = 0; sub < b.subdevices.size(); ++sub) {
    const EmuSubdevice& s = b.subdevices[sub];
    if (s.type != COMEDI_SUBD_AI && s.type != COMEDI_SUBD_AO) continue;
    if (b.caldac_subdevice >= 0 && s.type == COMEDI_SUBD_AO) {
      // comedi_calibrate: per output channel, the caldac codes that cancel its error.
      const double mid = static_cast<double>(b.subdevices[static_cast<std::size_t>(b.caldac_subdevice)].maxdata / 2);
      for (unsigned c = 0; c < s.gain_error.size(); ++c) {
        const long offset = std::lround(mid - s.offset_error_v[c] / kCaldacOffsetStepV);
        const long gain = std::lround(mid - s.gain_error[c] / kCaldacGainStep);
        settings += "\t\t{\n\t\t\tsubdevice => " + std::to_string(sub) +
                    ",\n\t\t\tchannels => [ " + std::to_string(c) +
                    ", ],\n\t\t\tranges => [ 0, ],\n\t\t\tarefs => [ ],\n" +
                    "\t\t\tcaldacs => [ { subdevice => " + std::to_string(b.caldac_subdevice) +
                    ", channel => " + std::to_string(2 * c) + ", value => " +
                    std::to_string(offset) + ", }, { subdevice => " +
                    std::to_string(b.caldac_subdevice) + ", channel => " +
                    std::to_string(2 * c + 1) + ", value => " + std::to_string(gain) +
                    ", }, ],\n\t\t},\n";
      }
      continue;
    }
    if ((s.flags & SDF_SOFT_CALIBRATED) == 0) continue;
    // comedi_soft_calibrate: per range, the polynomial that undoes the converter's error.
    for (unsigned r = 0; r < s.ranges.size(); ++r) {
      const double lsb = (s.ranges[r].max - s.ranges[r].min) / static_cast<double>(s.maxdata);
      std::string poly;
      if (s.type == COMEDI_SUBD_AI) {  // volts = nominal(raw) * gain + offset
        poly = "softcal_to_phys => " + polynomial(s.ranges[r].min * s.gain + s.offset_v, lsb * s.gain);
      } else {  // raw = ((volts - offset) / gain - min) / lsb
        poly = "softcal_from_phys => " +
               polynomial((-s.offset_v / s.gain - s.ranges[r].min) / lsb, 1.0 / (s.gain * lsb));
      }
      settings += "\t\t{\n\t\t\tsubdevice => " + std::to_string(sub) +
                  ",\n\t\t\tchannels => [ ],\n\t\t\tranges => [ " + std::to_string(r) +
                  ", ],\n\t\t\tarefs => [ ],\n\t\t\t" + poly + ",\n\t\t},\n";
    }
  }
  if (settings.empty()) return "";
  return "{\n\tdriver_name => \"" + b.driver + "\",\n\tboard_name => \"" + b.board +
         "\",\n\tcalibrations => [\n" + settings + "\t],\n}\n";
}

}  // namespace shake::emu
