// RPC III bytes -> parse_rpc3 -> each channel conditioned as `shakectl reference info` does it
// (at the record's own rate) and as the daemon does it (the rig's rate and band).
#include "control/reference/rpc3_loader.hpp"
#include "tests/fuzz/fuzz_reference.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace shake;
  fuzz::refusals_allowed([&] {
    const control::RecordSet records = control::parse_rpc3(fuzz::as_text(data, size), "fuzz.rsp");
    if (records.empty()) fuzz::violated("a file that parses has no channel");
    for (control::Record r : records) {
      if (r.g.size() != records.front().g.size()) fuzz::violated("channels of unequal length");
      if (!r.g.allFinite()) fuzz::violated("a non-finite sample was accepted");
      fuzz::condition_both_ways(r);
    }
  });
  return 0;
}
