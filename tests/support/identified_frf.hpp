// The FRF a rig's own identification measures: a fresh session on `rig`, pressurised, the
// identification job as a campaign runs it. For the tests that then iterate with it, or with
// it on another rig (a bare-table FRF with the specimen on).
#pragma once

#include <stdexcept>
#include <string>

#include "daemon/jobs/identify_job.hpp"
#include "daemon/jobs/table_player.hpp"
#include "daemon/station/rig_session.hpp"

namespace shake::test {

inline control::Frf identified_frf(const config::RigConfig& rig) {
  daemon::RigSession session(rig, true);
  if (!session.start().ok())
    throw std::runtime_error(rig.source_file + ": the session did not start");
  if (session.hydraulics_on(session.ticket()).result != daemon::HydraulicsOn::Result::Reached) {
    throw std::runtime_error(rig.source_file + ": hydraulics did not reach high pressure");
  }
  daemon::SessionPlayer player(session, session.ticket());
  daemon::IdentifyResult id = daemon::identify_rig(rig, player, {});
  if (id.outcome != daemon::RunOutcome::Completed) {
    throw std::runtime_error(rig.source_file + ": identification did not complete");
  }
  return std::move(id.frf);
}

}  // namespace shake::test
