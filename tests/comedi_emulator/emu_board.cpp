#include "emu_board.hpp"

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

EmuSubdevice digital(int lines) {
  EmuSubdevice s;
  s.type = COMEDI_SUBD_DIO;
  s.flags = SDF_READABLE | SDF_WRITABLE;
  s.n_channels = lines;
  s.maxdata = 1;
  s.ranges = {volts(0.0, 5.0)};
  return s;
}

}  // namespace

// Each board as the kernel's comedi drivers present it (comedi/drivers/ni_pcimio.c's board
// table, ni_mio_common.c's ni_E_init for the subdevices and their flags, ni_ai_cmdtest for
// the command rules in emu_command.cpp), not as the backend expects it.
bool make_board(const std::string& board, EmuBoard& out) {
  out = EmuBoard{};
  out.driver = "ni_pcimio";
  out.board = board;
  if (board == "pci-6733") {  // ni_pcimio.c pci_6733_model: no AI, 8 AO of 16 bits, caldacs
    EmuSubdevice unused;      // ni_pcimio lists the absent AI subdevice as unused
    out.subdevices.push_back(unused);
    // Calibrated in hardware (caldacs): the pins are exact, the converter nominal.
    out.subdevices.push_back(
        analog(COMEDI_SUBD_AO, 8, {volts(-10.0, 10.0)}, SDF_WRITABLE | SDF_GROUND | SDF_CMD_WRITE));
    out.subdevices.push_back(digital(8));  // ni_pcimio.c pci_6733_model: num_p0_dio_channels 8
    return true;
  }
  if (board == "pci-6225") {  // ni_pcimio.c pci_6225_model: 80 AI at ai_speed 4000 ns, 2 AO
    // M series: soft-calibrated; the raw converter is off by a gain and an offset that the
    // calibration file (the emulator's comedi_parse_calibration_file) corrects.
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
    return true;
  }
  return false;
}

}  // namespace shake::emu
