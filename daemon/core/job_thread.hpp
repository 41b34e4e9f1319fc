// A worker thread that runs one job at a time at a lower priority, so that the socket and
// supervisor threads never wait for a run or a file. The daemon has two: the job thread
// (hydraulics ramps, identification, plays, iterations, campaigns, reset) and the file thread
// (loading and saving the files operators name). A job that is asked for while another one
// runs on the same thread is refused (try_start returns false); nothing queues behind it.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "daemon/core/job_kind.hpp"

namespace shake::daemon {

class JobThread {
 public:
  /// Starts the thread at a lower scheduling priority (nice +5 over the daemon).
  explicit JobThread(const char* name = "job");
  ~JobThread();
  JobThread(const JobThread&) = delete;
  JobThread& operator=(const JobThread&) = delete;

  /// What a job hands back: run on the job thread once the job no longer counts as running
  /// (its reply, so that a client may start the next job as soon as it has the reply).
  using Then = std::function<void()>;
  /// Runs `job` on the job thread unless one is running. Any thread.
  bool try_start(JobKind kind, std::function<Then()> job);
  /// The job running, if any.
  [[nodiscard]] std::optional<JobKind> current() const;
  /// The running job changes what it does (e.g. a campaign depressurises after an abort).
  void relabel(JobKind kind);
  [[nodiscard]] bool busy() const { return current().has_value(); }
  /// Blocks until no job runs.
  void wait_idle();

 private:
  void loop();

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  const char* thread_name_;
  std::optional<JobKind> kind_;
  std::function<Then()> job_;
  bool quit_ = false;
  std::thread thread_;
};

}  // namespace shake::daemon
