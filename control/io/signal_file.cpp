#include "control/io/signal_file.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <utility>

#include "config/diagnostic.hpp"
#include "control/io/atomic_write.hpp"
#include "control/io/file_seal.hpp"
#include "control/io/hdf5_file.hpp"
#include "control/io/text_file.hpp"

namespace shake::control {

namespace {

constexpr const char* kSchema = "shaketable.run.v1";
constexpr hsize_t kChunkSamples = 8192;
constexpr unsigned kDeflateLevel =
    1;  // level 4 packs 1.4 % smaller; a run file is rewritten each run
// At most as many cells as a reference CSV may hold (record_bounds.hpp's 2^25).
constexpr hsize_t kMaxCells = hsize_t{1} << 25;
constexpr hsize_t kMaxChannels = 1024;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Handle = Hdf5Handle;

// ---- writing ---------------------------------------------------------------------------------

void write_dataset(hid_t file, const SignalDataset& d,
                   const std::vector<std::string>& file_channels, double fs_hz,
                   const std::string& path) {
  const std::vector<std::string>& channels = d.columns.empty() ? file_channels : d.columns;
  const hsize_t dims[2] = {static_cast<hsize_t>(d.rows()), static_cast<hsize_t>(d.cols())};
  const Handle space(H5Screate_simple(2, dims, nullptr), H5Sclose);
  const Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_obj_track_times(dcpl.get(), false);
  if (dims[0] > 0 && dims[1] > 0) {
    const hsize_t chunk[2] = {std::min(dims[0], kChunkSamples), dims[1]};
    hdf5_check(H5Pset_chunk(dcpl.get(), 2, chunk), path, "set the chunk size");
    if (d.compress) {
      hdf5_check(H5Pset_shuffle(dcpl.get()), path, "set the shuffle filter");
      hdf5_check(H5Pset_deflate(dcpl.get(), kDeflateLevel), path, "set the deflate filter");
    }
  }
  const hid_t file_type =
      d.format == SampleFormat::Float32 || d.floats ? H5T_IEEE_F32LE : H5T_IEEE_F64LE;
  const Handle set(H5Dcreate2(file, d.name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(),
                              H5P_DEFAULT),
                   H5Dclose);
  if (!set.ok()) throw std::runtime_error(path + ": libhdf5 could not create " + d.name);
  // HDF5's C order: a sample's channels side by side.
  if (d.floats != nullptr) {  // its first rows, contiguous in C order
    if (dims[0] > 0 && dims[1] > 0) {
      hdf5_check(
          H5Dwrite(set.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, d.floats->data()),
          path, "write " + d.name);
    }
  } else {
    const RowMajor rows = d.samples;
    if (rows.size() > 0) {
      hdf5_check(H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data()),
                 path, "write " + d.name);
    }
  }
  write_string_attribute(set.get(), "unit", d.unit, path);
  write_double_attribute(set.get(), "fs_hz", d.fs_hz > 0.0 ? d.fs_hz : fs_hz, path);
  write_double_attribute(set.get(), "t0_s", 0.0, path);
  write_strings_attribute(set.get(), "channels", channels, path);
}

/// The bytes of an HDF5 file made in memory (the core driver, no backing store), after
/// `reserve` bytes left for the caller (the seal's block).
std::string file_image(const std::string& path, const std::string& run,
                       const std::vector<std::string>& channels, double fs_hz,
                       const std::vector<SignalDataset>& datasets, bool sealed,
                       const FileAttributes& attributes, std::size_t reserve) {
  // The in-memory file grows by one increment: the raw size of the samples (deflate makes
  // them smaller) spares the daemon's never-trimmed heap a realloc chain of 1 MB steps.
  std::size_t raw = std::size_t{1} << 16;
  for (const auto& d : datasets) {
    raw += static_cast<std::size_t>(d.rows() * d.cols()) *
           (d.format == SampleFormat::Float32 || d.floats ? 4 : 8);
  }
  Hdf5Image file(path, std::max<std::size_t>(raw, std::size_t{1} << 20), sealed);
  write_string_attribute(file.get(), "schema", kSchema, path);
  write_string_attribute(file.get(), "run", run, path);
  write_double_attribute(file.get(), "fs_hz", fs_hz, path);
  write_strings_attribute(file.get(), "channels", channels, path);
  for (const auto& [name, value] : attributes) {
    write_string_attribute(file.get(), name.c_str(), value, path);
  }
  for (const auto& d : datasets) write_dataset(file.get(), d, channels, fs_hz, path);
  return file.bytes(reserve);
}

// ---- reading ---------------------------------------------------------------------------------

[[noreturn]] void fail(const std::string& path, const std::string& key,
                       const std::string& message) {
  throw config::InputError(config::Diagnostic{path, 0, 0, key, message});
}

/// A run file opened from its bytes (read with the bound of kMaxSignalFileBytes).
class OpenFile : public Hdf5Reader {
 public:
  explicit OpenFile(const std::string& path, const FileSeal* seal = nullptr)
      : Hdf5Reader(path, kMaxSignalFileBytes, seal, kSchema) {}
  [[nodiscard]] std::vector<std::string> strings_attribute(hid_t object, const char* name,
                                                           const std::string& where) const {
    return Hdf5Reader::strings_attribute(object, name, where, kMaxChannels);
  }
};

}  // namespace

void write_signal_file(const std::string& path, const std::string& run,
                       const std::vector<std::string>& channels, double fs_hz,
                       const std::vector<SignalDataset>& datasets, const FileSeal* seal,
                       const FileAttributes& attributes) {
  for (const auto& d : datasets) {
    const std::size_t columns = d.columns.empty() ? channels.size() : d.columns.size();
    if (d.cols() != static_cast<Eigen::Index>(columns)) {
      throw std::invalid_argument(path + ": dataset " + d.name + " has " +
                                  std::to_string(d.cols()) + " columns for " +
                                  std::to_string(columns) + " names");
    }
  }
  for (const auto& [name, value] : attributes) {
    if (name.empty() || name == "schema" || name == "run" || name == "fs_hz" ||
        name == "channels") {
      throw std::invalid_argument(path + ": attribute '" + name + "' is the layout's own");
    }
  }
  std::string bytes;
  {
    const std::lock_guard lock(hdf5_mutex());
    bytes = file_image(path, run, channels, fs_hz, datasets, seal != nullptr, attributes,
                       seal != nullptr ? kSealBytes : 0);
  }
  if (seal != nullptr) seal->seal_in_place(bytes);
  write_file_atomically(path, bytes);
}

Signals read_signal_file(const std::string& path, const std::string& name, const FileSeal* seal) {
  remove_stale_temporaries(path);
  const std::lock_guard lock(hdf5_mutex());
  const OpenFile file(path, seal);
  if (H5Lexists(file.get(), name.c_str(), H5P_DEFAULT) <= 0) {
    fail(path, name, "no such dataset in this run file");
  }
  const Handle set(H5Dopen2(file.get(), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.ok()) fail(path, name, "not a dataset");
  const Handle space(H5Dget_space(set.get()), H5Sclose);
  const Handle type(H5Dget_type(set.get()), H5Tclose);
  hsize_t dims[2] = {0, 0};
  if (H5Sget_simple_extent_ndims(space.get()) != 2 || H5Tget_class(type.get()) != H5T_FLOAT) {
    fail(path, name, "not a 2-D dataset of floating-point samples");
  }
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  Signals out;
  out.channels = file.strings_attribute(set.get(), "channels", name);
  out.fs_hz = file.double_attribute(set.get(), "fs_hz", name);
  out.unit = file.string_attribute(set.get(), "unit", name);
  out.format = H5Tget_size(type.get()) <= 4 ? SampleFormat::Float32 : SampleFormat::Float64;
  if (dims[1] != out.channels.size()) {
    fail(path, name,
         std::to_string(dims[1]) + " columns for " + std::to_string(out.channels.size()) +
             " channel names");
  }
  if (dims[0] > kMaxCells / std::max<hsize_t>(1, dims[1])) {
    fail(path, name, std::to_string(dims[0]) + " samples: more than a campaign run holds");
  }
  if (!(out.fs_hz >= 1.0 && out.fs_hz <= 1e6)) {
    fail(path, name + ".fs_hz", std::to_string(out.fs_hz) + " Hz is no sample rate");
  }
  RowMajor rows(static_cast<Eigen::Index>(dims[0]), static_cast<Eigen::Index>(dims[1]));
  if (rows.size() > 0 &&
      H5Dread(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data()) < 0) {
    fail(path, name, "cannot be read (corrupt data)");
  }
  if (!rows.allFinite()) fail(path, name, "holds a value that is not finite");
  out.samples = rows;
  return out;
}

FileAttributes signal_file_attributes(const std::string& path) {
  const std::lock_guard lock(hdf5_mutex());
  const OpenFile file(path);
  FileAttributes out;
  H5O_info_t info{};
  if (H5Oget_info2(file.get(), &info, H5O_INFO_NUM_ATTRS) < 0) {
    fail(path, "", "cannot list its attributes");
  }
  for (hsize_t i = 0; i < info.num_attrs; ++i) {
    char name[256] = {};
    if (H5Aget_name_by_idx(file.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name,
                           H5P_DEFAULT) < 0) {
      fail(path, "", "cannot list its attributes");
    }
    const Handle attr(H5Aopen(file.get(), name, H5P_DEFAULT), H5Aclose);
    const Handle type(H5Aget_type(attr.get()), H5Tclose);
    if (H5Tget_class(type.get()) != H5T_STRING) continue;  // fs_hz
    const Handle space(H5Aget_space(attr.get()), H5Sclose);
    if (H5Sget_simple_extent_type(space.get()) != H5S_SCALAR) continue;  // channels
    out.emplace_back(name, file.string_attribute(file.get(), name, ""));
  }
  return out;
}

std::vector<std::string> signal_file_datasets(const std::string& path) {
  const std::lock_guard lock(hdf5_mutex());
  const OpenFile file(path);
  H5G_info_t info{};
  if (H5Gget_info(file.get(), &info) < 0) fail(path, "", "cannot list its datasets");
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    char name[256] = {};
    if (H5Lget_name_by_idx(file.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name,
                           H5P_DEFAULT) < 0) {
      fail(path, "", "cannot list its datasets");
    }
    names.emplace_back(name);
  }
  return names;
}

}  // namespace shake::control
