// Ctrl-C while shakectl waits for a command that moves the table. Before, SIGINT simply ended
// shakectl and the run went on in the daemon, silently. Now the waiting loop sees each Ctrl-C
// on a file descriptor (a self-pipe the handler writes to) and decides what it means: the
// first sends `stop`, the second `abort`, and the default action comes back for a third.
#pragma once

namespace shake::daemon::shakectl {

class InterruptWatch {
 public:
  /// Catches SIGINT from here on (no SA_RESTART: a blocked read returns).
  InterruptWatch();
  /// Puts back what SIGINT did before.
  ~InterruptWatch();
  InterruptWatch(const InterruptWatch&) = delete;
  InterruptWatch& operator=(const InterruptWatch&) = delete;

  /// Readable while an interrupt is pending.
  [[nodiscard]] int fd() const { return pipe_[0]; }
  /// The interrupts since the last call (and the pipe emptied).
  int take();
  /// SIGINT's default action again (the next Ctrl-C ends shakectl).
  void release();

 private:
  int pipe_[2] = {-1, -1};
  bool installed_ = false;
};

}  // namespace shake::daemon::shakectl
