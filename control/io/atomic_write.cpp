#include "control/io/atomic_write.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <filesystem>
#include <system_error>

namespace shake::control {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(int err, const std::string& what) {
  throw std::system_error(err, std::generic_category(), what);
}

/// The pid of `<name>.tmp.<pid>`, or 0 when `file` is not a temporary of `name`.
pid_t temporary_pid(std::string_view file, std::string_view name) {
  const std::string_view mark = ".tmp.";
  if (file.size() <= name.size() + mark.size() || file.substr(0, name.size()) != name ||
      file.substr(name.size(), mark.size()) != mark) {
    return 0;
  }
  const std::string_view digits = file.substr(name.size() + mark.size());
  pid_t pid = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), pid);
  return ec == std::errc() && end == digits.data() + digits.size() && pid > 0 ? pid : 0;
}

bool process_gone(pid_t pid) {
  return pid == ::getpid() || (::kill(pid, 0) != 0 && errno == ESRCH);
}

void write_all(int fd, std::string_view bytes, const std::string& path) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail(errno, "writing " + path);
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
}

/// fsync of the folder holding `path`, so that the rename is on disk too.
void sync_folder(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  const int fd = ::open(parent.empty() ? "." : parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;  // the file is in place; only its durability is not forced
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

int remove_stale_temporaries(const std::string& path) noexcept {
  int removed = 0;
  std::error_code ec;
  const fs::path target(path);
  const std::string name = target.filename().string();
  const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  for (auto it = fs::directory_iterator(parent, ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    const pid_t pid = temporary_pid(it->path().filename().string(), name);
    if (pid == 0 || !it->is_regular_file(ec) || !process_gone(pid)) continue;
    if (fs::remove(it->path(), ec)) ++removed;
  }
  return removed;
}

void write_file_atomically(const std::string& path, std::string_view content) {
  remove_stale_temporaries(path);
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  // A new file only: never through a symlink, never into a file someone put there (a viewer's
  // symlink at the temporary's name would otherwise redirect a motion user's save into a file
  // of theirs). Whatever holds the name is this process's own leftover or planted: unlink it
  // (that removes a symlink, not its target) and create afresh.
  constexpr int kFlags = O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC;
  int fd = ::open(tmp.c_str(), kFlags, 0644);
  if (fd < 0 && errno == EEXIST && ::unlink(tmp.c_str()) == 0) fd = ::open(tmp.c_str(), kFlags, 0644);
  if (fd < 0) fail(errno, "creating " + tmp);
  try {
    write_all(fd, content, tmp);
    if (::fsync(fd) != 0) fail(errno, "fsync " + tmp);
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(err, "closing " + tmp);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(err, "renaming " + tmp + " to " + path);
  }
  sync_folder(path);
}

}  // namespace shake::control
