// Time signals of a campaign run in one HDF5 file (libhdf5), which MATLAB (h5read, h5info) and
// Python (h5py) read as they are.
//
// Layout (schema shaketable.run.v1): root attributes `schema`, `run` (e.g. "iter_3"),
// `fs_hz`, `channels` (strings); one 2-D dataset per signal (`drive`, `response`,
// `reference`), samples x channels in C order (h5py: (samples, channels); MATLAB's h5read
// gives the transpose, channels x samples), chunked, byte-shuffled and deflated, with the
// attributes `unit` ("m", "g"), `fs_hz`, `channels` and `t0_s` = 0, so that each dataset
// describes itself. Measured responses are stored as 32-bit floats (24 bits of mantissa,
// 256 times a 16-bit ADC's resolution); commands that may be played again as 64-bit floats,
// exactly. Object times are not recorded: the same run gives the same bytes. Datasets of other
// columns (an actuator's signals) carry their own `channels` attribute; the root may carry
// text attributes of the record's provenance (daemon/jobs/run_files.hpp).
//
// The file is built in memory and written atomically (control/io/atomic_write.hpp): a crash
// leaves the old file or the new one. Not for the servo thread (allocates, takes a lock: the
// Debian build of libhdf5 is not thread-safe, so every call here is serialised).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <string>
#include <utility>
#include <vector>

namespace shake::control {

class FileSeal;

enum class SampleFormat { Float64, Float32 };

/// Samples x columns of 32-bit floats in C order, as HDF5 stores them.
using FloatRows = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// One dataset to write: samples x channels of the file.
struct SignalDataset {
  std::string name;  ///< "drive", "response", "reference"
  std::string unit;  ///< "m", "g"
  SampleFormat format = SampleFormat::Float64;
  Eigen::Ref<const Eigen::MatrixXd> samples;
  std::vector<std::string> columns = {};  ///< its own column names (empty: the file's channels)
  double fs_hz = 0.0;                     ///< its own sample rate (0: the file's)
  /// Instead of `samples` (then empty): the first `float_rows` (-1: all) of 32-bit samples
  /// in the file's own order, written as they are (no copy).
  const FloatRows* floats = nullptr;
  Eigen::Index float_rows = -1;
  /// Shuffled and deflated (level 1). Off for sensor noise in floats, which deflate packs by a
  /// quarter at 70 times the time of a plain write (120 s of 16 actuators' four signals:
  /// 22.9 MB in 0.71 s against 30.7 MB in 0.01 s).
  bool compress = true;
  [[nodiscard]] Eigen::Index cols() const { return floats ? floats->cols() : samples.cols(); }
  [[nodiscard]] Eigen::Index rows() const {
    if (floats == nullptr) return samples.rows();
    return float_rows < 0 ? floats->rows() : std::min(float_rows, floats->rows());
  }
};

/// Text attributes of a file's root (name, value): where the record came from.
using FileAttributes = std::vector<std::pair<std::string, std::string>>;

/// A dataset read back.
struct Signals {
  std::vector<std::string> channels;
  double fs_hz = 0.0;
  std::string unit;
  SampleFormat format = SampleFormat::Float64;  ///< as stored
  Eigen::MatrixXd samples;                      ///< samples x channels
};

/// Largest signal file read (a 1000 s, 16-channel run at 20 kHz in doubles is 2.6 GB; the
/// campaign runs here are below 10 MB).
inline constexpr std::size_t kMaxSignalFileBytes = std::size_t{1} << 30;

/// Writes `datasets` (each with `channels.size()` columns, or its own `columns`) into the run
/// file `path` atomically, sealed with `seal` when given (in a 512-byte user block), with
/// `attributes` on the root besides the layout's. Throws
/// std::invalid_argument for a dataset of the wrong width, std::system_error or std::runtime_error
/// naming the path when it cannot be written.
void write_signal_file(const std::string& path, const std::string& run,
                       const std::vector<std::string>& channels, double fs_hz,
                       const std::vector<SignalDataset>& datasets, const FileSeal* seal = nullptr,
                       const FileAttributes& attributes = {});

/// The root's text attributes of a run file (those write_signal_file was given, and `schema`
/// and `run`), by name.
FileAttributes signal_file_attributes(const std::string& path);

/// Reads dataset `name` of a run file. Throws config::InputError naming the file and the
/// dataset for a missing, truncated or foreign file, a missing dataset, inconsistent
/// attributes (channels, fs_hz, unit) or a value that is not finite, and a file
/// whose seal does not hold when `seal` is given (control/io/file_seal.hpp: the daemon reads
/// back only what it sealed; shakectl reads any file as its user).
Signals read_signal_file(const std::string& path, const std::string& name,
                         const FileSeal* seal = nullptr);

/// The names of the datasets of a run file, in the order they were written (same errors).
std::vector<std::string> signal_file_datasets(const std::string& path);

}  // namespace shake::control
