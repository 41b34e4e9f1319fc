// Checks a job makes before anything moves: that it may write where its files go, and that
// the file system has room for them. A campaign whose FRF cannot be saved, or whose folder is
// full, must fail before the noise and excitation runs play, not after (issue 24). Run them
// with the rights the job writes with (the peer's: peer_rights.hpp).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "config/rig_config.hpp"

namespace shake::daemon {

/// Whether a file can be created in `dir`: creates and removes a probe file there
/// (O_CREAT | O_EXCL | O_NOFOLLOW), so that the answer is the kernel's for these rights.
/// Nothing, or "<dir>: cannot write there: <errno text>".
std::optional<std::string> cannot_write_in(const std::string& dir);

/// Whether the file system of `dir` has `need_bytes` free for this user (statvfs f_bavail).
/// Nothing, or what is short, in MB.
std::optional<std::string> short_of_space(const std::string& dir, std::uintmax_t need_bytes);

/// What a campaign's files take at most, uncompressed: per run (each control and learning run
/// of each level) the drive and the response in double, plus the noise run, the
/// identification's excitation and response when it identifies, and 1 MB for the rest.
std::uintmax_t campaign_bytes_needed(const config::RigConfig& rig, std::int64_t reference_samples,
                                     int iterations, std::size_t levels, bool identifies);

}  // namespace shake::daemon
