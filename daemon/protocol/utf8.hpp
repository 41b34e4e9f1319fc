// The protocol's lines are UTF-8: the socket refuses a line that is not (invalid_utf8), and
// shakectl refuses an argument that is not before it builds a request of it.
#pragma once

#include <string_view>

namespace shake::protocol {

/// True when `text` is well-formed UTF-8 (no overlongs, no surrogates, <= U+10FFFF).
bool is_valid_utf8(std::string_view text);

}  // namespace shake::protocol
