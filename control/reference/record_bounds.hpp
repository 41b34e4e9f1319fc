// What a ground-motion record or reference may ask of the process, checked before anything
// is allocated or computed from it. Every loader (AT2, reference CSV) and condition() apply
// these bounds, so that a header value (NPTS, DT, a t_s column, a delay) can neither make the
// process allocate gigabytes, nor overflow a sample count, nor make conditioning run for
// minutes. The bounds hold every real record with a wide margin:
//   - sample rate 10 Hz - 20 kHz: strong-motion records are sampled at 50-1000 Hz, and a
//     reference written by `shakectl reference build` at the rig's loop rate (<= 20 kHz);
//   - at most 2^22 samples and 1000 s: the longest records (2011 Tohoku, K-NET: 300 s;
//     long-period basin records: ~650 s) fit; 2^22 samples is 70 minutes at 1 kHz;
//   - |a| <= 100 g: the largest recorded peak is ~4 g, so 100 g is a wrong unit (a cm/s^2
//     file labelled G) or a damaged field, not ground motion.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace shake::control {

inline constexpr double kMinRecordRateHz = 10.0;
inline constexpr double kMaxRecordRateHz = 20000.0;
inline constexpr std::int64_t kMaxRecordSamples = std::int64_t{1} << 22;
inline constexpr double kMaxRecordDurationS = 1000.0;
inline constexpr double kMaxRecordAbsG = 100.0;
inline constexpr double kMaxRecordDelayS = 60.0;  ///< wave-passage delay of one channel
inline constexpr double kMaxRecordScale = 100.0;  ///< |factor| applied to one record

/// Why `dt_s` is not a usable sample interval, or nullopt when it is.
std::optional<std::string> sample_interval_problem(double dt_s);

/// Why `samples` samples at `dt_s` are not a usable record (too few, too many, too long).
std::optional<std::string> record_length_problem(double samples, double dt_s);

/// Why a sample value (in g) is not a ground acceleration.
std::optional<std::string> sample_value_problem(double g);

}  // namespace shake::control
