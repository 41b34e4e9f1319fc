#include "daemon/core/job_thread.hpp"

#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace shake::daemon {

JobThread::JobThread(const char* name) : thread_name_(name), thread_([this] { loop(); }) {}

JobThread::~JobThread() {
  {
    const std::lock_guard lock(mutex_);
    quit_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

bool JobThread::try_start(JobKind kind, std::function<Then()> job) {
  {
    const std::lock_guard lock(mutex_);
    if (kind_ || quit_) return false;
    kind_ = kind;
    job_ = std::move(job);
  }
  cv_.notify_all();
  return true;
}

std::optional<JobKind> JobThread::current() const {
  const std::lock_guard lock(mutex_);
  return kind_;
}

void JobThread::relabel(JobKind kind) {
  const std::lock_guard lock(mutex_);
  if (kind_) kind_ = kind;
}

void JobThread::wait_idle() {
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [&] { return !kind_.has_value(); });
}

void JobThread::loop() {
  // Below the socket thread and far below the SCHED_FIFO servo thread: a long FFT or a file
  // write never competes with either. (setpriority on a thread id acts on that thread only.)
  if (setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 5) != 0) {
    spdlog::warn("{} thread: setpriority: {}", thread_name_, std::strerror(errno));
  }
  std::unique_lock lock(mutex_);
  for (;;) {
    cv_.wait(lock, [&] { return quit_ || job_ != nullptr; });
    if (job_ == nullptr) return;
    auto job = std::move(job_);
    job_ = nullptr;
    const char* name = job_name(*kind_);
    lock.unlock();
    Then then;
    try {
      then = job();
    } catch (const std::exception& e) {
      spdlog::error("job '{}' failed: {}", name, e.what());
    }
    lock.lock();
    kind_.reset();
    cv_.notify_all();
    if (then) {
      lock.unlock();
      then();
      lock.lock();
    }
  }
}

}  // namespace shake::daemon
