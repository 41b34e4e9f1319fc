// Raw sample <-> volts for one Comedi channel, chosen once at configure time.
//
// A soft-calibrated subdevice (NI M series) through the polynomials of its board's calibration
// file (comedi_get_softcal_converter); any other through the first-order polynomial of the
// range table (min + raw * (max - min) / maxdata, comedi_get_hardcal_converter's), which is
// exact once a board's calibration DACs hold its file's values (comedi_calibration.hpp). The
// tick evaluates it with comedi_to_physical and, for outputs, the same polynomial clamped to
// the code range (volts_to_raw says why).
#pragma once

#include <comedilib.h>

#include <cmath>
#include <optional>
#include <string>

#include "hal/comedi_calibration.hpp"

namespace shake::hal {

/// Softcal: the file's polynomial; Caldacs: the nominal range, made exact by the file's caldac
/// values on the board; Nominal: the nominal range, uncalibrated (`calibration: none`, or a
/// board that has no calibration).
enum class CalSource { Softcal, Caldacs, Nominal };
const char* cal_source_name(CalSource s);

struct Conversion {
  comedi_polynomial_t poly{};
  CalSource source = CalSource::Nominal;
  lsampl_t maxdata = 0;
  double range_min_v = 0, range_max_v = 0;
};

/// `calibration`: the board's, as configure loaded it. Returns nullopt (and fills `out`) or
/// what is wrong (comedilib's words, or the polynomial the file lacks). Non-RT.
std::optional<std::string> make_conversion(comedi_t* dev, unsigned subdevice, unsigned channel,
                                           unsigned range, comedi_conversion_direction direction,
                                           const BoardCalibration& calibration, Conversion& out);

/// RT: volts of a raw input sample, NaN at either end of the converter's scale (a saturated
/// transducer or an open input reads there; clipping it would read as full stroke forever).
inline double raw_to_volts(const Conversion& c, lsampl_t raw) noexcept {
  if (raw == 0 || raw >= c.maxdata) return __builtin_nan("");
  return comedi_to_physical(raw, &c.poly);
}

/// RT: the conversion polynomial at `x`, in double: what comedilib's apply_polynomial
/// (lib/calib.c) computes, before comedi_from_physical casts it to an unsigned sample.
inline double poly_value(const comedi_polynomial_t& p, double x) noexcept {
  double value = 0.0, term = 1.0;
  for (unsigned i = 0; i <= p.order && i < COMEDI_MAX_NUM_POLYNOMIAL_COEFFICIENTS; ++i) {
    value += p.coefficients[i] * term;
    term *= x - p.expansion_origin;
  }
  return value;
}

/// RT: raw output sample of `volts`, held inside the range (a DAC cannot do more).
/// Not comedi_from_physical: it returns nearbyint(polynomial) as lsampl_t with no range check,
/// so a soft-calibrated output whose -10 V lies below code 0 (the PCI-6225's: code -56) wraps
/// to ~4.29e9, which a `> maxdata` guard then turns into +10 V: full negative valve command
/// out as full positive. The code is clamped to [0, maxdata] in double, then cast.
inline lsampl_t volts_to_raw(const Conversion& c, double volts) noexcept {
  if (!(volts >= c.range_min_v)) volts = c.range_min_v;  // NaN too (callers pass finite volts)
  if (volts > c.range_max_v) volts = c.range_max_v;
  const double code = std::nearbyint(poly_value(c.poly, volts));
  if (!(code > 0.0)) return 0;
  if (code >= static_cast<double>(c.maxdata)) return c.maxdata;
  return static_cast<lsampl_t>(code);
}

}  // namespace shake::hal
