// What every fuzz target shares: the input as text, the shipped rig, and the rule for
// exceptions. A loader may refuse its input only with config::InputError (a located message)
// or, from conditioning's bounds, std::invalid_argument; anything else that escapes (bad_alloc,
// length_error, out_of_range, a sanitizer report) is a finding. Targets are built twice: as
// libFuzzer programs (SHAKE_FUZZ=ON, clang) and as replay programs that run the checked-in
// corpus in the normal test suite (replay_main.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "config/diagnostic.hpp"
#include "config/load.hpp"

namespace shake::fuzz {

inline std::string as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// The shipped simulated rig (config/sim.yaml), loaded once.
inline const config::RigConfig& shipped_rig() {
  static const config::RigConfig rig =
      config::load_rig_config_or_throw(SHAKE_SOURCE_DIR "/config/sim.yaml");
  return rig;
}

/// An invariant of the code under test does not hold: report it like a crash.
[[noreturn]] inline void violated(const std::string& what) {
  std::fprintf(stderr, "fuzz invariant violated: %s\n", what.c_str());
  std::abort();
}

/// Runs `body`; the refusals a loader may give are fine, every other exception escapes.
template <class Body>
void refusals_allowed(Body&& body) {
  try {
    body();
  } catch (const config::InputError& e) {
    if (std::string(e.what()).empty()) violated("an InputError without a message");
  } catch (const std::invalid_argument&) {
  }
}

}  // namespace shake::fuzz
