// The commands that read or write a file an operator names: save-frf, load-frf,
// load-reference. They run on the file thread (never on the socket thread: conditioning a long
// record takes a while) with the requesting peer's rights (peer_rights.hpp), and change what
// the core holds only once the file was read and checked.
#include <spdlog/spdlog.h>

#include <filesystem>

#include "config/rig_config.hpp"
#include "control/identify/frf_csv.hpp"
#include "control/reference/reference.hpp"
#include "daemon/core/daemon_core_impl.hpp"
#include "daemon/core/rig_inputs.hpp"
#include "daemon/protocol/replies.hpp"

namespace shake::daemon {
namespace fs = std::filesystem;
using protocol::ErrorCode;

namespace {

JobFailed bad_file(const std::string& message) {
  return {{ErrorCode::BadFile, message}};
}

}  // namespace

DaemonCore::Impl::Reply DaemonCore::Impl::on(const Caller& c, const protocol::SaveFrfRequest& r) {
  const auto frf = current().frf;
  if (!frf) {
    return protocol::reply_error(c.id, {ErrorCode::NoFrf, "no FRF: identify, or load-frf first"});
  }
  const FileIdentity who = c.identity();
  return start(files_, JobKind::SaveFrf, c, [frf, who, path = r.path](const RunTicket&) {
    try {
      const PeerRights as_peer(who);
      control::save_frf_csv(path, *frf);  // atomically, never through a planted symlink
    } catch (const std::exception& e) {
      return JobResult{bad_file(path + ": " + e.what())};
    }
    return JobResult{FrfSaved{path}};
  });
}

DaemonCore::Impl::Reply DaemonCore::Impl::on(const Caller& c, const protocol::LoadFrfRequest& r) {
  const FileIdentity who = c.identity();
  return start(files_, JobKind::LoadFrf, c, [this, who, path = r.path](const RunTicket&) {
    const auto rig = current().rig;
    control::Frf frf;
    try {
      const PeerRights as_peer(who);
      frf = load_rig_frf(*rig, path);
    } catch (const std::exception& e) {
      return JobResult{bad_file(e.what())};
    }
    auto shared = std::make_shared<const control::Frf>(std::move(frf));
    save_current_frf(*shared);
    {
      const std::lock_guard lock(mutex_);
      current_.frf = shared;
      current_.frf_source = path;
    }
    return JobResult{
        FrfLoaded{path, static_cast<std::size_t>(shared->f_hz.size()), shared->outputs}};
  });
}

DaemonCore::Impl::Reply DaemonCore::Impl::on(const Caller& c,
                                             const protocol::LoadReferenceRequest& r) {
  const FileIdentity who = c.identity();
  return start(
      files_, JobKind::LoadReference, c,
      [this, who, path = r.path, channel = r.channel](const RunTicket&) {
        const auto rig = current().rig;
        LoadedReference loaded;
        try {
          const PeerRights as_peer(who);
          loaded = load_rig_reference(*rig, path, channel);
        } catch (const std::exception& e) {
          return JobResult{bad_file(e.what())};
        }
        if (!loaded.fits) {
          return JobResult{
              bad_file(path + ": the reference does not fit the table:\n" + loaded.fit_report)};
        }
        auto ref = std::make_shared<const control::Reference>(loaded.reference);
        {
          const std::lock_guard lock(mutex_);
          current_.reference = ref;
          current_.reference_source = loaded.source;
        }
        return JobResult{ReferenceLoaded{loaded.source, ref->channels, ref->g.rows(), ref->fs_hz,
                                         ref->duration_s(), loaded.conditioned_here}};
      });
}

}  // namespace shake::daemon
