// Reference CSV text -> parse_reference_csv -> conditioning of every column as
// `shakectl reference info` does it, and of all columns together at the rig's rate.
#include <algorithm>

#include "control/reference/conditioning.hpp"
#include "control/reference/reference_csv.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace shake;
  fuzz::refusals_allowed([&] {
    const control::RecordSet records =
        control::parse_reference_csv(fuzz::as_text(data, size), "fuzz.csv");
    for (const auto& r : records) {
      control::ConditioningSpec info;
      info.fs_hz = 1.0 / r.dt_s;
      info.band_hz = {0.1, std::min(20.0, 0.4 * info.fs_hz)};
      control::condition({r}, info);
    }
    control::ConditioningSpec daemon;
    daemon.fs_hz = fuzz::shipped_rig().fs_hz;
    daemon.band_hz = fuzz::shipped_rig().iteration.band_hz;
    const auto out = control::condition(records, daemon);
    if (!out.reference.g.allFinite()) fuzz::violated("conditioning gave a non-finite sample");
  });
  return 0;
}
