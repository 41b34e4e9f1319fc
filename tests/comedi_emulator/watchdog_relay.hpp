// The lab's external watchdog relay on the heartbeat line (backend.comedi.digital.heartbeat),
// as LinuxCNC's charge pump feeds one: energised while the line changes level at least every
// relay_drop_ms of wall time, dropped otherwise, and dropped at power-up until the line first
// changes. It keeps physical time: a hung servo loop stops the emulated rig's clock, not the
// relay's. Dropped, it opens the servo amplifiers' enable (no valve current whatever the
// output pins say) and the pump contactor, which holds itself open until the pump-enable line
// goes off and on again (a relay coming back does not restart the pump on its own).
#pragma once

#include <chrono>
#include <cstdint>

#include "emu_board.hpp"

namespace shake::emu {

class WatchdogRelay {
 public:
  /// No relay (sub null): the amplifiers are always enabled, as on a rig without one.
  void configure(const EmuSubdevice* sub, int channel, double drop_ms) {
    sub_ = sub;
    channel_ = channel;
    drop_ = std::chrono::duration<double, std::milli>(drop_ms);
    last_level_ = -1;
    have_change_ = false;
  }
  /// After outputs were written (the emulator's mutex held).
  void observe() {
    if (sub_ == nullptr) return;
    const int level = static_cast<int>((sub_->bits >> channel_) & 1u);
    if (last_level_ >= 0 && level != last_level_) {
      last_change_ = Clock::now();
      have_change_ = true;
    }
    last_level_ = level;
  }
  [[nodiscard]] bool configured() const { return sub_ != nullptr; }
  [[nodiscard]] bool energised() const {
    if (sub_ == nullptr) return true;
    return have_change_ && Clock::now() - last_change_ <= drop_;
  }

 private:
  using Clock = std::chrono::steady_clock;
  const EmuSubdevice* sub_ = nullptr;
  int channel_ = 0;
  std::chrono::duration<double, std::milli> drop_{0};
  int last_level_ = -1;
  bool have_change_ = false;
  Clock::time_point last_change_{};
};

}  // namespace shake::emu
