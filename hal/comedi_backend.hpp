// ComediBackend: the HAL over Comedi DAQ boards (comedilib C API).
//
// configure() opens every device of backend.comedi once (comedi_open) and binds each channel:
// its maxdata (comedi_get_maxdata) and range table entry (comedi_get_range). After that the RT
// path does nothing but comedi_data_read / comedi_data_write on the bound channels and the
// arithmetic below; no lookups, no allocation.
//   inputs:   value = comedi_to_phys(raw) [V] * scale + offset        (scale: unit per volt)
//   outputs:  volts = scale * (command + offset), raw = comedi_from_phys(volts)
//             (scale: volts per unit; offset: a null-bias correction in command units)
// Inputs are read single-ended (AREF_GROUND). A raw value at either end of the range reads
// NaN (comedilib's default out-of-range behaviour), so a saturated transducer cannot pass
// for a valid reading. The supply transducer (supply_pressure_input, required) gives
// supply_pressure_pa; the supply set-point goes to supply_pressure_output when the map has one.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "hal/backend.hpp"

struct comedi_t_struct;
typedef struct comedi_t_struct comedi_t;  // NOLINT: comedilib's own spelling

namespace shake::hal {

class ComediBackend final : public Backend {
 public:
  ComediBackend() = default;
  ~ComediBackend() override;

  struct Bound {
    comedi_t* device = nullptr;
    unsigned subdevice = 0, channel = 0, range = 0;
    const void* range_info = nullptr;  ///< comedi_range*
    unsigned maxdata = 0;
    double scale = 1.0, offset = 0.0;
  };

 protected:
  std::optional<std::string> do_configure(const config::RigConfig& rig,
                                          std::vector<std::string>& names) override;
  void do_release() override;
  void do_hold_null() noexcept override;
  IoStatus do_read(SensorFrame& frame) override;
  IoStatus do_write(const std::array<double, kMaxActuators>& valve, int count) override;

 private:
  std::optional<std::string> bind(const config::RigConfig& rig, const std::string& key,
                                  const std::vector<config::ComediChannel>& map,
                                  const std::vector<std::string>& names, std::vector<Bound>& out);
  std::optional<std::string> bind_one(const std::string& where, const config::ComediChannel& c,
                                      Bound& b);

  std::map<std::string, comedi_t*> devices_;
  std::vector<Bound> valves_, displacement_, pressure_, acceleration_;
  Bound supply_;        // set-point output (if has_supply_output_)
  Bound supply_input_;  // supply transducer
  bool has_supply_output_ = false;
  double period_s_ = 1e-3;
  std::uint64_t reads_ = 0;
};

}  // namespace shake::hal
