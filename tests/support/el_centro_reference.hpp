// The shipped El Centro 1940 record (NGA-West2 RSN6, 180 / 270 / UP) as the six-channel
// reference of the real-record test (tests/integration) and the bench studies
// (iteration_study, vertical_floor): X / Y / Z of table 1, table 2 the same 0.1 s later, the
// 270 component scaled by 0.6 (its iterated drive needs more than the rig's 0.1 m in y at full
// scale), conditioned at the rig's rate and iteration band.
#pragma once

#include "support/shipped_record_reference.hpp"

namespace shake::test {

/// `duration_s` (0: the record with the default 1 s lead) sets the lead-in and lead-out so
/// that the reference lasts about that long.
inline control::Reference el_centro_reference(const config::RigConfig& rig,
                                              double duration_s = 0.0) {
  const double record_s = 53.72 + 0.1;  // the record and table 2's delay
  return shipped_record_reference(rig, shipped_record("elcentro"), (duration_s - record_s) / 2.0);
}

}  // namespace shake::test
