#include "control/iterate/state_file.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "config/diagnostic.hpp"
#include "control/io/atomic_write.hpp"
#include "control/io/file_seal.hpp"
#include "control/io/shuffle_deflate.hpp"
#include "control/io/text_file.hpp"
#include "control/iterate/state_hdf5.hpp"

namespace shake::control::iterate {

namespace {

constexpr char kMagic[8] = {'S', 'H', 'K', 'I', 'T', 'E', 'R', '\0'};
constexpr std::uint32_t kByteOrderMark = 0x01020304u;
// The version word of a packed file: this flag | the version of the image inside.
constexpr std::uint32_t kPackedFlag = 0x10000u;
constexpr std::size_t kPackedHeader = sizeof(kMagic) + 2 * sizeof(std::uint32_t) + 8;

std::uint64_t fnv1a(const char* data, std::size_t size) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 1099511628211ull;
  }
  return h;
}

class Writer {
 public:
  template <class T>
  void pod(const T& value) {
    raw(&value, sizeof(T));
  }
  void raw(const void* data, std::size_t size) {
    const char* p = static_cast<const char*>(data);
    bytes_.insert(bytes_.end(), p, p + size);
  }
  void spectra(const Spectra& x) {
    raw(x.data(), sizeof(cplx) * static_cast<std::size_t>(x.size()));
  }
  template <class Array>
  void bytes(const Array& a) {
    raw(a.data(), sizeof(typename Array::Scalar) * static_cast<std::size_t>(a.size()));
  }
  std::vector<char>& data() { return bytes_; }

 private:
  std::vector<char> bytes_;
};

class Reader {
 public:
  Reader(std::string_view bytes, std::string path) : bytes_(bytes), path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    throw config::InputError(config::Diagnostic{path_, 0, 0, field, message});
  }
  void raw(void* out, std::size_t size, const std::string& field) {
    if (size > end_ - pos_) {
      fail(field, "file is truncated (needs " + std::to_string(pos_ + size) + " bytes, has " +
                      std::to_string(end_) + ")");
    }
    std::memcpy(out, bytes_.data() + pos_, size);
    pos_ += size;
  }
  template <class T>
  T pod(const std::string& field) {
    T value{};
    raw(&value, sizeof(T), field);
    return value;
  }
  void spectra(Spectra& x, Eigen::Index rows, Eigen::Index cols, const std::string& field) {
    x.resize(rows, cols);
    raw(x.data(), sizeof(cplx) * static_cast<std::size_t>(x.size()), field);
  }
  template <class Array>
  void bytes(Array& a, Eigen::Index n, const std::string& field) {
    a.resize(n);
    raw(a.data(), sizeof(typename Array::Scalar) * static_cast<std::size_t>(n), field);
  }
  void set_end(std::size_t end) { end_ = end; }
  [[nodiscard]] std::size_t position() const { return pos_; }

 private:
  std::string_view bytes_;
  std::string path_;
  std::size_t pos_ = 0;
  std::size_t end_ = 0;
};

template <class Enum>
void check_enum(Reader& in, const Eigen::Array<Enum, Eigen::Dynamic, 1>& a, int max,
                const std::string& field) {
  for (Eigen::Index l = 0; l < a.size(); ++l) {
    if (static_cast<int>(a[l]) > max) in.fail(field, "invalid value at line " + std::to_string(l));
  }
}

}  // namespace

void save_state(const IterationState& st, const std::string& path, StateEncoding encoding,
                const FileSeal* seal) {
  if (encoding == StateEncoding::Hdf5) {
    std::string bytes = state_hdf5_image(st, path, seal != nullptr, seal ? kSealBytes : 0);
    if (seal != nullptr) seal->seal_in_place(bytes);
    write_file_atomically(path, bytes);
    return;
  }
  Writer out;
  out.raw(kMagic, sizeof(kMagic));
  out.pod(static_cast<std::uint32_t>(kStateFileVersion));
  out.pod(kByteOrderMark);
  out.pod(static_cast<std::uint8_t>(st.method));
  out.pod(static_cast<std::uint8_t>(st.next_kind));
  out.pod(static_cast<std::uint8_t>(st.has_response ? 1 : 0));
  out.pod(static_cast<std::uint8_t>(st.noise_floor.size() != 0 ? 1 : 0));
  out.pod(static_cast<std::int32_t>(st.iteration));
  out.pod(static_cast<std::int32_t>(st.learning_runs));
  out.pod(static_cast<std::int32_t>(st.control_runs));
  out.pod(static_cast<std::int64_t>(st.channels()));
  out.pod(static_cast<std::int64_t>(st.lines()));
  out.spectra(st.reference);
  if (st.noise_floor.size() != 0) out.spectra(st.noise_floor);
  out.spectra(st.drive);
  out.spectra(st.response);
  out.spectra(st.planned);
  out.spectra(st.impedance.data());
  out.bytes(st.alpha);
  out.bytes(st.active);
  out.bytes(st.frozen);
  out.bytes(st.gain_source);
  out.bytes(st.broyden);
  if (st.method == config::IterationMethod::Secant) {
    out.pod(static_cast<std::int32_t>(st.band_lines));
    out.spectra(st.model_input);
    out.spectra(st.model_planned);
    out.spectra(st.band_uu.data());
    out.spectra(st.band_yu.data());
    out.spectra(st.line_fit);
  }
  out.pod(fnv1a(out.data().data(), out.data().size()));

  const std::string_view image(out.data().data(), out.data().size());
  if (encoding == StateEncoding::Raw) {
    write_file_atomically(path, image);
    return;
  }
  // The image, its doubles shuffled and deflated, behind a header of its own.
  Writer packed;
  packed.raw(kMagic, sizeof(kMagic));
  packed.pod(kPackedFlag | kStateFileVersion);
  packed.pod(kByteOrderMark);
  packed.pod(static_cast<std::uint64_t>(image.size()));
  const std::string body = shuffle_deflate(image, sizeof(double));
  packed.raw(body.data(), body.size());
  write_file_atomically(path, std::string_view(packed.data().data(), packed.data().size()));
}

IterationState load_state(const std::string& path, const FileSeal* seal) {
  remove_stale_temporaries(path);
  // An HDF5 state (sealed or not) or a binary one of an earlier version, by its first bytes.
  std::string head(kSealBytes + 8, '\0');
  {
    std::ifstream in(path, std::ios::binary);
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  }
  if (looks_like_hdf5(head) || head.rfind(kSealMagic, 0) == 0) return read_state_hdf5(path, seal);
  return parse_state(read_text_file(path, kMaxStateFileBytes), path);
}

namespace {

/// A packed file (save_state's StateEncoding::Packed) after its magic and version word.
IterationState parse_packed(Reader& in, std::string_view bytes, std::uint32_t inner,
                            const std::string& name) {
  if (inner < 1 || inner > kStateFileVersion) {
    in.fail("version", "version " + std::to_string(inner) + " is not supported (this build reads " +
                           std::to_string(kStateFileVersion) + ")");
  }
  if (in.pod<std::uint32_t>("byte_order") != kByteOrderMark) {
    in.fail("byte_order", "written on a machine of the other byte order");
  }
  const auto size = in.pod<std::uint64_t>("size");
  if (size > kMaxStateFileBytes) {
    in.fail("size", "announces " + std::to_string(size) + " bytes, more than a state holds");
  }
  std::string image;
  try {
    image = inflate_unshuffle(bytes.substr(kPackedHeader), static_cast<std::size_t>(size),
                              sizeof(double));
  } catch (const std::runtime_error& e) {
    in.fail("checksum", std::string("the file is corrupt or truncated: ") + e.what());
  }
  std::uint32_t image_version = 0;
  if (image.size() >= sizeof(kMagic) + sizeof(image_version)) {
    std::memcpy(&image_version, image.data() + sizeof(kMagic), sizeof(image_version));
  }
  if (image_version != inner) {
    in.fail("version", "the packed image is version " + std::to_string(image_version) +
                           ", its header says " + std::to_string(inner));
  }
  return parse_state(image, name);
}

}  // namespace

IterationState parse_state(std::string_view bytes, const std::string& name) {
  Reader in(bytes, name);
  in.set_end(bytes.size());

  char magic[sizeof(kMagic)];
  in.raw(magic, sizeof(magic), "magic");
  if (std::memcmp(magic, kMagic, sizeof(kMagic)) != 0) {
    in.fail("magic", "not an iteration state file");
  }
  const auto version = in.pod<std::uint32_t>("version");
  if ((version & kPackedFlag) != 0) return parse_packed(in, bytes, version & ~kPackedFlag, name);
  if (version < 1 || version > kStateFileVersion) {
    in.fail("version", "version " + std::to_string(version) +
                           " is not supported (this build reads " +
                           std::to_string(kStateFileVersion) + ")");
  }
  if (in.pod<std::uint32_t>("byte_order") != kByteOrderMark) {
    in.fail("byte_order", "written on a machine of the other byte order");
  }
  constexpr std::size_t kChecksum = sizeof(std::uint64_t);
  if (bytes.size() < in.position() + kChecksum) in.fail("checksum", "file is truncated");
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - kChecksum, kChecksum);
  if (stored != fnv1a(bytes.data(), bytes.size() - kChecksum)) {
    in.fail("checksum", "checksum mismatch: the file is corrupt or truncated");
  }
  in.set_end(bytes.size() - kChecksum);

  IterationState st;
  const auto method = in.pod<std::uint8_t>("method");
  const auto kind = in.pod<std::uint8_t>("next_kind");
  const auto has_response = in.pod<std::uint8_t>("has_response");
  const auto has_noise = in.pod<std::uint8_t>("noise_floor");
  const unsigned max_method = version == 1 ? 1 : 2;  // version 1 had no secant method
  if (method > max_method) {
    in.fail("method", "unknown iteration method " + std::to_string(method));
  }
  if (kind > 1) in.fail("next_kind", "unknown run kind " + std::to_string(kind));
  st.method = static_cast<config::IterationMethod>(method);
  st.next_kind = static_cast<RunKind>(kind);
  st.has_response = has_response != 0;
  st.iteration = in.pod<std::int32_t>("iteration");
  st.learning_runs = in.pod<std::int32_t>("learning_runs");
  st.control_runs = in.pod<std::int32_t>("control_runs");
  const auto n = in.pod<std::int64_t>("channels");
  const auto lines = in.pod<std::int64_t>("lines");
  if (n < 1 || n > 64) in.fail("channels", "channel count " + std::to_string(n) + " out of range");
  if (lines < 1 || lines > (std::int64_t{1} << 26)) {
    in.fail("lines", "line count " + std::to_string(lines) + " out of range");
  }
  if (st.iteration < 0 || st.learning_runs < 0 || st.control_runs < 0) {
    in.fail("iteration", "negative iteration or run count");
  }
  // The sizes the header announces must be the file's before anything is allocated from them
  // (n <= 64 and lines <= 2^26: no product below overflows 64 bits).
  const auto spectra_count = static_cast<std::uint64_t>(4 + (has_noise != 0 ? 1 : 0));
  const auto un = static_cast<std::uint64_t>(n), ul = static_cast<std::uint64_t>(lines);
  std::uint64_t expected = in.position() + kChecksum +
                           sizeof(cplx) * (spectra_count * un * ul + un * un * ul + ul) +
                           ul * (4 * sizeof(std::uint8_t));
  const bool secant = st.method == config::IterationMethod::Secant;
  std::int32_t band_lines = 0;
  if (secant) {
    // The band width sits after the per-line arrays; read it where it is, before allocating.
    const std::size_t at = static_cast<std::size_t>(expected - kChecksum);
    if (expected + sizeof(band_lines) > bytes.size()) {
      in.fail("lines", std::to_string(n) + " channels x " + std::to_string(lines) +
                           " lines need more than " + std::to_string(expected) +
                           " bytes, the file has " + std::to_string(bytes.size()));
    }
    std::memcpy(&band_lines, bytes.data() + at, sizeof(band_lines));
    if (band_lines < 1 || band_lines > lines) {
      in.fail("band_lines", "band of " + std::to_string(band_lines) + " lines out of range");
    }
    const auto bands = static_cast<std::uint64_t>((lines + band_lines - 1) / band_lines);
    const std::uint64_t fit_rows = version >= 4 ? kLineFitRows : version == 3 ? kLineFitPrior : 0;
    expected +=
        sizeof(band_lines) + sizeof(cplx) * ((2 * un + fit_rows) * ul + 2 * un * un * bands);
  }
  if (expected != bytes.size()) {
    in.fail("lines", std::to_string(n) + " channels x " + std::to_string(lines) + " lines need " +
                         std::to_string(expected) + " bytes, the file has " +
                         std::to_string(bytes.size()));
  }
  in.spectra(st.reference, n, lines, "reference");
  if (has_noise != 0) in.spectra(st.noise_floor, n, lines, "noise_floor");
  in.spectra(st.drive, n, lines, "drive");
  in.spectra(st.response, n, lines, "response");
  in.spectra(st.planned, n, lines, "planned");
  st.impedance = LineMatrices(n, n, lines);
  in.raw(st.impedance.data().data(), sizeof(cplx) * static_cast<std::size_t>(n * n * lines),
         "impedance");
  in.bytes(st.alpha, lines, "alpha");
  in.bytes(st.active, lines, "active");
  in.bytes(st.frozen, lines, "frozen");
  in.bytes(st.gain_source, lines, "gain_source");
  in.bytes(st.broyden, lines, "broyden");
  check_enum(in, st.gain_source, static_cast<int>(GainSource::NoiseFallback), "gain_source");
  check_enum(in, st.broyden, static_cast<int>(BroydenOutcome::SkippedNoise), "broyden");
  if (secant) {
    st.band_lines = in.pod<std::int32_t>("band_lines");
    const Eigen::Index bands = (lines + band_lines - 1) / band_lines;
    in.spectra(st.model_input, n, lines, "model_input");
    in.spectra(st.model_planned, n, lines, "model_planned");
    st.band_uu = LineMatrices(n, n, bands);
    in.raw(st.band_uu.data().data(), sizeof(cplx) * static_cast<std::size_t>(n * n * bands),
           "band_uu");
    st.band_yu = LineMatrices(n, n, bands);
    in.raw(st.band_yu.data().data(), sizeof(cplx) * static_cast<std::size_t>(n * n * bands),
           "band_yu");
    st.line_fit = neutral_line_fit(lines);
    if (version >= 4) {
      in.spectra(st.line_fit, kLineFitRows, lines, "line_fit");
    } else if (version == 3) {  // no prior row: the FRF is the prior
      Spectra fits;
      in.spectra(fits, kLineFitPrior, lines, "line_fit");
      st.line_fit.topRows(kLineFitPrior) = fits;
    }
  }
  if (in.position() != bytes.size() - kChecksum) {
    in.fail("checksum", "unexpected data after the last field");
  }
  return st;
}

}  // namespace shake::control::iterate
