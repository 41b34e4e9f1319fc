// RPC III bytes -> parse_rpc3 -> each channel conditioned as `shakectl reference info` does it
// (at the record's own rate) and as the daemon does it (the rig's rate and band).
#include "control/reference/conditioning.hpp"
#include "control/reference/rpc3_loader.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace shake;
  fuzz::refusals_allowed([&] {
    const control::RecordSet records = control::parse_rpc3(fuzz::as_text(data, size), "fuzz.rsp");
    if (records.empty()) fuzz::violated("a file that parses has no channel");
    for (control::Record r : records) {
      if (r.g.size() != records.front().g.size()) fuzz::violated("channels of unequal length");
      if (!r.g.allFinite()) fuzz::violated("a non-finite sample was accepted");
      r.channel = "X1";
      control::ConditioningSpec info;
      info.fs_hz = 1.0 / r.dt_s;
      info.band_hz = {0.1, std::min(20.0, 0.4 * info.fs_hz)};
      control::condition({r}, info);
      const auto& rig = fuzz::shipped_rig();
      control::ConditioningSpec daemon;
      daemon.fs_hz = rig.fs_hz;
      daemon.band_hz = rig.iteration.band_hz;
      const auto out = control::condition({r}, daemon);
      if (!out.reference.g.allFinite()) fuzz::violated("conditioning gave a non-finite sample");
    }
  });
  return 0;
}
