#include "daemon/web/report_runner.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <thread>

extern char** environ;

namespace shake::web {

bool campaign_name_ok(const std::string& name) {
  if (name.empty() || name.size() > 200 || name.front() == '.') return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

void make_report(boost::asio::io_context& io, const std::string& shakectl,
                 const std::string& folder, std::function<void(const std::string&)> done) {
  std::thread([&io, shakectl, folder, done = std::move(done)]() mutable {
    std::string result;
    std::array<int, 2> pipe_fds{};
    if (pipe2(pipe_fds.data(), O_CLOEXEC) != 0) {
      result = "pipe failed";
    } else {
      posix_spawn_file_actions_t actions;
      posix_spawn_file_actions_init(&actions);
      posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 1);
      posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 2);
      std::string arg0 = shakectl;
      std::string arg1 = "report";
      std::string arg2 = folder;
      std::array<char*, 4> argv{arg0.data(), arg1.data(), arg2.data(), nullptr};
      pid_t pid = 0;
      const int rc = posix_spawn(&pid, shakectl.c_str(), &actions, nullptr, argv.data(), environ);
      posix_spawn_file_actions_destroy(&actions);
      close(pipe_fds[1]);
      std::string output;
      std::array<char, 4096> buf{};
      ssize_t n = 0;
      while ((n = read(pipe_fds[0], buf.data(), buf.size())) > 0) {
        if (output.size() < 64 * 1024) output.append(buf.data(), static_cast<std::size_t>(n));
      }
      close(pipe_fds[0]);
      if (rc != 0) {
        result = shakectl + ": cannot start it";
      } else {
        int status = 0;
        waitpid(pid, &status, 0);
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
          result = "shakectl report " + folder + " failed:\n" + output;
        }
      }
    }
    boost::asio::post(io, [done = std::move(done), result] { done(result); });
  }).detach();
}

}  // namespace shake::web
