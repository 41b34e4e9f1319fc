#include "daemon/jobs/run_files.hpp"

#include <cmath>
#include <mutex>
#include <stdexcept>

#include "config/diagnostic.hpp"
#include "control/io/signal_file.hpp"

namespace shake::daemon {

using control::SampleFormat;

namespace {

std::mutex& seal_mutex() {
  static std::mutex m;
  return m;
}
control::FileSeal& current_seal() {
  static control::FileSeal seal = control::FileSeal::random();
  return seal;
}

}  // namespace

void use_file_seal(const control::FileSeal& seal) {
  const std::lock_guard lock(seal_mutex());
  current_seal() = seal;
}

control::FileSeal file_seal() {
  const std::lock_guard lock(seal_mutex());
  return current_seal();
}

std::string run_file_name(const std::string& run) {
  return run + ".h5";
}

void write_run_file(const std::string& path, const std::string& run,
                    const std::vector<std::string>& channels, double fs_hz,
                    const Eigen::MatrixXd& drive, Samples drive_samples,
                    const Eigen::Ref<const Eigen::MatrixXd>& response_g, Samples response_samples,
                    const RunFileExtras& extras) {
  const auto format = [](Samples s) {
    return s == Samples::Exact ? SampleFormat::Float64 : SampleFormat::Float32;
  };
  std::vector<control::SignalDataset> sets;
  if (drive.size() > 0) sets.push_back({"drive", "m", format(drive_samples), drive});
  sets.push_back({"response", "g", format(response_samples), response_g});
  // The actuators' record as it is, 32-bit floats (a run cut short: the rows it filled).
  const ActuatorRecord* rec = extras.actuators;
  if (rec != nullptr && rec->rows() > 0) {
    if (static_cast<std::size_t>(rec->displacement_m.cols()) != extras.actuator_names.size()) {
      throw std::invalid_argument(path + ": the actuator record has " +
                                  std::to_string(rec->displacement_m.cols()) + " columns for " +
                                  std::to_string(extras.actuator_names.size()) + " actuators");
    }
    const Eigen::Index rows = extras.samples < 0 ? rec->rows() : rec->rows_for(extras.samples);
    static const Eigen::MatrixXd kNone;
    const auto& names = extras.actuator_names;
    const double rate = fs_hz / rec->every;
    const auto set = [&](const char* name, const char* unit, const ActuatorRecord::Rows& m,
                         std::vector<std::string> columns) {
      // Not deflated: sensor noise packs by a quarter at 70 times the time (signal_file.hpp).
      sets.push_back(
          {name, unit, SampleFormat::Float32, kNone, std::move(columns), rate, &m, rows, false});
    };
    set("actuator_displacement", "m", rec->displacement_m, names);
    set("actuator_command", "m", rec->command_m, names);
    set("load_pressure", "Pa", rec->load_pressure_pa, names);
    set("valve_command", "1", rec->valve, names);
    set("supply_pressure", "Pa", rec->supply_pressure_pa, {"supply"});
  }
  const control::FileSeal seal = file_seal();
  control::write_signal_file(path, run, channels, fs_hz, sets, &seal, extras.attributes);
}

void write_reference_file(const std::string& path, const control::Reference& reference) {
  const control::FileSeal seal = file_seal();
  control::write_signal_file(path, "reference", reference.channels, reference.fs_hz,
                             {{"reference", "g", SampleFormat::Float64, reference.g}}, &seal);
}

control::Reference read_reference_file(const std::string& path) {
  const control::FileSeal seal = file_seal();
  control::Signals s = control::read_signal_file(path, "reference", &seal);
  if (s.unit != "g") {
    throw config::InputError(
        config::Diagnostic{path, 0, 0, "reference.unit", "'" + s.unit + "', expected 'g'"});
  }
  control::Reference ref;
  ref.channels = std::move(s.channels);
  ref.fs_hz = s.fs_hz;
  ref.g = std::move(s.samples);
  return ref;
}

Eigen::MatrixXd read_run_signal(const std::string& path, const std::string& name,
                                const std::vector<std::string>& channels, double fs_hz) {
  const control::FileSeal seal = file_seal();
  const control::Signals s = control::read_signal_file(path, name, &seal);
  const auto fail = [&](const std::string& key, const std::string& message) {
    throw config::InputError(config::Diagnostic{path, 0, 0, name + key, message});
  };
  if (std::abs(s.fs_hz - fs_hz) > 1e-6 * fs_hz) {
    fail(".fs_hz", "sampled at " + std::to_string(s.fs_hz) + " Hz, the campaign at " +
                       std::to_string(fs_hz) + " Hz");
  }
  if (s.channels != channels) {
    fail(".channels", "channels " + config::name_list(s.channels) + ", the campaign's " +
                          config::name_list(channels));
  }
  return s.samples;
}

}  // namespace shake::daemon
