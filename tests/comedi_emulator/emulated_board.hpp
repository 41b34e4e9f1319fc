// Test helpers: the emulator's controls (emu_control.h) found in the process, and the shipped
// emulated rig loaded.
#pragma once

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "comedi_emulator/emu_control.h"
#include "comedi_emulator/emulated_rig_text.hpp"
#include "config/load.hpp"

namespace shake::test {

template <class F>
F emu_fn(const char* name) {
  void* f = dlsym(RTLD_DEFAULT, name);
  if (f == nullptr) {
    throw std::runtime_error(std::string("the comedi emulator is not loaded (") + name +
                             "): run through ctest, which sets LD_PRELOAD");
  }
  return reinterpret_cast<F>(f);
}

struct Emu {
  shake_emu_reset_fn reset = emu_fn<shake_emu_reset_fn>("shake_emu_reset");
  shake_emu_fault_fn fault = emu_fn<shake_emu_fault_fn>("shake_emu_fault");
  shake_emu_set_volts_fn set_volts = emu_fn<shake_emu_set_volts_fn>("shake_emu_set_volts");
  shake_emu_volts_fn volts = emu_fn<shake_emu_volts_fn>("shake_emu_volts");
  shake_emu_set_line_fn set_line = emu_fn<shake_emu_set_line_fn>("shake_emu_set_line");
  shake_emu_line_fn line = emu_fn<shake_emu_line_fn>("shake_emu_line");
  shake_emu_count_fn count = emu_fn<shake_emu_count_fn>("shake_emu_count");
  shake_emu_tick_fn tick = emu_fn<shake_emu_tick_fn>("shake_emu_tick");
  shake_emu_command_fn command = emu_fn<shake_emu_command_fn>("shake_emu_command");
  shake_emu_relay_fn relay = emu_fn<shake_emu_relay_fn>("shake_emu_relay");
  shake_emu_save_calibration_fn save_calibration =
      emu_fn<shake_emu_save_calibration_fn>("shake_emu_save_calibration");

  /// Fresh boards; `plant`: the simulated rig behind them (else the test drives the pins).
  void restart(bool plant, const char* faults = "") {
    setenv("SHAKE_EMU_RIG",
           (std::string(SHAKE_SOURCE_DIR) + "/config/comedi-emulated.yaml").c_str(), 1);
    setenv("SHAKE_EMU_PLANT", plant ? "1" : "0", 1);
    reset(faults);
  }
};

inline config::RigConfig emulated_rig() {
  return config::load_rig_config_or_throw(emulated_rig_path());
}

}  // namespace shake::test
