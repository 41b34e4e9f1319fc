// `friction`: the actuators' friction measured by slow triangles (daemon/jobs/friction_job.hpp),
// and the `set` that feeds it forward. Nothing changes until the operator sends that `set`
// (and writes the figure into the rig's config for the next start).
#include <spdlog/spdlog.h>

#include "daemon/core/daemon_core_impl.hpp"
#include "daemon/jobs/friction_job.hpp"
#include "daemon/jobs/table_player.hpp"

namespace shake::daemon {

using protocol::ErrorCode;

DaemonCore::Impl::Reply DaemonCore::Impl::on(const Caller& c, const protocol::FrictionRequest&) {
  return start(jobs_, JobKind::Friction, c, [this](const RunTicket& ticket) -> JobResult {
    const auto rig = current().rig;
    SessionPlayer player(session_, ticket);
    FrictionResult result = measure_friction(*rig, player, [&](const std::string& dof, double f) {
      publish_progress(JobKind::Friction, dof, f);
    });
    using F = FrictionResult::Failure;
    switch (result.failure) {
      case F::None:
        break;
      case F::NotRecorded:
      case F::NoTranslation:
        return JobFailed{{ErrorCode::JobFailed, result.message}};
      case F::Limits:
        return JobFailed{{ErrorCode::LimitsExceeded, result.message}};
      case F::RunEnded:
        return JobFailed{{ErrorCode::RunEnded, result.message}};
      case F::Unfit:
        return JobFailed{{ErrorCode::FrictionUnfit, result.message}};
    }
    for (const ActuatorFriction& a : result.actuators) {
      if (a.fit.ok()) {
        spdlog::info(
            "friction: {} ({} triangle) Coulomb {:.0f} N, viscous {:.0f} N s/m, "
            "residual {:.0f} N",
            a.actuator, config::dof_name(a.run), a.fit.coulomb_n, a.fit.viscous_nspm,
            a.fit.residual_rms_n);
      } else {
        spdlog::warn("friction: {} not fitted: {}", a.actuator, a.fit.unfit);
      }
    }
    spdlog::info("friction: median Coulomb {:.0f} N, viscous {:.0f} N s/m; to feed it forward: {}",
                 result.coulomb_n, result.viscous_nspm, friction_set_line(result.coulomb_n));
    return FrictionDone{std::move(result)};
  });
}

}  // namespace shake::daemon
