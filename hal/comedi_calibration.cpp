#include "hal/comedi_calibration.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

namespace shake::hal {

namespace {

std::string name_or_none(const char* s) {
  return s != nullptr ? s : "(none)";
}

std::string list(const std::vector<unsigned>& v) {
  std::string s;
  for (const unsigned x : v) s += (s.empty() ? "" : ", ") + std::to_string(x);
  return s;
}

// lib/calib.c's valid_channel / valid_range / valid_aref: an empty list matches every value.
bool listed(const unsigned* values, unsigned n, unsigned want) {
  if (n == 0) return true;
  for (unsigned i = 0; i < n; ++i) {
    if (values[i] == want) return true;
  }
  return false;
}

/// Whether comedi_apply_parsed_calibration would find a setting for the channel (its own
/// matching rules), so that a missing one is named instead of comedilib's bare -1.
bool has_caldac_setting(const comedi_calibration_t& cal, unsigned subdevice, unsigned channel,
                        unsigned range, unsigned aref) {
  for (unsigned i = 0; i < cal.num_settings; ++i) {
    const comedi_calibration_setting_t& s = cal.settings[i];
    if (s.subdevice == subdevice && listed(s.ranges, s.num_ranges, range) &&
        listed(s.channels, s.num_channels, channel) && listed(s.arefs, s.num_arefs, aref)) {
      return true;
    }
  }
  return false;
}

}  // namespace

CalibrationNeed calibration_need(comedi_t* dev) {
  CalibrationNeed need;
  const int n = comedi_get_n_subdevices(dev);
  for (int i = 0; i < n; ++i) {
    const auto sub = static_cast<unsigned>(i);
    const int type = comedi_get_subdevice_type(dev, sub);
    const int flags = comedi_get_subdevice_flags(dev, sub);
    if (flags < 0) continue;
    // ni_mio_common.c: an E-series board's caldacs are a writable calibration subdevice; an
    // M series lists an internal PWM there with maxdata 0 (its calibration is soft).
    if (type == COMEDI_SUBD_CALIB && (flags & SDF_WRITABLE) != 0 && need.caldac_subdevice < 0 &&
        comedi_get_n_channels(dev, sub) > 0 && comedi_get_maxdata(dev, sub, 0) > 0) {
      need.caldac_subdevice = i;
    }
    if ((type == COMEDI_SUBD_AI || type == COMEDI_SUBD_AO) && (flags & SDF_SOFT_CALIBRATED) != 0) {
      need.soft_subdevices.push_back(sub);
    }
  }
  return need;
}

BoardCalibration::~BoardCalibration() {
  if (parsed_ != nullptr) comedi_cleanup_calibration(parsed_);
}

BoardCalibration::BoardCalibration(BoardCalibration&& o) noexcept
    : parsed_(std::exchange(o.parsed_, nullptr)),
      file_(std::move(o.file_)),
      none_(o.none_),
      need_(std::move(o.need_)) {}

BoardCalibration& BoardCalibration::operator=(BoardCalibration&& o) noexcept {
  if (this != &o) {
    if (parsed_ != nullptr) comedi_cleanup_calibration(parsed_);
    parsed_ = std::exchange(o.parsed_, nullptr);
    file_ = std::move(o.file_);
    none_ = o.none_;
    need_ = std::move(o.need_);
  }
  return *this;
}

std::optional<std::string> BoardCalibration::load(comedi_t* dev, const std::string& device_path,
                                                  const std::string& setting,
                                                  BoardCalibration& out) {
  out = BoardCalibration{};
  out.need_ = calibration_need(dev);
  const std::string driver = name_or_none(comedi_get_driver_name(dev));
  const std::string board = name_or_none(comedi_get_board_name(dev));
  if (setting == "none") {
    out.none_ = true;
    return std::nullopt;
  }
  if (setting.empty()) {
    if (!out.need_.any()) return std::nullopt;
    std::string why = "calibration: not given, and this " + board + " (" + driver + ") ";
    if (out.need_.caldac_subdevice >= 0) {
      why += "has calibration DACs (subdevice " + std::to_string(out.need_.caldac_subdevice) +
             "), which its driver sets to mid-scale, so its outputs are off by the board's own "
             "gain and offset until its calibration is written: run `comedi_calibrate "
             "--save-file FILE -f " +
             device_path + "`";
    } else {
      why += "is soft-calibrated (subdevice " + list(out.need_.soft_subdevices) +
             "): its samples convert only through the polynomials of its calibration file: run "
             "`comedi_soft_calibrate --save-file FILE -f " +
             device_path + "`";
    }
    return why + " and set calibration: FILE, or calibration: none to run it uncalibrated";
  }
  // The file's own error first: comedilib's parser says only "input error on line N" on
  // stderr, and nothing for a file it cannot open.
  std::FILE* f = std::fopen(setting.c_str(), "r");
  if (f == nullptr) return "calibration " + setting + ": " + std::strerror(errno);
  std::fclose(f);
  comedi_calibration_t* parsed = comedi_parse_calibration_file(setting.c_str());
  if (parsed == nullptr) {
    return "calibration " + setting +
           ": not a Comedi calibration file (comedilib's parser refused it; comedi_calibrate "
           "and comedi_soft_calibrate write them with --save-file)";
  }
  // lib/calib.c's check_cal_file, said with both names.
  const std::string file_driver = name_or_none(parsed->driver_name);
  const std::string file_board = name_or_none(parsed->board_name);
  if (file_driver != driver || file_board != board) {
    comedi_cleanup_calibration(parsed);
    return "calibration " + setting + " was made for a " + file_board + " (" + file_driver +
           "), this device is a " + board + " (" + driver + ")";
  }
  out.parsed_ = parsed;
  out.file_ = setting;
  return std::nullopt;
}

std::string BoardCalibration::describe(unsigned subdevice, int type) const {
  if (static_cast<int>(subdevice) == need_.caldac_subdevice) return "the board's calibration DACs";
  if (type != COMEDI_SUBD_AI && type != COMEDI_SUBD_AO) return "";
  const bool soft = std::find(need_.soft_subdevices.begin(), need_.soft_subdevices.end(),
                              subdevice) != need_.soft_subdevices.end();
  if (!soft && need_.caldac_subdevice < 0) return "nominal ranges (the board needs no calibration)";
  if (none_) return "uncalibrated: nominal ranges (calibration: none)";
  if (parsed_ == nullptr) return "uncalibrated: no calibration file";
  return (soft ? "softcal from " : "caldacs from ") + file_;
}

std::optional<std::string> BoardCalibration::apply(comedi_t* dev, unsigned subdevice,
                                                   unsigned channel, unsigned range,
                                                   unsigned aref) const {
  if (none_ || parsed_ == nullptr || need_.caldac_subdevice < 0) return std::nullopt;
  if (!has_caldac_setting(*parsed_, subdevice, channel, range, aref)) {
    return "calibration " + file_ + " has no setting for subdevice " + std::to_string(subdevice) +
           " channel " + std::to_string(channel) + " range " + std::to_string(range) +
           " (calibrate that range with comedi_calibrate, or use the range it calibrated)";
  }
  if (comedi_apply_parsed_calibration(dev, subdevice, channel, range, aref, parsed_) < 0) {
    return "calibration " + file_ + ": writing its caldac values failed: " +
           comedi_strerror(comedi_errno());
  }
  return std::nullopt;
}

}  // namespace shake::hal
