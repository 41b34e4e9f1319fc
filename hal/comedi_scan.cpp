#include "hal/comedi_scan.hpp"

#include "hal/monotonic_ns.hpp"

#include <fcntl.h>
#include <poll.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace shake::hal {

namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr std::size_t kStagedScans = 64;  // read per call at most; more waiting is drained

const char* trigger_name(unsigned src) {
  switch (src) {
    case TRIG_NONE:
      return "TRIG_NONE";
    case TRIG_NOW:
      return "TRIG_NOW";
    case TRIG_FOLLOW:
      return "TRIG_FOLLOW";
    case TRIG_TIMER:
      return "TRIG_TIMER";
    case TRIG_COUNT:
      return "TRIG_COUNT";
    case TRIG_EXT:
      return "TRIG_EXT";
    case TRIG_INT:
      return "TRIG_INT";
    case 0:
      return "none";
    default:
      return "several";
  }
}

/// Each source a mask holds, "TRIG_FOLLOW | TRIG_EXT" ("none" for none).
std::string trigger_names(unsigned mask) {
  std::string out;
  for (const int source : {TRIG_NOW, TRIG_FOLLOW, TRIG_TIMER, TRIG_COUNT, TRIG_EXT, TRIG_INT}) {
    const auto one = static_cast<unsigned>(source);
    if ((mask & one) != 0) out += (out.empty() ? "" : " | ") + std::string(trigger_name(one));
  }
  return out.empty() ? "none" : out;
}

const char* test_step(int rc) {
  switch (rc) {
    case 1:
      return "a trigger source it does not support";
    case 2:
      return "a combination of trigger sources it does not support";
    case 3:
      return "an argument out of its range";
    case 4:
      return "an argument it had to adjust";
    case 5:
      return "a channel list it cannot scan";
    default:
      return "an invalid command";
  }
}

/// What command_test changed of what was asked, in words ("scan_begin_arg 1000000 -> 1000050").
std::string changes(const comedi_cmd& asked, const comedi_cmd& got) {
  std::string out;
  const auto src = [&](const char* name, unsigned a, unsigned g) {
    if (a == g) return;
    out += std::string(out.empty() ? "" : "; ") + name + " " + trigger_name(a) + " -> " +
           trigger_name(g);
  };
  const auto arg = [&](const char* name, unsigned a, unsigned g, const char* unit) {
    if (a == g) return;
    out += std::string(out.empty() ? "" : "; ") + name + " " + std::to_string(a) + " -> " +
           std::to_string(g) + unit;
  };
  src("start_src", asked.start_src, got.start_src);
  src("scan_begin_src", asked.scan_begin_src, got.scan_begin_src);
  arg("scan_begin_arg", asked.scan_begin_arg, got.scan_begin_arg, " ns");
  src("convert_src", asked.convert_src, got.convert_src);
  src("scan_end_src", asked.scan_end_src, got.scan_end_src);
  arg("scan_end_arg", asked.scan_end_arg, got.scan_end_arg, " channels");
  src("stop_src", asked.stop_src, got.stop_src);
  arg("stop_arg", asked.stop_arg, got.stop_arg, "");
  return out.empty() ? "nothing it reports" : out;
}

}  // namespace

std::optional<std::string> ComediScan::setup(comedi_t* dev, const std::string& path,
                                             unsigned subdevice,
                                             const std::vector<unsigned>& chanspecs,
                                             std::int64_t period_ns, std::int64_t convert_ns) {
  cancel();
  dev_ = dev;
  path_ = path;
  period_ns_ = period_ns;
  failure_ = Failure::None;
  errno_ = 0;
  const std::string where = path + " subdevice " + std::to_string(subdevice);
  const int flags = comedi_get_subdevice_flags(dev, subdevice);
  if (flags < 0 || (flags & SDF_CMD_READ) == 0) {
    return where +
           ": pacing: daq needs a hardware-timed input command (SDF_CMD_READ), which "
           "this subdevice does not offer";
  }
  sample_bytes_ = (flags & SDF_LSAMPL) != 0 ? sizeof(lsampl_t) : sizeof(sampl_t);
  chanlist_ = chanspecs;
  scan_bytes_ = sample_bytes_ * chanlist_.size();
  scan_.assign(chanlist_.size(), 0);
  staging_.assign(scan_bytes_ * kStagedScans, 0);
  staged_ = 0;

  comedi_cmd asked{};
  asked.subdev = subdevice;
  asked.flags = CMDF_WAKE_EOS;  // wake the reader at each end of scan, not per buffer chunk
  asked.start_src = TRIG_NOW;
  asked.scan_begin_src = TRIG_TIMER;
  asked.scan_begin_arg = static_cast<unsigned>(period_ns);
  asked.convert_src = TRIG_TIMER;
  // 0: as fast as the board converts (it rounds this up to its minimum).
  asked.convert_arg = static_cast<unsigned>(convert_ns);
  asked.scan_end_src = TRIG_COUNT;
  asked.scan_end_arg = static_cast<unsigned>(chanlist_.size());
  asked.stop_src = TRIG_NONE;
  asked.chanlist = chanlist_.data();
  asked.chanlist_len = static_cast<unsigned>(chanlist_.size());

  const auto test = [&](comedi_cmd& c) {
    int rc = 0;
    for (int pass = 0; pass < 3; ++pass) {  // adjusted arguments are tested again
      rc = comedi_command_test(dev, &c);
      if (rc != 3 && rc != 4) break;
    }
    return rc;
  };
  cmd_ = asked;
  int rc = test(cmd_);
  if (rc == 1 || rc == 2) {  // a board that converts a scan's channels at once
    asked.convert_src = TRIG_NOW;
    cmd_ = asked;
    rc = test(cmd_);
  }
  if (rc < 0) return where + ": comedi_command_test: " + comedi_strerror(comedi_errno());
  comedi_cmd offered{};
  if ((rc == 1 || rc == 2) && comedi_get_cmd_src_mask(dev, subdevice, &offered) == 0 &&
      (offered.scan_begin_src & TRIG_TIMER) == 0) {
    // adv_pci1710's ai_cmdtest, for one: scan_begin TRIG_FOLLOW only. Its scans would follow
    // one another at the conversion rate, the channels spread over the whole period, so the
    // board's clock cannot start one scan per loop period: no fallback is taken in silence.
    return where + ": pacing: daq: this board starts no scan by a timer (its command offers "
                   "scan_begin " + trigger_names(offered.scan_begin_src) +
           " only): its scans follow one another, the inputs converted across the whole period, "
           "so its clock cannot pace the loop; use pacing: software with it, or put the inputs on "
           "a board with a scan timer";
  }
  if (convert_ns > 0 && cmd_.convert_src != TRIG_TIMER) {
    return where + ": pacing: daq: backend.comedi.convert_interval_ns " +
           std::to_string(convert_ns) +
           ": this board converts a scan's channels at once (no conversion timer)";
  }
  if (convert_ns > 0 && rc == 0 && cmd_.convert_arg != asked.convert_arg) {
    return where + ": pacing: daq: backend.comedi.convert_interval_ns " +
           std::to_string(convert_ns) + ": the board converts " + std::to_string(cmd_.convert_arg) +
           " ns apart instead (its timer's step, or " + std::to_string(chanlist_.size()) +
           " conversions must fit the period); set that";
  }
  comedi_cmd wanted = asked;
  wanted.convert_arg = cmd_.convert_arg;  // the board's conversion time is its own to choose
  if (rc != 0) {
    return where + ": pacing: daq: comedi_command_test refuses the hardware-timed scan (" +
           test_step(rc) + "); the board changed " + changes(wanted, cmd_);
  }
  if (cmd_.scan_begin_arg != asked.scan_begin_arg || cmd_.scan_end_arg != asked.scan_end_arg ||
      cmd_.stop_src != TRIG_NONE || cmd_.start_src != TRIG_NOW) {
    return where + ": pacing: daq: the board would not scan at the loop period; it changed " +
           changes(wanted, cmd_);
  }
  cmd_.chanlist = chanlist_.data();
  return std::nullopt;
}

std::optional<std::string> ComediScan::start() {
  fd_ = comedi_fileno(dev_);
  if (fd_ < 0) return path_ + ": comedi_fileno: " + comedi_strerror(comedi_errno());
  // Non-blocking reads: the wait blocks in ppoll, with the watchdog's deadline.
  const int fl = fcntl(fd_, F_GETFL);
  if (fl < 0 || fcntl(fd_, F_SETFL, fl | O_NONBLOCK) < 0) {
    return path_ + ": fcntl(O_NONBLOCK): " + std::strerror(errno);
  }
  // read() takes the buffer of the file's read subdevice (comedi_fops.c: comedi_read), which
  // need not be the one scanned: set it, and check it took, as demo/cmd.c does.
  if (comedi_set_read_subdevice(dev_, cmd_.subdev) < 0 ||
      comedi_get_read_subdevice(dev_) != static_cast<int>(cmd_.subdev)) {
    return path_ + ": comedi_set_read_subdevice " + std::to_string(cmd_.subdev) + ": " +
           comedi_strerror(comedi_errno());
  }
  comedi_cmd c = cmd_;
  if (comedi_command(dev_, &c) < 0) {
    return path_ + ": comedi_command (pacing: daq): " + comedi_strerror(comedi_errno());
  }
  running_ = true;
  staged_ = 0;
  failure_ = Failure::None;
  last_scan_ns_ = monotonic_ns();
  return std::nullopt;
}

void ComediScan::cancel() noexcept {
  if (running_ && dev_ != nullptr) comedi_cancel(dev_, cmd_.subdev);
  running_ = false;
}

bool ComediScan::fail(Failure f, int err) noexcept {
  if (failure_ == Failure::None) {
    failure_ = f;
    errno_ = err;
  }
  return false;
}

std::uint64_t ComediScan::take_scans() noexcept {
  const std::size_t n = staged_ / scan_bytes_;
  if (n == 0) return 0;
  const unsigned char* newest = staging_.data() + (n - 1) * scan_bytes_;
  for (std::size_t i = 0; i < scan_.size(); ++i) {
    if (sample_bytes_ == sizeof(lsampl_t)) {
      lsampl_t v = 0;
      std::memcpy(&v, newest + i * sizeof(lsampl_t), sizeof v);
      scan_[i] = v;
    } else {
      sampl_t v = 0;
      std::memcpy(&v, newest + i * sizeof(sampl_t), sizeof v);
      scan_[i] = v;
    }
  }
  const std::size_t rest = staged_ - n * scan_bytes_;
  std::memmove(staging_.data(), staging_.data() + n * scan_bytes_, rest);
  staged_ = rest;
  return n;
}

ComediScan::Wait ComediScan::wait() noexcept {
  Wait w;
  if (!running_) {
    w.ok = fail(Failure::Ended, 0);
    return w;
  }
  const std::int64_t deadline = last_scan_ns_ + 2 * period_ns_;  // the board's watchdog
  // Early (the usual case: the tick ended before the next scan is due): block at once.
  // Late: the scan is probably there already; read before blocking.
  bool poll_first = monotonic_ns() < last_scan_ns_ + period_ns_;
  std::uint64_t scans = 0;
  for (;;) {
    if (poll_first) {
      // Past the deadline, one last look without waiting (a scan may have just arrived).
      const std::int64_t left = std::max<std::int64_t>(deadline - monotonic_ns(), 0);
      const timespec timeout{static_cast<time_t>(left / kNsPerS),
                             static_cast<long>(left % kNsPerS)};
      pollfd p{fd_, POLLIN, 0};
      ++w.calls;
      const int rc = ppoll(&p, 1, &timeout, nullptr);
      if (rc < 0 && errno != EINTR) {
        w.ok = fail(Failure::Io, errno);
        return w;
      }
      if (rc == 0) {
        w.ok = fail(Failure::Stalled, ETIMEDOUT);
        return w;
      }
      if (rc > 0) w.waited = w.waited || scans == 0;
    }
    poll_first = true;
    // Drain what is there (a late loop finds several scans; it keeps the newest).
    bool drained = false;
    while (!drained) {
      const std::size_t space = staging_.size() - staged_;
      ++w.calls;
      const ssize_t r = ::read(fd_, staging_.data() + staged_, space);
      if (r > 0) {
        staged_ += static_cast<std::size_t>(r);
        scans += take_scans();
        drained = static_cast<std::size_t>(r) < space;
      } else if (r == 0) {
        w.ok = fail(Failure::Ended, 0);
        return w;
      } else if (errno == EAGAIN || errno == EWOULDBLOCK) {
        drained = true;
      } else if (errno != EINTR) {
        w.ok = fail(errno == EPIPE ? Failure::Overrun : Failure::Io, errno);
        return w;
      }
    }
    if (scans > 0) break;
  }
  w.skipped = scans - 1;
  // The watchdog counts from now, when the board was last seen scanning: a backlog's own end
  // is unknown (counting periods from the last wake drifts from the board's start and jitter,
  // and after a long stall of the loop would trip a watchdog on a board that is fine).
  last_scan_ns_ = monotonic_ns();
  return w;
}

std::string ComediScan::describe() const {
  const std::string what = path_ + " (pacing: daq, subdevice " + std::to_string(cmd_.subdev) +
                           ", " + std::to_string(chanlist_.size()) + " channels every " +
                           std::to_string(period_ns_) + " ns): ";
  switch (failure_) {
    case Failure::None:
      return {};
    case Failure::Stalled:
      return what + "no scan within 2 periods (the board's scan clock stopped): watchdog";
    case Failure::Overrun:
      return what + "buffer overflow, scans lost (read: " + std::strerror(errno_) + ")";
    case Failure::Ended:
      return what + "the acquisition ended (read returned end of data)";
    case Failure::Io:
      return what + "read: " + std::strerror(errno_);
  }
  return {};
}

}  // namespace shake::hal
