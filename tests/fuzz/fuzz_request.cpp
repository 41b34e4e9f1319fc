// Socket bytes -> LineFramer -> UTF-8 check -> protocol::parse_request, as the socket thread
// does it. The first byte chooses where the stream is cut in two reads.
//
// Beyond "no crash", a request the parser accepts must carry exactly what the client sent,
// within the command table's ranges: its typed request, written back (protocol::to_json),
// gives every field the client gave, with the same value (`"iterations": 4294967297` must be
// refused, not wrap to 1), numbers finite and in their range.
#include <cmath>
#include <string_view>
#include <vector>

#include "daemon/lib/line_framer.hpp"
#include "daemon/protocol/parse_request.hpp"
#include "daemon/protocol/utf8.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using namespace shake;
using nlohmann::json;

void check_accepted(const json& sent, const protocol::ParsedRequest& r) {
  const json back = protocol::to_json(r.request);
  for (const auto& field : r.spec->fields) {
    const auto it = sent.find(field.name);
    if (it == sent.end() || it->is_null() || *it == json(false)) continue;
    const auto got = back.find(field.name);
    if (got == back.end() || *got != *it) {
      fuzz::violated(std::string("accepted field '") + field.name + "' = " + it->dump() +
                     " reaches the handler as " + (got == back.end() ? "nothing" : got->dump()));
    }
    if ((field.type == protocol::FieldType::Number || field.type == protocol::FieldType::Integer)) {
      const double v = it->get<double>();
      if (!std::isfinite(v) || (field.range && !field.range->holds(v))) {
        fuzz::violated(std::string("accepted number field '") + field.name + "' = " + it->dump() +
                       " outside its range");
      }
    }
  }
}

void parse(const std::string& line) {
  if (!protocol::is_valid_utf8(line)) return;  // answered invalid_utf8 before parsing
  const protocol::ParseResult parsed = protocol::parse_request(line);
  const auto* request = std::get_if<protocol::ParsedRequest>(&parsed.result);
  if (request == nullptr) return;
  if (request->spec == nullptr || protocol::command_of(request->request) != request->spec->id) {
    fuzz::violated("accepted request without its command's spec");
  }
  check_accepted(json::parse(line), *request);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  const std::size_t cut = std::min<std::size_t>(data[0] * 7u, bytes.size());
  // A small limit, so that oversized lines are reached by small inputs.
  daemon::LineFramer framer(256);
  std::vector<daemon::FramedLine> lines;
  framer.feed(bytes.substr(0, cut), lines);
  framer.feed(bytes.substr(cut), lines);
  for (const auto& l : lines) {
    if (l.text.size() > 256) fuzz::violated("a framed line over the limit");
    if (l.text.find('\n') != std::string::npos) fuzz::violated("a newline inside a framed line");
    if (l.oversized && !l.text.empty()) fuzz::violated("an oversized report with text");
    if (!l.oversized) parse(l.text);
  }
  return 0;
}
