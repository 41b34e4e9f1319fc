// Socket bytes -> LineFramer -> UTF-8 check -> parse_request, as the socket thread does it
// (daemon/lib/line_framer.hpp and protocol.hpp as they are in this tree; point `parse` at the
// protocol library of the day). The first byte chooses where the stream is cut in two reads.
//
// Beyond "no crash", a request the parser accepts must carry values its handlers can use as
// they are: an integer field must fit the int the handlers read (`"iterations": 4294967297`
// must be refused, not wrap to 1), a number must be finite.
#include <string_view>
#include <vector>

#include "daemon/lib/line_framer.hpp"
#include "daemon/lib/protocol.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using namespace shake;

void check_accepted(const daemon::Request& request) {
  for (const auto& field : request.spec->fields) {
    const auto it = request.args.find(field.name);
    if (it == request.args.end() || it->is_null()) continue;
    if (field.type == daemon::FieldType::Integer) {
      // get<int>() is what the handlers call; it must give back the value the client sent.
      const bool fits = it->is_number_unsigned() ? it->get<std::uint64_t>() <= 2147483647u
                                                 : it->get<std::int64_t>() >= -2147483648LL &&
                                                       it->get<std::int64_t>() <= 2147483647LL;
      if (!fits) {
        fuzz::violated(std::string("accepted integer field '") + field.name + "' = " + it->dump() +
                       " does not fit the int its handler reads");
      }
    }
    if (field.type == daemon::FieldType::Number && !std::isfinite(it->get<double>())) {
      fuzz::violated(std::string("accepted non-finite number field '") + field.name + "'");
    }
  }
}

void parse(const std::string& line) {
  if (!daemon::is_valid_utf8(line)) return;  // answered invalid_utf8 before parsing
  const daemon::ParsedRequest parsed = daemon::parse_request(line);
  if (const auto* request = std::get_if<daemon::Request>(&parsed.result)) {
    if (request->spec == nullptr || request->cmd != request->spec->name) {
      fuzz::violated("accepted request without its command's spec");
    }
    check_accepted(*request);
  }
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
