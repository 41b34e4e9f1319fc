// The replies and events of docs/protocol.md, field by field: made from the same field lists
// that to_json and from_json walk (wire_fields.hpp), so that the docs cannot say other than
// the code (a test compares them; `shakectl protocol-table --replies` prints it).
#pragma once

#include <string>

namespace shake::protocol {

/// Markdown: the envelope, each command's reply, each event, and the objects inside them.
std::string markdown_wire_reference();

}  // namespace shake::protocol
