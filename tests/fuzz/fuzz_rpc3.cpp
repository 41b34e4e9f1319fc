// RPC III bytes -> parse_rpc3_file (every channel, whatever its unit) -> each acceleration
// channel as a reference record, conditioned as `shakectl reference info` does it (at the
// record's own rate) and as the daemon does it (the rig's rate and band).
#include "control/reference/rpc3_loader.hpp"
#include "tests/fuzz/fuzz_reference.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace shake;
  fuzz::refusals_allowed([&] {
    const control::Rpc3File file = control::parse_rpc3_file(fuzz::as_text(data, size), "fuzz.rsp");
    if (file.channels.empty()) fuzz::violated("a file that parses has no channel");
    for (std::size_t c = 0; c < file.channels.size(); ++c) {
      const auto& ch = file.channels[c];
      if (ch.values.size() != file.channels.front().values.size()) {
        fuzz::violated("channels of unequal length");
      }
      if (!ch.values.allFinite()) fuzz::violated("a non-finite sample was accepted");
      if (!ch.g_per_unit) continue;
      fuzz::refusals_allowed([&] {  // a channel beyond the bounds is refused alone
        control::Record r = control::rpc3_record(file, c, "fuzz.rsp");
        fuzz::condition_both_ways(r);
      });
    }
  });
  return 0;
}
