#include "hal/comedi_conversion.hpp"

namespace shake::hal {

const char* cal_source_name(CalSource s) {
  switch (s) {
    case CalSource::Softcal:
      return "softcal";
    case CalSource::Caldacs:
      return "caldacs";
    case CalSource::Nominal:
      return "nominal";
  }
  return "?";
}

std::optional<std::string> make_conversion(comedi_t* dev, unsigned subdevice, unsigned channel,
                                           unsigned range, comedi_conversion_direction direction,
                                           const BoardCalibration& calibration, Conversion& out) {
  out = Conversion{};
  out.maxdata = comedi_get_maxdata(dev, subdevice, channel);
  const comedi_range* rng = comedi_get_range(dev, subdevice, channel, range);
  if (out.maxdata == 0 || rng == nullptr) return std::string(comedi_strerror(comedi_errno()));
  out.range_min_v = rng->min;
  out.range_max_v = rng->max;
  const int flags = comedi_get_subdevice_flags(dev, subdevice);
  const bool soft = flags >= 0 && (flags & SDF_SOFT_CALIBRATED) != 0;
  if (soft && calibration.parsed() != nullptr) {
    if (comedi_get_softcal_converter(subdevice, channel, range, direction, calibration.parsed(),
                                     &out.poly) != 0) {
      // Never the nominal range in its place: that is the board's own error, silently.
      return "calibration " + calibration.file() + " has no soft calibration " +
             (direction == COMEDI_TO_PHYSICAL ? "to" : "from") +
             " physical units for this channel and range (calibrate it with "
             "comedi_soft_calibrate, or use a range it calibrated)";
    }
    out.source = CalSource::Softcal;
    return std::nullopt;
  }
  // lib/calib.c's comedi_get_hardcal_converter: the range table's line.
  if (comedi_get_hardcal_converter(dev, subdevice, channel, range, direction, &out.poly) != 0) {
    return std::string(comedi_strerror(comedi_errno()));
  }
  out.source = calibration.parsed() != nullptr && calibration.need().caldac_subdevice >= 0
                   ? CalSource::Caldacs
                   : CalSource::Nominal;
  return std::nullopt;
}

}  // namespace shake::hal
