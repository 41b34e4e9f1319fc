// The simulated rig behind the emulated boards: valve pins drive plant_sim, its sensors drive
// the input pins, through the rig file's own channel map (scales, polarities, null voltages).
#pragma once

#include <memory>
#include <vector>

#include "config/rig_config.hpp"
#include "emulator.hpp"
#include "plant_sim/plant.hpp"

namespace shake::emu {

class RigLink {
 public:
  RigLink(const config::RigConfig& rig, Emulator& emu);
  void outputs_written() { dirty_ = true; }
  /// Steps the plant once if outputs were written since the last step, then sets the pins.
  void before_inputs_read();
  /// A hardware-timed scan: the board's clock ticks the plant whether or not outputs changed.
  void before_scan();
  void set_estop_at(long tick) { estop_at_ = tick; }
  /// The injected e-stop released (the button pulled out, the wire reconnected) at `tick`.
  void set_estop_release_at(long tick) { estop_release_at_ = tick; }
  [[nodiscard]] plant::Plant& plant() { return *plant_; }

 private:
  struct Pin {
    EmuSubdevice* sub = nullptr;
    int channel = 0;
    config::ComediChannel map;
  };
  struct Line {
    EmuSubdevice* sub = nullptr;
    int channel = 0;
    bool active_low = false;
  };
  Pin pin(const config::ComediChannel& c);
  Line line(const std::optional<config::ComediDigital>& d);
  [[nodiscard]] static bool asserted(const Line& l);
  static void set(const Line& l, bool on);
  void publish();
  void step();

  config::RigConfig rig_;
  Emulator& emu_;
  std::unique_ptr<plant::Plant> plant_;
  std::vector<Pin> valves_, displacement_, pressure_, acceleration_;
  Pin supply_in_, supply_out_;
  Line pump_, hp_, estop_, pressure_ok_;
  std::vector<double> command_, disp_, pres_, acc_;
  bool dirty_ = false;
  long estop_at_ = -1;
  long estop_release_at_ = -1;
  bool published_ = false;
  bool pressed_ = false;  ///< the injected e-stop, as of the last step
  /// The pump contactor after the watchdog relay dropped (closed again by enable off, then on).
  bool pump_contactor_open_ = true;
};

}  // namespace shake::emu
