// Files of the campaign folder are written atomically (control/io/atomic_write.hpp): a
// temporary file in the same folder, flushed to disk, then renamed over the target. A crash
// leaves the old file or the new one; its temporary is removed by the next write of the file.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace shake::daemon {

/// Writes `content` to `path` atomically; throws std::system_error naming the path.
void write_file_atomically(const std::string& path, const std::string& content);

/// `t_s,<channels...>` CSV of samples x channels at fs, written atomically.
void write_signals_csv(const std::string& path, const std::vector<std::string>& channels,
                       double fs_hz, const Eigen::MatrixXd& samples);

}  // namespace shake::daemon
