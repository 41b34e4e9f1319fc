// Iteration state bytes -> parse_state -> resuming the spectral core from it, as
// `campaign --resume` does. Each input is tried as it is and with its trailing checksum made
// right, so that the fuzzer gets past the checksum to the fields behind it.
#include <cstring>

#include "control/iterate/spectral_iteration.hpp"
#include "control/iterate/state_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

std::uint64_t fnv1a(const char* p, std::size_t n) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < n; ++i) h = (h ^ static_cast<unsigned char>(p[i])) * 1099511628211ull;
  return h;
}

void load_and_resume(const std::string& bytes) {
  using namespace shake;
  fuzz::refusals_allowed([&] {
    control::iterate::IterationState st = control::iterate::parse_state(bytes, "fuzz_state.bin");
    if (st.channels() < 1 || st.lines() < 1) fuzz::violated("empty state accepted");
    config::IterationConfig settings = fuzz::shipped_rig().iteration;
    settings.method = st.method;
    control::iterate::SpectralIteration resumed(std::move(st), settings);
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes = shake::fuzz::as_text(data, size);
  load_and_resume(bytes);
  if (bytes.size() >= 8) {
    const std::uint64_t sum = fnv1a(bytes.data(), bytes.size() - 8);
    std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
    load_and_resume(bytes);
  }
  return 0;
}
