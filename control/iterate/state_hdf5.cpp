#include "control/iterate/state_hdf5.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string_view>
#include <vector>

#include "control/io/file_seal.hpp"
#include "control/io/hdf5_file.hpp"
#include "control/iterate/state_file.hpp"

namespace shake::control::iterate {

namespace {

constexpr const char* kStateSchema = "shaketable.state.v1";
constexpr unsigned kStateDeflate = 4;      // written once per run: pack it well
constexpr hsize_t kStateChunkRows = 4096;  // lines per chunk
constexpr std::string_view kHdf5Signature("\x89HDF\r\n\x1a\n", 8);

/// {r, i}: two little-endian doubles, as h5py writes complex128.
Hdf5Handle complex_type(bool native) {
  const hid_t t = H5Tcreate(H5T_COMPOUND, sizeof(cplx));
  const hid_t part = native ? H5T_NATIVE_DOUBLE : H5T_IEEE_F64LE;
  H5Tinsert(t, "r", 0, part);
  H5Tinsert(t, "i", sizeof(double), part);
  return Hdf5Handle(t, H5Tclose);
}

void write_array(hid_t file, const char* name, const void* data, std::vector<hsize_t> dims,
                 hid_t file_type, hid_t memory_type, const std::string& path) {
  const Hdf5Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                         H5Sclose);
  const Hdf5Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_obj_track_times(dcpl.get(), false);
  const bool empty = std::any_of(dims.begin(), dims.end(), [](hsize_t d) { return d == 0; });
  if (!empty) {
    std::vector<hsize_t> chunk = dims;
    chunk[0] = std::min(dims[0], kStateChunkRows);
    hdf5_check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), path,
               "set the chunk size");
    hdf5_check(H5Pset_fletcher32(dcpl.get()), path, "set the checksum filter");
    hdf5_check(H5Pset_shuffle(dcpl.get()), path, "set the shuffle filter");
    hdf5_check(H5Pset_deflate(dcpl.get(), kStateDeflate), path, "set the deflate filter");
  }
  const Hdf5Handle set(
      H5Dcreate2(file, name, file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
      H5Dclose);
  if (!set.ok()) throw std::runtime_error(path + ": libhdf5 could not create " + name);
  if (!empty) {
    hdf5_check(H5Dwrite(set.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), path,
               std::string("write ") + name);
  }
}

struct Shapes {
  hsize_t n = 0, lines = 0, bands = 0;
};

void write_spectra(hid_t file, const char* name, const Spectra& x, const std::string& path) {
  // Column-major channels x lines: C order lines x channels.
  write_array(file, name, x.data(),
              {static_cast<hsize_t>(x.cols()), static_cast<hsize_t>(x.rows())},
              complex_type(false).get(), complex_type(true).get(), path);
}

void write_matrices(hid_t file, const char* name, const LineMatrices& m, const std::string& path) {
  write_array(file, name, m.data().data(),
              {static_cast<hsize_t>(m.lines()), static_cast<hsize_t>(m.cols()),
               static_cast<hsize_t>(m.rows())},
              complex_type(false).get(), complex_type(true).get(), path);
}

template <class Array>
void write_bytes(hid_t file, const char* name, const Array& a, const std::string& path) {
  static_assert(sizeof(typename Array::Scalar) == 1);
  write_array(file, name, a.data(), {static_cast<hsize_t>(a.size())}, H5T_STD_U8LE,
              H5T_NATIVE_UINT8, path);
}

/// Reads dataset `name`, which must have exactly `dims` and the class of `memory_type`.
void read_array(const Hdf5Reader& in, const char* name, const std::vector<hsize_t>& dims,
                hid_t memory_type, void* out) {
  if (H5Lexists(in.get(), name, H5P_DEFAULT) <= 0) in.fail(name, "missing dataset");
  const Hdf5Handle set(H5Dopen2(in.get(), name, H5P_DEFAULT), H5Dclose);
  if (!set.ok()) in.fail(name, "not a dataset");
  const Hdf5Handle space(H5Dget_space(set.get()), H5Sclose);
  const Hdf5Handle type(H5Dget_type(set.get()), H5Tclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> found(static_cast<std::size_t>(std::max(rank, 0)), 0);
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), found.data(), nullptr);
  if (found != dims) {
    std::string want, got;
    for (const hsize_t d : dims) want += (want.empty() ? "" : " x ") + std::to_string(d);
    for (const hsize_t d : found) got += (got.empty() ? "" : " x ") + std::to_string(d);
    in.fail(name, "shape " + (got.empty() ? std::string("(scalar)") : got) +
                      ", the root's counts give " + want);
  }
  if (H5Tget_class(type.get()) != H5Tget_class(memory_type) ||
      H5Tget_size(type.get()) != H5Tget_size(memory_type)) {
    in.fail(name, "not of the type a state holds");
  }
  const bool empty = std::any_of(dims.begin(), dims.end(), [](hsize_t d) { return d == 0; });
  if (!empty && H5Dread(set.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0) {
    in.fail(name, "cannot be read: the file is corrupt (a checksum or deflate stream fails)");
  }
}

void read_spectra(const Hdf5Reader& in, const char* name, Spectra& x, Eigen::Index rows,
                  Eigen::Index cols) {
  x.resize(rows, cols);
  read_array(in, name, {static_cast<hsize_t>(cols), static_cast<hsize_t>(rows)},
             complex_type(true).get(), x.data());
}

void read_matrices(const Hdf5Reader& in, const char* name, LineMatrices& m, Eigen::Index n,
                   Eigen::Index lines) {
  m = LineMatrices(n, n, lines);
  read_array(in, name,
             {static_cast<hsize_t>(lines), static_cast<hsize_t>(n), static_cast<hsize_t>(n)},
             complex_type(true).get(), m.data().data());
}

template <class Array>
void read_bytes(const Hdf5Reader& in, const char* name, Array& a, Eigen::Index lines) {
  a.resize(lines);
  read_array(in, name, {static_cast<hsize_t>(lines)}, H5T_NATIVE_UINT8, a.data());
}

std::int64_t ranged(const Hdf5Reader& in, const char* name, std::int64_t lo, std::int64_t hi) {
  const std::int64_t v = in.int_attribute(in.get(), name, "");
  if (v < lo || v > hi) {
    in.fail(name, std::to_string(v) + " is outside [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "]");
  }
  return v;
}

}  // namespace

bool looks_like_hdf5(std::string_view bytes) {
  return bytes.substr(0, kHdf5Signature.size()) == kHdf5Signature ||
         (bytes.size() > kSealBytes &&
          bytes.substr(kSealBytes, kHdf5Signature.size()) == kHdf5Signature);
}

std::string state_hdf5_image(const IterationState& st, const std::string& path, bool sealed,
                             std::size_t reserve) {
  const std::lock_guard lock(hdf5_mutex());
  const auto n = static_cast<std::size_t>(st.channels());
  const auto lines = static_cast<std::size_t>(st.lines());
  const std::size_t raw = sizeof(cplx) * lines * (8 * n + n * n + 8) + (std::size_t{1} << 16);
  Hdf5Image image(path, std::max<std::size_t>(raw, std::size_t{1} << 20), sealed);
  const hid_t f = image.get();
  write_string_attribute(f, "schema", kStateSchema, path);
  write_int_attribute(f, "version", kStateFileVersion, path);
  write_string_attribute(f, "method", config::iteration_method_name(st.method), path);
  write_int_attribute(f, "next_kind", static_cast<std::int64_t>(st.next_kind), path);
  write_int_attribute(f, "has_response", st.has_response ? 1 : 0, path);
  write_int_attribute(f, "iteration", st.iteration, path);
  write_int_attribute(f, "learning_runs", st.learning_runs, path);
  write_int_attribute(f, "control_runs", st.control_runs, path);
  write_int_attribute(f, "channels", st.channels(), path);
  write_int_attribute(f, "lines", st.lines(), path);
  write_spectra(f, "reference", st.reference, path);
  if (st.noise_floor.size() != 0) write_spectra(f, "noise_floor", st.noise_floor, path);
  write_spectra(f, "drive", st.drive, path);
  write_spectra(f, "response", st.response, path);
  write_spectra(f, "planned", st.planned, path);
  write_matrices(f, "impedance", st.impedance, path);
  write_array(f, "alpha", st.alpha.data(), {static_cast<hsize_t>(st.alpha.size())},
              complex_type(false).get(), complex_type(true).get(), path);
  write_bytes(f, "active", st.active, path);
  write_bytes(f, "frozen", st.frozen, path);
  write_bytes(f, "gain_source", st.gain_source, path);
  write_bytes(f, "broyden", st.broyden, path);
  if (st.method == config::IterationMethod::Secant) {
    write_int_attribute(f, "band_lines", st.band_lines, path);
    write_spectra(f, "model_input", st.model_input, path);
    write_spectra(f, "model_planned", st.model_planned, path);
    write_matrices(f, "band_uu", st.band_uu, path);
    write_matrices(f, "band_yu", st.band_yu, path);
    // kLineFitRows x lines column-major: C order lines x rows.
    write_spectra(f, "line_fit", st.line_fit, path);
  }
  return image.bytes(reserve);
}

IterationState read_state_hdf5(const std::string& path, const FileSeal* seal) {
  const std::lock_guard lock(hdf5_mutex());
  const Hdf5Reader in(path, kMaxStateFileBytes, seal, kStateSchema);
  const std::int64_t version = in.int_attribute(in.get(), "version", "");
  if (version != static_cast<std::int64_t>(kStateFileVersion)) {
    in.fail("version", "version " + std::to_string(version) +
                           " is not supported (this build reads " +
                           std::to_string(kStateFileVersion) + ")");
  }
  IterationState st;
  const std::string method = in.string_attribute(in.get(), "method", "");
  bool known = false;
  for (auto m : {config::IterationMethod::Traditional, config::IterationMethod::Adaptive,
                 config::IterationMethod::Secant}) {
    if (method == config::iteration_method_name(m)) {
      st.method = m;
      known = true;
    }
  }
  if (!known) in.fail("method", "unknown iteration method '" + method + "'");
  st.next_kind = static_cast<RunKind>(ranged(in, "next_kind", 0, 1));
  st.has_response = ranged(in, "has_response", 0, 1) != 0;
  constexpr std::int64_t kMaxCount = std::numeric_limits<std::int32_t>::max();
  st.iteration = static_cast<int>(ranged(in, "iteration", 0, kMaxCount));
  st.learning_runs = static_cast<int>(ranged(in, "learning_runs", 0, kMaxCount));
  st.control_runs = static_cast<int>(ranged(in, "control_runs", 0, kMaxCount));
  const auto n = static_cast<Eigen::Index>(ranged(in, "channels", 1, 64));
  const auto lines = static_cast<Eigen::Index>(ranged(in, "lines", 1, std::int64_t{1} << 26));
  const bool secant = st.method == config::IterationMethod::Secant;
  Eigen::Index bands = 0;
  if (secant) {
    st.band_lines = static_cast<std::int32_t>(ranged(in, "band_lines", 1, lines));
    bands = (lines + st.band_lines - 1) / st.band_lines;
  }
  // What the counts describe, before anything is allocated from them (no product overflows:
  // n <= 64, lines <= 2^26).
  const auto un = static_cast<std::uint64_t>(n), ul = static_cast<std::uint64_t>(lines);
  std::uint64_t bytes = sizeof(cplx) * (6 * un * ul + un * un * ul + ul) + 4 * ul;
  if (secant) {
    bytes += sizeof(cplx) *
             ((2 * un + kLineFitRows) * ul + 2 * un * un * static_cast<std::uint64_t>(bands));
  }
  if (bytes > kMaxStateFileBytes) {
    in.fail("lines", std::to_string(n) + " channels x " + std::to_string(lines) +
                         " lines describe " + std::to_string(bytes) +
                         " bytes, more than a state holds");
  }
  read_spectra(in, "reference", st.reference, n, lines);
  if (H5Lexists(in.get(), "noise_floor", H5P_DEFAULT) > 0) {
    read_spectra(in, "noise_floor", st.noise_floor, n, lines);
  }
  read_spectra(in, "drive", st.drive, n, lines);
  read_spectra(in, "response", st.response, n, lines);
  read_spectra(in, "planned", st.planned, n, lines);
  read_matrices(in, "impedance", st.impedance, n, lines);
  st.alpha.resize(lines);
  read_array(in, "alpha", {static_cast<hsize_t>(lines)}, complex_type(true).get(), st.alpha.data());
  read_bytes(in, "active", st.active, lines);
  read_bytes(in, "frozen", st.frozen, lines);
  read_bytes(in, "gain_source", st.gain_source, lines);
  read_bytes(in, "broyden", st.broyden, lines);
  for (Eigen::Index l = 0; l < lines; ++l) {
    if (static_cast<int>(st.gain_source[l]) > static_cast<int>(GainSource::NoiseFallback)) {
      in.fail("gain_source", "invalid value at line " + std::to_string(l));
    }
    if (static_cast<int>(st.broyden[l]) > static_cast<int>(BroydenOutcome::SkippedNoise)) {
      in.fail("broyden", "invalid value at line " + std::to_string(l));
    }
  }
  if (secant) {
    read_spectra(in, "model_input", st.model_input, n, lines);
    read_spectra(in, "model_planned", st.model_planned, n, lines);
    read_matrices(in, "band_uu", st.band_uu, n, bands);
    read_matrices(in, "band_yu", st.band_yu, n, bands);
    read_spectra(in, "line_fit", st.line_fit, kLineFitRows, lines);
  }
  return st;
}

}  // namespace shake::control::iterate
