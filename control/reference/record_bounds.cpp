#include "control/reference/record_bounds.hpp"

#include <cmath>
#include <cstdio>

namespace shake::control {
namespace {

std::string format(const char* pattern, double a, double b = 0.0, double c = 0.0) {
  char text[200];
  std::snprintf(text, sizeof text, pattern, a, b, c);
  return text;
}

}  // namespace

std::optional<std::string> sample_interval_problem(double dt_s) {
  if (std::isfinite(dt_s) && dt_s >= 1.0 / kMaxRecordRateHz && dt_s <= 1.0 / kMinRecordRateHz) {
    return std::nullopt;
  }
  return format("sample interval %g s is outside [%g, %g] s", dt_s, 1.0 / kMaxRecordRateHz,
                1.0 / kMinRecordRateHz) +
         format(" (sample rates %g Hz to %g kHz)", kMinRecordRateHz, kMaxRecordRateHz / 1000.0);
}

std::optional<std::string> record_length_problem(double samples, double dt_s) {
  if (!(samples >= 2.0)) return format("%g samples: a record needs at least 2", samples);
  if (samples > static_cast<double>(kMaxRecordSamples)) {
    return format("%.0f samples, more than the %.0f a record may have", samples,
                  static_cast<double>(kMaxRecordSamples));
  }
  const double duration = (samples - 1.0) * dt_s;
  if (!(duration <= kMaxRecordDurationS)) {
    return format("%.0f samples at %g s last %g s", samples, dt_s, duration) +
           format(", longer than the %g s a record may last", kMaxRecordDurationS);
  }
  return std::nullopt;
}

std::optional<std::string> sample_value_problem(double g) {
  if (std::abs(g) <= kMaxRecordAbsG) return std::nullopt;
  return format("%g g is beyond +-%g g: wrong units (cm/s^2 labelled G?) or a damaged value", g,
                kMaxRecordAbsG);
}

}  // namespace shake::control
