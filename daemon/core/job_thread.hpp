// The learning/job thread: one lower-priority thread that runs one job at a time
// (hydraulics ramps, identification, plays, iterations, campaigns), so that the socket and
// supervisor threads never wait for a run. A job that is asked for while another one runs is
// refused (try_start returns false); nothing queues behind it.
#pragma once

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

  /// What a job hands back: run on the job thread once the job no longer counts as running
  /// (its reply, so that a client may start the next job as soon as it has the reply).
  using Then = std::function<void()>;
  /// Runs `job` on the job thread unless one is running. Any thread.
  bool try_start(const std::string& name, std::function<Then()> job);
  /// Name of the job running, if any.
  [[nodiscard]] std::optional<std::string> current() const;
  [[nodiscard]] bool busy() const { return current().has_value(); }
  /// Blocks until no job runs.
  void wait_idle();

 private:
  void loop();

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<std::string> name_;
  std::function<Then()> job_;
  bool quit_ = false;
  std::thread thread_;
};

}  // namespace shake::daemon
