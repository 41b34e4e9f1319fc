// The FRF a rig's own identification measures: a fresh session on `rig`, pressurised, the
// identification job as a campaign runs it. For the tests that then iterate with it, or with
// it on another rig (a bare-table FRF with the specimen on).
//
// An identification is the longest part of the suites that iterate with one (120 s of rig
// time), and eight test processes of a run identify the same few shipped rigs. So the FRF of a
// shipped rig (as loaded, its friction feed-forward aside) is kept in the build folder under a
// key of the test program's own file and the rig: the first process to need it identifies,
// the others read what it measured, and a rebuilt program identifies afresh (and removes what
// its earlier builds kept). Whether it came from the cache or not, the caller gets the FRF as
// read back from its file.
#pragma once

#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "config/load.hpp"
#include "control/identify/frf_csv.hpp"
#include "control/io/sha256.hpp"
#include "daemon/jobs/identify_job.hpp"
#include "daemon/jobs/table_player.hpp"
#include "daemon/station/rig_session.hpp"

namespace shake::test {

inline control::Frf identify_afresh(const config::RigConfig& rig) {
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

/// Where `rig`'s identification is kept, `<program>/<its build>/<rig>.frf.csv` under the build
/// folder, or "" when `rig` is not its file as loaded (with any friction feed-forward): a rig
/// changed otherwise is identified afresh every time.
inline std::filesystem::path identification_path(const config::RigConfig& rig) {
  if (rig.source_file.empty()) return {};
  const config::LoadResult loaded = config::load_rig_config(rig.source_file);
  if (!loaded.ok()) return {};
  config::RigConfig as_loaded = *loaded.rig;
  as_loaded.servo.friction_compensation = rig.servo.friction_compensation;
  if (!(as_loaded == rig)) return {};
  std::array<char, 4096> exe{};
  const ssize_t n = readlink("/proc/self/exe", exe.data(), exe.size() - 1);
  struct stat st {};
  if (n <= 0 || stat(exe.data(), &st) != 0) return {};
  std::array<char, 64> build{};
  std::snprintf(build.data(), build.size(), "%lld %lld.%09ld", static_cast<long long>(st.st_size),
                static_cast<long long>(st.st_mtim.tv_sec), st.st_mtim.tv_nsec);
  std::array<char, 64> friction{};
  std::snprintf(friction.data(), friction.size(), "%.17g %.17g",
                rig.servo.friction_compensation.coulomb_n,
                rig.servo.friction_compensation.smoothing_mps);
  const auto hash = [](const std::string& text, std::size_t chars) {
    return control::sha256_hex(text).substr(0, chars);
  };
  return std::filesystem::path(SHAKE_BINARY_DIR) / "tests" / "identified-frf" /
         hash(exe.data(), 16) / hash(build.data(), 16) /
         (hash(std::string(friction.data()) + '\n' + rig.source_text, 32) + ".frf.csv");
}

inline control::Frf identified_frf(const config::RigConfig& rig) {
  const std::filesystem::path cached = identification_path(rig);
  if (cached.empty()) return identify_afresh(rig);
  if (!std::filesystem::exists(cached)) {
    const control::Frf frf = identify_afresh(rig);
    std::filesystem::create_directories(cached.parent_path());
    control::save_frf_csv(cached.string(), frf);  // atomically: a reader never sees half
    // What earlier builds of this program kept is stale: removed, so the folder stays small.
    std::error_code ec;
    const auto program = cached.parent_path().parent_path();
    for (const auto& e : std::filesystem::directory_iterator(program, ec)) {
      if (e.path() != cached.parent_path()) std::filesystem::remove_all(e.path(), ec);
    }
  }
  return control::load_frf_csv(cached.string());
}

}  // namespace shake::test
