// The signal files of a campaign folder: one HDF5 file per run (control/io/signal_file.hpp),
// written atomically after the run and sealed: the daemon reads back only what it wrote.
//
//   reference.h5           /reference  the conditioned reference (g, exact)
//   noise.h5               /response   the background-noise run (g, exact: --resume takes
//                                      the noise floor from it)
//   identify.h5            /drive (m), /response (g)   the excitation run (identified FRF)
//   iter_<k>.h5            /drive (m, exact: `play` plays the last one again), /response (g)
//   learn_<k>.h5           /drive (m), /response (g)   an adaptive learning run
//   <run>_<outcome>.h5     /response   a run that was stopped, aborted or faulted, up to its end
//
// Every run file of a campaign also keeps the actuators' signals of its run (config
// `recording`: actuator_displacement, actuator_command, load_pressure, valve_command,
// supply_pressure) and the campaign's provenance as root attributes (provenance.hpp).
//
// Measured responses, the random excitation and the learning drives are 32-bit floats (a
// 16-bit DAC or ADC resolves 256 times less); `shakectl results export`
// writes the CSVs of earlier versions (iter_<k>_drive.csv, ...) from these files.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "control/io/file_seal.hpp"
#include "control/io/signal_file.hpp"
#include "control/reference/reference.hpp"
#include "daemon/station/play_run.hpp"

namespace shake::daemon {

/// `<run>.h5`: the file name of a run (`iter_3`, `noise`, `identify`, `iter_3_fault`).
std::string run_file_name(const std::string& run);

/// How a signal is stored: Exact (64-bit floats) or Float32.
enum class Samples { Exact, Float32 };

/// What a run file keeps besides its channels: the campaign's provenance on its root
/// (provenance.hpp), and what every actuator did (the config's `recording`).
struct RunFileExtras {
  control::FileAttributes attributes;
  std::vector<std::string> actuator_names;  ///< the record's columns
  const ActuatorRecord* actuators = nullptr;
  std::int64_t samples = -1;  ///< samples of the run recorded (-1: all of them)
};

/// A run's file: its drive (may be empty: a noise run plays none) and its response; and, with
/// an actuator record, the datasets actuator_displacement and actuator_command (m),
/// load_pressure (Pa), valve_command (1: rated flow) and supply_pressure (Pa), every
/// `every`-th sample (their fs_hz says it), 32-bit floats.
void write_run_file(const std::string& path, const std::string& run,
                    const std::vector<std::string>& channels, double fs_hz,
                    const Eigen::MatrixXd& drive, Samples drive_samples,
                    const Eigen::Ref<const Eigen::MatrixXd>& response_g,
                    Samples response_samples = Samples::Float32, const RunFileExtras& extras = {});

void write_reference_file(const std::string& path, const control::Reference& reference);

/// The seal (control/io/file_seal.hpp) that the files below are written with and must carry
/// to be read back: a key of this process until the daemon sets its data folder's at start.
void use_file_seal(const control::FileSeal& seal);
control::FileSeal file_seal();

/// The reference of reference.h5. Throws config::InputError naming the file.
control::Reference read_reference_file(const std::string& path);

/// Dataset `name` ("drive", "response") of a run file, samples x channels, which must be the
/// campaign's `channels` at `fs_hz`. Throws config::InputError naming the file, the dataset
/// and what differs.
Eigen::MatrixXd read_run_signal(const std::string& path, const std::string& name,
                                const std::vector<std::string>& channels, double fs_hz);

}  // namespace shake::daemon
