// The emulated boards: NI PCI-6733 (8 analogue outputs trimmed by calibration DACs) and NI
// PCI-6225 (80 analogue inputs, 2 outputs, soft-calibrated M series), as comedi's ni_pcimio
// driver presents them, and Advantech PCI-1710 (16 inputs of 12 bits whose hardware-timed
// scans can only follow one another) as adv_pci1710 does, with a device's volatile state
// (what its pins carry).
#pragma once

#include <comedilib.h>

#include <cstdint>
#include <string>
#include <vector>

namespace shake::emu {

struct EmuSubdevice {
  int type = COMEDI_SUBD_UNUSED;
  int flags = 0;
  int n_channels = 0;
  lsampl_t maxdata = 0;
  std::vector<comedi_range> ranges;
  // The converter's own error, which the board's calibration corrects: volts at the pin =
  // nominal(raw) * gain + offset (AO), raw = nominal^-1((volts - offset) / gain) (AI).
  double gain = 1.0, offset_v = 0.0;
  // A calibration-DAC board's outputs: per channel the error with its trims at mid-scale
  // (where the driver sets them at attach), trimmed by caldacs 2c (offset) and 2c+1 (gain).
  std::vector<double> gain_error, offset_error_v;
  int ai_speed_ns = 0;  ///< hardware-timed input: the fastest conversion (0: no command)
  /// Whose ai_cmdtest judges its commands: ni_mio_common.c's (a scan timer, conversions
  /// timed within it) or adv_pci1710.c's (scans back to back: scan_begin TRIG_FOLLOW only).
  enum class CommandRules : std::uint8_t { NiMio, Pci171x } rules = CommandRules::NiMio;
  // State: per channel the pin voltage (AI set by the rig or a test, AO as last written)
  // and the digital lines (bit per channel) with their direction (1 = output).
  std::vector<double> volts;
  std::uint32_t bits = 0, directions = 0;
  std::vector<int> stuck;  ///< per channel: 1 = the input holds its last raw sample
  /// Per input channel, the output pin wired to it (a commissioning loopback), or null.
  struct Wire {
    const EmuSubdevice* from = nullptr;
    unsigned channel = 0;
  };
  std::vector<Wire> wired;
  std::vector<lsampl_t> last_raw;
  /// The handle (comedilib's file) that comedi_lock'ed it, or null (comedi_fops.c: s->lock).
  const void* locked_by = nullptr;
  /// comedi_fops.c's `s->lock && s->lock != file`: another file's lock refuses `handle`.
  [[nodiscard]] bool locked_against(const void* handle) const {
    return locked_by != nullptr && locked_by != handle;
  }
};

struct EmuBoard {
  std::string driver, board;
  std::vector<EmuSubdevice> subdevices;
  int caldac_subdevice = -1;  ///< ni_mio_common.c's NI_CALIBRATION_SUBDEV when it has caldacs
};

/// The model of `board` ("pci-6733", "pci-6225", "pci1710"); false if not emulated. `unit`: which one of
/// the rig's boards it is (its place in the rig file), so that each board has its own
/// converter errors, and a calibration file made on one does not fit another.
bool make_board(const std::string& board, int unit, EmuBoard& out);

/// Caldac trim steps of the emulated E-series outputs: volts and gain per caldac code.
constexpr double kCaldacOffsetStepV = 0.001;
constexpr double kCaldacGainStep = 2e-4;

/// Volts at an output pin for `raw`, with the converter's error and, on a calibration-DAC
/// board, the caldacs as they are now.
double output_volts(const EmuBoard& b, unsigned subdevice, unsigned chan, unsigned range,
                    lsampl_t raw);

/// The calibration file comedi_calibrate (caldac boards) or comedi_soft_calibrate (soft-
/// calibrated ones) would measure on this board and save with --save-file, in the layout
/// comedilib's parser reads (lib/calib_yacc.y). Empty for a board that has no calibration.
std::string calibration_file_text(const EmuBoard& b);

/// Nominal first-order conversion of a range (what comedi_to_phys does).
inline double nominal_volts(const comedi_range& r, lsampl_t maxdata, double raw) {
  return r.min + raw * (r.max - r.min) / static_cast<double>(maxdata);
}

}  // namespace shake::emu
