// SHA-256 (FIPS 180-4), for the hash of a file a campaign record names (the configuration it
// ran with): what `sha256sum` prints, so that a lab can check an archived copy.
#pragma once

#include <string>
#include <string_view>

namespace shake::control {

/// The 64 lowercase hex digits of SHA-256(bytes).
std::string sha256_hex(std::string_view bytes);

}  // namespace shake::control
