// Reading text files and the numbers in them, for every loader of the project (AT2, CSV,
// FRF, campaign JSON): one place that bounds what a file may make the process read.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace shake::control {

/// Largest text file a loader reads (a 1000 s, 8-channel reference at 20 kHz is ~3 GB and is
/// refused by the sample bounds anyway; the longest real inputs, references at 1 kHz and FRFs,
/// are below 200 MiB).
inline constexpr std::size_t kMaxTextFileBytes = std::size_t{256} << 20;

/// Reads a whole regular file of at most `max_bytes`. Throws config::InputError naming the
/// file when it cannot be opened, is not a regular file (a FIFO or /dev/zero would never end)
/// or is larger than `max_bytes`.
std::string read_text_file(const std::string& path, std::size_t max_bytes = kMaxTextFileBytes);

/// Parses a finite double (leading/trailing blanks and a leading '+' allowed); false when `s`
/// is not a number or is not finite.
bool parse_double(std::string_view s, double& value);

/// Parses a decimal integer in [lo, hi] (blanks allowed around it); false otherwise.
bool parse_integer(std::string_view s, long long& value, long long lo, long long hi);

/// Trims blanks and CRs from both ends.
std::string_view trim(std::string_view s);

}  // namespace shake::control
