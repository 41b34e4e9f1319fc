// A board's calibration, as comedilib keeps it (lib/calib.c), chosen at configure:
//   - boards with calibration DACs (NI E series such as the PCI-6733: ni_mio_common.c's
//     COMEDI_SUBD_CALIB subdevice, set to mid-scale when the driver attaches, so the outputs
//     are off by the board's own gain and offset until the lab's values are written) get the
//     caldac values of their calibration file written by comedi_apply_parsed_calibration, for
//     each channel used;
//   - soft-calibrated subdevices (NI M series: SDF_SOFT_CALIBRATED) convert through the
//     polynomials of their file (comedi_get_softcal_converter);
//   - a board with neither converts on its nominal ranges.
// The file is the one the config names for the device (`backend.comedi.devices[].calibration`,
// written by `comedi_calibrate --save-file` or `comedi_soft_calibrate --save-file` on that
// board), so it follows the board's identity (its entry, bound by `pci_slot`), not comedilib's
// default path, which carries the minor number. A board that needs a file and has none is
// refused unless the config says `calibration: none`. Non-RT.
#pragma once

#include <comedilib.h>

#include <optional>
#include <string>
#include <vector>

#include "config/rig_config.hpp"

namespace shake::hal {

/// What a board needs: its calibration-DAC subdevice (-1: none) and its soft-calibrated
/// subdevices.
struct CalibrationNeed {
  int caldac_subdevice = -1;
  std::vector<unsigned> soft_subdevices;
  [[nodiscard]] bool any() const { return caldac_subdevice >= 0 || !soft_subdevices.empty(); }
};
CalibrationNeed calibration_need(comedi_t* dev);

/// One board's calibration as configure chose it. Owns the parsed file.
class BoardCalibration {
 public:
  BoardCalibration() = default;
  ~BoardCalibration();
  BoardCalibration(BoardCalibration&& o) noexcept;
  BoardCalibration& operator=(BoardCalibration&& o) noexcept;
  BoardCalibration(const BoardCalibration&) = delete;
  BoardCalibration& operator=(const BoardCalibration&) = delete;

  /// `setting`: the device entry's `calibration` ("" not given, "none", or a file path).
  /// Nullopt when the board may run so (its file parsed and made for this driver and board,
  /// or no need, or `none`), else what is wrong and how to fix it.
  static std::optional<std::string> load(comedi_t* dev, const std::string& device_path,
                                         const std::string& setting, BoardCalibration& out);

  [[nodiscard]] const comedi_calibration_t* parsed() const { return parsed_; }
  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] bool none() const { return none_; }
  [[nodiscard]] const CalibrationNeed& need() const { return need_; }

  /// What converts subdevice `subdevice` (of comedilib type `type`), for --probe: "softcal
  /// from FILE", "caldacs from FILE", "uncalibrated (calibration: none)", ...
  [[nodiscard]] std::string describe(unsigned subdevice, int type) const;

  /// Writes the caldac values of the file for one channel as used (comedilib's
  /// comedi_apply_parsed_calibration); nothing on a board without caldacs or with `none`.
  /// Nullopt, or what failed.
  [[nodiscard]] std::optional<std::string> apply(comedi_t* dev, unsigned subdevice,
                                                 unsigned channel, unsigned range,
                                                 unsigned aref) const;

 private:
  comedi_calibration_t* parsed_ = nullptr;
  std::string file_;
  bool none_ = false;
  CalibrationNeed need_;
};

}  // namespace shake::hal
