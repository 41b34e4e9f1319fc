// FRF CSV text -> parse_frf_csv -> the checks against the shipped rig -> the regularised
// inverse the iteration takes of an FRF that fits.
#include "control/identify/frf_check.hpp"
#include "control/identify/frf_csv.hpp"
#include "control/identify/impedance.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace shake;
  fuzz::refusals_allowed([&] {
    const control::Frf frf = control::parse_frf_csv(fuzz::as_text(data, size), "fuzz_frf.csv");
    if (!(frf.fs_hz > 0.0) || frf.segment < 2) fuzz::violated("FRF header out of range");
    const auto& rig = fuzz::shipped_rig();
    if (!control::check_frf_against_rig(frf, rig).empty()) return;
    const auto j = control::regularised_inverse(frf.h, rig.identification.rcond,
                                                rig.iteration.band_hz, frf.f_hz);
    for (Eigen::Index k = 0; k < j.lines(); ++k) {
      if (!j[k].allFinite()) fuzz::violated("an accepted FRF has a non-finite inverse");
    }
  });
  return 0;
}
