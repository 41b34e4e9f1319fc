#include "daemon/jobs/atomic_file.hpp"

#include <charconv>

#include "control/io/atomic_write.hpp"

namespace shake::daemon {

void write_file_atomically(const std::string& path, const std::string& content) {
  control::write_file_atomically(path, content);
}

void write_signals_csv(const std::string& path, const std::vector<std::string>& channels,
                       double fs_hz, const Eigen::MatrixXd& samples) {
  std::string out = "t_s";
  for (const auto& c : channels) out += "," + c;
  out += '\n';
  out.reserve(static_cast<std::size_t>(samples.size()) * 14 + out.size());
  char buf[32];
  for (Eigen::Index t = 0; t < samples.rows(); ++t) {
    const double time = static_cast<double>(t) / fs_hz;
    out.append(buf, std::to_chars(buf, buf + sizeof buf, time).ptr);
    for (Eigen::Index c = 0; c < samples.cols(); ++c) {
      out += ',';
      out.append(buf, std::to_chars(buf, buf + sizeof buf, samples(t, c)).ptr);
    }
    out += '\n';
  }
  write_file_atomically(path, out);
}

}  // namespace shake::daemon
