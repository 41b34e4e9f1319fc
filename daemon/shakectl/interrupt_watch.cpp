#include "daemon/shakectl/interrupt_watch.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>

namespace shake::daemon::shakectl {
namespace {

int g_write_fd = -1;  // one watch at a time: shakectl runs one command
struct sigaction g_previous {};

void on_interrupt(int) {
  const int saved = errno;
  const char byte = 1;
  [[maybe_unused]] const ssize_t n = write(g_write_fd, &byte, 1);  // async-signal-safe
  errno = saved;
}

}  // namespace

InterruptWatch::InterruptWatch() {
  if (pipe2(pipe_, O_CLOEXEC | O_NONBLOCK) != 0) return;
  g_write_fd = pipe_[1];
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  installed_ = sigaction(SIGINT, &sa, &g_previous) == 0;
}

InterruptWatch::~InterruptWatch() {
  release();
  for (int fd : pipe_) {
    if (fd >= 0) close(fd);
  }
  g_write_fd = -1;
}

int InterruptWatch::take() {
  int count = 0;
  char bytes[16];
  ssize_t n = 0;
  while ((n = read(pipe_[0], bytes, sizeof bytes)) > 0) count += static_cast<int>(n);
  return count;
}

void InterruptWatch::release() {
  if (!installed_) return;
  sigaction(SIGINT, &g_previous, nullptr);
  installed_ = false;
}

}  // namespace shake::daemon::shakectl
