// AT2 text -> parse_at2 -> conditioning as `shakectl reference info` does it (at the record's
// own rate) and as the daemon does it (the rig's rate and band, one channel driven).
#include "control/reference/at2_loader.hpp"
#include "tests/fuzz/fuzz_reference.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace shake;
  fuzz::refusals_allowed([&] {
    const control::GroundMotion m = control::parse_at2(fuzz::as_text(data, size), "fuzz.AT2");
    if (m.g.size() != m.npts) fuzz::violated("NPTS and the samples read differ");
    control::Record r = control::to_record(m);
    fuzz::condition_both_ways(r);
  });
  return 0;
}
