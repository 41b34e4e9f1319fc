// The reference fuzzers' common check: a parsed record, conditioned as `shakectl reference
// info` does it (at the record's own rate) and as the daemon does it (the rig's rate and band),
// gives finite samples. Kept apart from fuzz_support.hpp, which targets without the control
// layer include.
#pragma once

#include <algorithm>

#include "control/reference/conditioning.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace shake::fuzz {

inline void condition_both_ways(control::Record r) {
  r.channel = "X1";
  control::ConditioningSpec info;
  info.fs_hz = 1.0 / r.dt_s;
  info.band_hz = {0.1, std::min(20.0, 0.4 * info.fs_hz)};
  control::condition({r}, info);
  const auto& rig = shipped_rig();
  control::ConditioningSpec daemon;
  daemon.fs_hz = rig.fs_hz;
  daemon.band_hz = rig.iteration.band_hz;
  const auto out = control::condition({r}, daemon);
  if (!out.reference.g.allFinite()) violated("conditioning gave a non-finite sample");
}

}  // namespace shake::fuzz
