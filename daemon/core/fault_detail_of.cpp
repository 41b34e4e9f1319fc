#include "daemon/core/fault_detail_of.hpp"

#include "config/rig_config.hpp"
#include "daemon/station/fault_report.hpp"

namespace shake::daemon {

protocol::FaultDetail fault_detail_of(const FaultRecord& f, const config::RigConfig& rig) {
  // The station words a fault once (fault_report.cpp), as JSON: the station may not see the
  // protocol. Read here as its type, so that a field it renames or drops fails loudly.
  return protocol::decode<protocol::FaultDetail>(fault_json(f, rig));
}

protocol::FaultEvent fault_event_of(const FaultRecord& f, const config::RigConfig& rig) {
  const protocol::FaultDetail detail = fault_detail_of(f, rig);
  protocol::FaultEvent e;
  static_cast<protocol::FaultFacts&>(e) = detail;
  e.actuator = f.trip.actuator;
  e.actuator_name = detail.actuator;
  return e;
}

}  // namespace shake::daemon
