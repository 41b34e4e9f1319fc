#include "daemon/jobs/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace shake::daemon {

void write_file_atomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write " + tmp + ": " + std::strerror(errno));
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      ::close(fd);
      throw std::runtime_error("cannot write " + tmp + ": " + why);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    throw std::runtime_error("cannot flush " + tmp + ": " + std::strerror(errno));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + std::strerror(errno));
  }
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
