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
// The in-memory driver refuses an image whose name exists on disk: a name that never can.
constexpr const char* kImageName = "/dev/null/shaketable-run-image";

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// libhdf5 as Debian builds it is not thread-safe; its error stack printing is turned off
/// once (every failure here becomes an exception that says what is wrong).
std::mutex& hdf5_mutex() {
  static std::mutex m;
  static const bool quiet = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)quiet;
  return m;
}

/// An HDF5 identifier closed with its own close function.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  [[nodiscard]] hid_t get() const { return id_; }
  [[nodiscard]] bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

hid_t new_vl_string_type() {
  const hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  return t;
}

Handle vl_string_type() {
  return Handle(new_vl_string_type(), H5Tclose);
}

// ---- writing ---------------------------------------------------------------------------------

void check(herr_t status, const std::string& path, const std::string& what) {
  if (status < 0) throw std::runtime_error(path + ": libhdf5 could not " + what);
}

void write_string_attribute(hid_t object, const char* name, const std::string& value,
                            const std::string& path) {
  const Handle type = vl_string_type();
  const Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const Handle attr(H5Acreate2(object, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                    H5Aclose);
  const char* text = value.c_str();
  check(attr.ok() ? H5Awrite(attr.get(), type.get(), &text) : -1, path,
        std::string("write attribute ") + name);
}

void write_strings_attribute(hid_t object, const char* name, const std::vector<std::string>& values,
                             const std::string& path) {
  const Handle type = vl_string_type();
  const hsize_t n = values.size();
  const Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  const Handle attr(H5Acreate2(object, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                    H5Aclose);
  std::vector<const char*> texts;
  for (const auto& v : values) texts.push_back(v.c_str());
  check(attr.ok() ? H5Awrite(attr.get(), type.get(), texts.data()) : -1, path,
        std::string("write attribute ") + name);
}

void write_double_attribute(hid_t object, const char* name, double value, const std::string& path) {
  const Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const Handle attr(H5Acreate2(object, name, H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                    H5Aclose);
  check(attr.ok() ? H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, &value) : -1, path,
        std::string("write attribute ") + name);
}

void write_dataset(hid_t file, const SignalDataset& d, const std::vector<std::string>& channels,
                   double fs_hz, const std::string& path) {
  const hsize_t dims[2] = {static_cast<hsize_t>(d.samples.rows()),
                           static_cast<hsize_t>(d.samples.cols())};
  const Handle space(H5Screate_simple(2, dims, nullptr), H5Sclose);
  const Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_obj_track_times(dcpl.get(), false);
  if (dims[0] > 0 && dims[1] > 0) {
    const hsize_t chunk[2] = {std::min(dims[0], kChunkSamples), dims[1]};
    check(H5Pset_chunk(dcpl.get(), 2, chunk), path, "set the chunk size");
    check(H5Pset_shuffle(dcpl.get()), path, "set the shuffle filter");
    check(H5Pset_deflate(dcpl.get(), kDeflateLevel), path, "set the deflate filter");
  }
  const hid_t file_type = d.format == SampleFormat::Float32 ? H5T_IEEE_F32LE : H5T_IEEE_F64LE;
  const Handle set(H5Dcreate2(file, d.name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(),
                              H5P_DEFAULT),
                   H5Dclose);
  if (!set.ok()) throw std::runtime_error(path + ": libhdf5 could not create " + d.name);
  const RowMajor rows = d.samples;  // HDF5's C order: a sample's channels side by side
  if (rows.size() > 0) {
    check(H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data()), path,
          "write " + d.name);
  }
  write_string_attribute(set.get(), "unit", d.unit, path);
  write_double_attribute(set.get(), "fs_hz", fs_hz, path);
  write_double_attribute(set.get(), "t0_s", 0.0, path);
  write_strings_attribute(set.get(), "channels", channels, path);
}

/// The bytes of an HDF5 file made in memory (the core driver, no backing store).
std::string file_image(const std::string& path, const std::string& run,
                       const std::vector<std::string>& channels, double fs_hz,
                       const std::vector<SignalDataset>& datasets, bool sealed) {
  const Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  check(H5Pset_fapl_core(fapl.get(), 1 << 20, false), path, "use the in-memory driver");
  const Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
  if (sealed) check(H5Pset_userblock(fcpl.get(), kSealBytes), path, "reserve the seal's block");
  const Handle file(H5Fcreate(kImageName, H5F_ACC_TRUNC, fcpl.get(), fapl.get()), H5Fclose);
  if (!file.ok()) throw std::runtime_error(path + ": libhdf5 could not create the file");
  write_string_attribute(file.get(), "schema", kSchema, path);
  write_string_attribute(file.get(), "run", run, path);
  write_double_attribute(file.get(), "fs_hz", fs_hz, path);
  write_strings_attribute(file.get(), "channels", channels, path);
  for (const auto& d : datasets) write_dataset(file.get(), d, channels, fs_hz, path);
  check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), path, "flush the file");
  const ssize_t size = H5Fget_file_image(file.get(), nullptr, 0);
  if (size <= 0) throw std::runtime_error(path + ": libhdf5 gave no file image");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (H5Fget_file_image(file.get(), bytes.data(), bytes.size()) != size) {
    throw std::runtime_error(path + ": libhdf5 gave a short file image");
  }
  return bytes;
}

// ---- reading ---------------------------------------------------------------------------------

[[noreturn]] void fail(const std::string& path, const std::string& key,
                       const std::string& message) {
  throw config::InputError(config::Diagnostic{path, 0, 0, key, message});
}

/// A run file opened from its bytes (read with the bound of kMaxSignalFileBytes).
class OpenFile {
 public:
  explicit OpenFile(const std::string& path, const FileSeal* seal = nullptr)
      : path_(path),
        bytes_(read_text_file(path, kMaxSignalFileBytes)),
        fapl_(H5Pcreate(H5P_FILE_ACCESS), H5Pclose),
        file_(open(seal), H5Fclose) {
    if (!file_.ok()) fail(path_, "", "not an HDF5 file (or a truncated one)");
    const std::string schema = string_attribute(file_.get(), "schema", "");
    if (schema != kSchema) {
      fail(path_, "schema", "'" + schema + "' is not " + kSchema);
    }
  }
  [[nodiscard]] hid_t get() const { return file_.get(); }
  [[nodiscard]] const std::string& path() const { return path_; }

  [[nodiscard]] std::string string_attribute(hid_t object, const char* name,
                                             const std::string& where) const {
    const std::string key = where.empty() ? name : where + "." + name;
    if (H5Aexists(object, name) <= 0) fail(path_, key, "missing attribute");
    const Handle attr(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
    const Handle space(H5Aget_space(attr.get()), H5Sclose);
    if (!is_vl_string(attr.get()) || H5Sget_simple_extent_type(space.get()) != H5S_SCALAR) {
      fail(path_, key, "not a string");
    }
    const Handle type = vl_string_type();
    char* text = nullptr;
    if (H5Aread(attr.get(), type.get(), &text) < 0 || text == nullptr) {
      fail(path_, key, "cannot be read");
    }
    std::string out(text);
    H5free_memory(text);
    return out;
  }

  [[nodiscard]] std::vector<std::string> strings_attribute(hid_t object, const char* name,
                                                           const std::string& where) const {
    const std::string key = where.empty() ? name : where + "." + name;
    if (H5Aexists(object, name) <= 0) fail(path_, key, "missing attribute");
    const Handle attr(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
    const Handle space(H5Aget_space(attr.get()), H5Sclose);
    hsize_t n = 0;
    if (!is_vl_string(attr.get()) || H5Sget_simple_extent_ndims(space.get()) != 1) {
      fail(path_, key, "not a list of strings");
    }
    H5Sget_simple_extent_dims(space.get(), &n, nullptr);
    if (n < 1 || n > kMaxChannels) fail(path_, key, std::to_string(n) + " names");
    const Handle type = vl_string_type();
    std::vector<char*> texts(n, nullptr);
    if (H5Aread(attr.get(), type.get(), texts.data()) < 0) fail(path_, key, "cannot be read");
    std::vector<std::string> out;
    for (char* t : texts) out.emplace_back(t != nullptr ? t : "");
    H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, texts.data());
    return out;
  }

  [[nodiscard]] double double_attribute(hid_t object, const char* name,
                                        const std::string& where) const {
    const std::string key = where.empty() ? name : where + "." + name;
    if (H5Aexists(object, name) <= 0) fail(path_, key, "missing attribute");
    const Handle attr(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
    const Handle space(H5Aget_space(attr.get()), H5Sclose);
    const Handle type(H5Aget_type(attr.get()), H5Tclose);
    double value = 0;
    if (H5Tget_class(type.get()) != H5T_FLOAT ||
        H5Sget_simple_extent_type(space.get()) != H5S_SCALAR ||
        H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &value) < 0 || !std::isfinite(value)) {
      fail(path_, key, "not a finite number");
    }
    return value;
  }

 private:
  hid_t open(const FileSeal* seal) {
    // The seal before libhdf5 reads a byte: it is not safe on a forged file.
    if (seal != nullptr) {
      if (const std::string why = seal->why_not_sealed(bytes_); !why.empty()) fail(path_, "", why);
    }
    H5Pset_fapl_core(fapl_.get(), 1 << 20, false);
    if (H5Pset_file_image(fapl_.get(), bytes_.data(), bytes_.size()) < 0) return -1;
    return H5Fopen(kImageName, H5F_ACC_RDONLY, fapl_.get());
  }
  static bool is_vl_string(hid_t attr) {
    const Handle type(H5Aget_type(attr), H5Tclose);
    return H5Tget_class(type.get()) == H5T_STRING && H5Tis_variable_str(type.get()) > 0;
  }

  std::string path_;
  std::string bytes_;
  Handle fapl_;
  Handle file_;
};

}  // namespace

void write_signal_file(const std::string& path, const std::string& run,
                       const std::vector<std::string>& channels, double fs_hz,
                       const std::vector<SignalDataset>& datasets, const FileSeal* seal) {
  for (const auto& d : datasets) {
    if (d.samples.cols() != static_cast<Eigen::Index>(channels.size())) {
      throw std::invalid_argument(path + ": dataset " + d.name + " has " +
                                  std::to_string(d.samples.cols()) + " columns for " +
                                  std::to_string(channels.size()) + " channels");
    }
  }
  std::string bytes;
  {
    const std::lock_guard lock(hdf5_mutex());
    bytes = file_image(path, run, channels, fs_hz, datasets, seal != nullptr);
  }
  if (seal != nullptr) bytes = seal->sealed(bytes);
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
