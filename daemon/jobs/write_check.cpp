#include "daemon/jobs/write_check.hpp"

#include <fcntl.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>

#include "daemon/rt/errno_text.hpp"

namespace shake::daemon {

std::optional<std::string> cannot_write_in(const std::string& dir) {
  static std::atomic<unsigned> serial{0};
  const std::string probe = dir + "/.shaketable-write-check." + std::to_string(getpid()) + "." +
                            std::to_string(serial.fetch_add(1));
  const int fd = open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) return dir + ": cannot write there: " + rt::errno_text(errno);
  close(fd);
  unlink(probe.c_str());
  return std::nullopt;
}

std::optional<std::string> short_of_space(const std::string& dir, std::uintmax_t need_bytes) {
  struct statvfs st {};
  if (statvfs(dir.c_str(), &st) != 0) {
    return dir + ": cannot see its free space: " + rt::errno_text(errno);
  }
  const auto free_bytes = static_cast<std::uintmax_t>(st.f_bavail) * st.f_frsize;
  if (free_bytes >= need_bytes) return std::nullopt;
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s: %.1f MB free, and the campaign's files may take %.1f MB",
                dir.c_str(), static_cast<double>(free_bytes) / 1e6,
                static_cast<double>(need_bytes) / 1e6);
  return std::string(buf);
}

std::uintmax_t campaign_bytes_needed(const config::RigConfig& rig, std::int64_t reference_samples,
                                     int iterations, std::size_t levels, bool identifies) {
  const auto channels = static_cast<std::uintmax_t>(rig.channels.size());
  auto per_sample = channels * 2 * sizeof(double);  // drive and response
  if (rig.recording.actuator_signals) {             // four floats per actuator and the supply's
    const auto actuators = static_cast<std::uintmax_t>(rig.actuator_count());
    const auto every = static_cast<std::uintmax_t>(std::max(rig.recording.actuator_every, 1));
    per_sample += ((4 * actuators + 1) * sizeof(float) + every - 1) / every;
  }
  const auto samples = static_cast<std::uintmax_t>(std::max<std::int64_t>(reference_samples, 0));
  // Each control run k = 0..N and its learning run (adaptive, secant), per level.
  const auto runs = static_cast<std::uintmax_t>(2 * (std::max(iterations, 0) + 1)) *
                    std::max<std::size_t>(levels, 1);
  const auto noise = static_cast<std::uintmax_t>(rig.identification.noise_duration_s * rig.fs_hz);
  std::uintmax_t bytes = runs * samples * per_sample + noise * per_sample;
  if (identifies) {
    bytes += static_cast<std::uintmax_t>(rig.identification.duration_s * rig.fs_hz) * per_sample;
  }
  return bytes + 1'000'000;
}

}  // namespace shake::daemon
