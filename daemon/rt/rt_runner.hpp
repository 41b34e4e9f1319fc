// The real-time runner: hardening, the servo thread and the periodic loop put together.
//
//   RtRunner runner(options, tick);   // tick: noexcept body(const TickInfo&)
//   RtReport r = runner.start();      // log_report(r); if (!r.ok()) refuse to start
//   ... runner.status(), runner.faulted(), runner.events() from non-RT threads ...
//   runner.stop();
//
// Real time (RunnerOptions::virtual_time false): process hardening, /dev/cpu_dma_latency held
// at 0, SCHED_FIFO thread, RealClock. Virtual time (simulated backend only): a SCHED_OTHER
// thread on a VirtualClock that jumps to each tick, so the run goes as fast as the CPU allows.
// A pacer (RunnerOptions::pacer: the DAQ board's scan clock) replaces the real clock's sleep;
// in virtual time the virtual clock paces (an emulated board's scans follow the plant's tick).
#pragma once

#include <memory>
#include <optional>

#include "config/rig_config.hpp"
#include "daemon/rt/clock.hpp"
#include "daemon/rt/hardening.hpp"
#include "daemon/rt/latency_stats.hpp"
#include "daemon/rt/pacer.hpp"
#include "daemon/rt/periodic_loop.hpp"
#include "daemon/rt/preflight.hpp"
#include "daemon/rt/rt_report.hpp"
#include "daemon/rt/rt_thread.hpp"

namespace shake::daemon::rt {

struct RunnerOptions {
  config::RealtimeConfig realtime;
  LoopTiming timing;
  bool virtual_time = false;
  std::uint64_t max_ticks = 0;  ///< 0: until stop()
  HardeningOptions hardening;   ///< its `require` is implied by realtime.require
  Pacer* pacer = nullptr;       ///< real time only: what ends each period (outlives the runner)
  /// Real time only, for the start-up checks (preflight.hpp): the rig's Comedi devices (their
  /// interrupts), and where /sys and /proc are read ("": this machine).
  std::vector<std::string> comedi_devices;
  SystemFiles system;

  /// From the rig: realtime section, fs_hz; `virtual_time` for the simulated backend.
  static RunnerOptions from_rig(const config::RigConfig& rig, bool virtual_time) {
    RunnerOptions o;
    o.realtime = rig.realtime;
    o.timing = loop_timing(rig);
    o.virtual_time = virtual_time;
    o.comedi_devices = rt::comedi_devices(rig);  // the function, not the member
    return o;
  }
};

template <class Tick>
class RtRunner {
 public:
  RtRunner(const RunnerOptions& options, Tick& tick)
      : options_(options),
        clock_(options.virtual_time ? std::unique_ptr<Clock>(std::make_unique<VirtualClock>())
                                    : std::unique_ptr<Clock>(std::make_unique<RealClock>())),
        stats_(std::make_unique<LatencyStats>()),
        events_(std::make_unique<LoopEventRing>()),
        loop_(*clock_, options.timing, tick, *stats_, events_.get(),
              options.virtual_time ? nullptr : options.pacer) {}
  ~RtRunner() { stop(); }
  RtRunner(const RtRunner&) = delete;
  RtRunner& operator=(const RtRunner&) = delete;

  /// Hardens the process (real time only) and starts the servo thread. Not ok(): nothing runs.
  RtReport start() {
    RtReport report;
    const bool real = !options_.virtual_time;
    if (real) {
      // Kernel, CPU, interrupt, governor: a non-PREEMPT_RT kernel refuses when required.
      PreflightInputs preflight;
      preflight.cpu = options_.realtime.cpu;
      preflight.priority = options_.realtime.priority;
      preflight.require = options_.realtime.require;
      preflight.comedi_devices = options_.comedi_devices;
      startup_checks(preflight, options_.system, report);
      if (!report.ok()) return report;
      HardeningOptions hardening = options_.hardening;
      hardening.require = hardening.require || options_.realtime.require;
      report.merge(harden_process(hardening));
      if (!report.ok()) return report;
      dma_.emplace(report);
    }
    RtThreadOptions thread;
    thread.realtime = real;
    thread.priority = options_.realtime.priority;
    thread.cpu = options_.realtime.cpu;
    thread.require = real && options_.realtime.require;
    report.merge(thread_.start(thread, [this] { loop_.run(options_.max_ticks); }));
    if (!report.ok()) dma_.reset();
    return report;
  }

  /// Stops the loop and joins the thread (idempotent).
  void stop() {
    loop_.request_stop();
    thread_.join();
  }
  /// Waits for a run bounded by RunnerOptions::max_ticks to finish.
  void wait() { thread_.join(); }

  [[nodiscard]] LatencySnapshot status() const { return stats_->snapshot(); }
  [[nodiscard]] const LatencyStats& stats() const { return *stats_; }
  [[nodiscard]] bool faulted() const { return loop_.faulted(); }
  void clear_fault() { loop_.clear_fault(); }
  [[nodiscard]] std::uint64_t progress() const { return loop_.progress(); }
  /// Consumer side of the loop's event ring (one non-RT thread drains it).
  [[nodiscard]] LoopEventRing& events() { return *events_; }
  [[nodiscard]] Clock& clock() { return *clock_; }
  [[nodiscard]] const RtThread& thread() const { return thread_; }

 private:
  RunnerOptions options_;
  std::unique_ptr<Clock> clock_;
  std::unique_ptr<LatencyStats> stats_;
  std::unique_ptr<LoopEventRing> events_;
  PeriodicLoop<Tick> loop_;
  std::optional<DmaLatencyHold> dma_;
  RtThread thread_;
};

}  // namespace shake::daemon::rt
