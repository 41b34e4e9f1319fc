// The learning/job thread: one lower-priority thread that runs one job at a time
// (hydraulics ramps, identification, plays, iterations, campaigns), so that the socket and
// supervisor threads never wait for a run. A job that is asked for while another one runs is
// refused (try_start returns false); nothing queues behind it.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace shake::daemon {

class JobThread {
 public:
  /// Starts the thread at a lower scheduling priority (nice +5 over the daemon).
  JobThread();
  ~JobThread();
  JobThread(const JobThread&) = delete;
  JobThread& operator=(const JobThread&) = delete;

  /// Runs `job` on the job thread unless one is running. Any thread.
  bool try_start(const std::string& name, std::function<void()> job);
  /// Name of the job running, if any.
  [[nodiscard]] std::optional<std::string> current() const;
  [[nodiscard]] bool busy() const { return current().has_value(); }
  /// Job thread: the job's work is done (it only reports from here on).
  void mark_ending() { ending_ = true; }
  /// True between mark_ending() and the start of the next job.
  [[nodiscard]] bool ending() const { return ending_.load(); }
  /// Blocks until no job runs.
  void wait_idle();

 private:
  void loop();

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<std::string> name_;
  std::function<void()> job_;
  bool quit_ = false;
  std::atomic<bool> ending_{false};
  std::thread thread_;
};

}  // namespace shake::daemon
