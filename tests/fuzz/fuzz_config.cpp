// YAML text -> parse_rig_config: the document reader, every section reader and the validator.
// It never throws; a refused file has at least one located error, an accepted one none.
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace shake;
  const config::LoadResult r = config::parse_rig_config(fuzz::as_text(data, size), "fuzz.yaml");
  if (r.ok() != r.errors.empty()) fuzz::violated("a rig both accepted and refused");
  for (const auto& e : r.errors) {
    if (e.message.empty()) fuzz::violated("an error without a message");
  }
  return 0;
}
