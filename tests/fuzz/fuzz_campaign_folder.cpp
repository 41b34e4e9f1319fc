// What `campaign --resume` reads back from a folder that anyone with write access to it may
// have changed. The first byte picks the file, the rest is its content:
//   0  campaign.json -> spec_from_json: an accepted spec holds the request's ranges;
//   1  summary.json  -> summary_from_json, then require_summary_fits against the shipped rig:
//                       an accepted summary reads back the same after it is written again;
//   2  reference.h5  -> read_reference_file;   3  a run file -> read_run_signal("response"):
//      the rest of the input describes a well-formed HDF5 file with hostile content (a
//      dataset's rank, shape, type and values, attributes missing, mistyped or lying about
//      the channels, fs_hz and unit), which libhdf5 writes; an accepted signal is finite, one
//      column per channel;
//   4  state.h5      -> load_state, then the spectral core resumed from it: a well-formed
//      state of 1-6 channels and a few lines of any method, its counts, method, datasets'
//      shapes and types then changed as the input says, sealed again as the daemon's own.
// Every refusal must be a config::InputError naming the file. Raw bytes are not handed to
// libhdf5: it is not memory-safe on a forged file (this target's first run found a crafted
// global heap overrunning a buffer in H5HG_read, kept in campaign_folder/libhdf5/), which is
// why the daemon reads back only files that carry its seal (control/io/file_seal.hpp, tested
// in test_io_signal_file.cpp and test_resume_checks.cpp); the files here are sealed with the
// process's key, as the daemon's own would be.
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "control/iterate/spectral_iteration.hpp"
#include "control/iterate/state_file.hpp"
#include "daemon/jobs/campaign.hpp"
#include "daemon/jobs/campaign_record.hpp"
#include "daemon/jobs/campaign_summary.hpp"
#include "daemon/jobs/run_files.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using namespace shake;
using nlohmann::json;

constexpr const char* kFolder = "/tmp/fuzz-campaign-folder";

void campaign_json(const std::string& text) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return;  // read_json_file's refusal, covered by the JSON library
  fuzz::refusals_allowed([&] {
    const daemon::CampaignSpec s = daemon::spec_from_json(j, kFolder);
    if (s.iterations < 0 || s.iterations > 1000) fuzz::violated("iterations out of range");
    if (s.gain && !(*s.gain > 0.0 && *s.gain <= 2.0)) fuzz::violated("gain out of range");
    if (s.learning_gain && !(*s.learning_gain > 0.0 && *s.learning_gain <= 1.0)) {
      fuzz::violated("learning_gain out of range");
    }
    daemon::campaign_levels(s.levels);  // an accepted spec's levels are valid
  });
}

void summary_json(const std::string& text) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return;
  fuzz::refusals_allowed([&] {
    const std::string path = std::string(kFolder) + "/summary.json";
    const daemon::CampaignSummary s = daemon::summary_from_json(j, path);
    const json written = daemon::to_json(s);
    if (daemon::to_json(daemon::summary_from_json(written, path)) != written) {
      fuzz::violated("an accepted summary does not read back as written");
    }
    daemon::CampaignSpec spec;
    spec.method = s.method;
    spec.iterations = s.requested_iterations;
    daemon::require_summary_fits(s, fuzz::shipped_rig(), spec, s.reference_samples, path);
  });
}

/// Consumes the input a byte (or eight) at a time; zeros once it runs out.
class Bytes {
 public:
  explicit Bytes(const std::string& b) : b_(b) {}
  std::uint8_t next() { return at_ < b_.size() ? static_cast<std::uint8_t>(b_[at_++]) : 0; }
  double number() {
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits = (bits << 8) | next();
    double v = 0;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  std::string text() {
    const std::size_t n = next() % 12;
    std::string t;
    for (std::size_t i = 0; i < n; ++i) t.push_back(static_cast<char>(next() | 1));
    return t;
  }

 private:
  const std::string& b_;
  std::size_t at_ = 0;
};

struct H5 {
  hid_t id;
  herr_t (*close)(hid_t);
  ~H5() {
    if (id >= 0) close(id);
  }
};

void string_attribute(hid_t object, const char* name, const std::string& value) {
  const H5 type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, H5T_VARIABLE);
  const H5 space{H5Screate(H5S_SCALAR), H5Sclose};
  const H5 attr{H5Acreate2(object, name, type.id, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  const char* text = value.c_str();
  H5Awrite(attr.id, type.id, &text);
}

void double_attribute(hid_t object, const char* name, double value) {
  const H5 space{H5Screate(H5S_SCALAR), H5Sclose};
  const H5 attr{H5Acreate2(object, name, H5T_IEEE_F64LE, space.id, H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose};
  H5Awrite(attr.id, H5T_NATIVE_DOUBLE, &value);
}

/// An attribute as the input chooses: the right value, a wrong one, a mistyped one, or none.
void lying_attribute(Bytes& in, hid_t object, const char* name, const std::string& right_text,
                     double right_number, bool is_text) {
  switch (in.next() % 5) {
    case 0:
      break;  // missing
    case 1:
      is_text ? string_attribute(object, name, in.text())
              : double_attribute(object, name, in.number());
      break;
    case 2:
      is_text ? double_attribute(object, name, in.number())
              : string_attribute(object, name, in.text());
      break;
    default:
      is_text ? string_attribute(object, name, right_text)
              : double_attribute(object, name, right_number);
      break;
  }
}

void channels_attribute(Bytes& in, hid_t object) {
  const auto names = config::channel_names(fuzz::shipped_rig());
  const std::uint8_t how = in.next();
  if (how % 6 == 0) return;                                             // missing
  if (how % 6 == 1) return string_attribute(object, "channels", "X1");  // a scalar
  std::vector<std::string> values;
  const std::size_t n = how % 6 == 2 ? in.next() % 10 : names.size();
  for (std::size_t i = 0; i < n; ++i) {
    values.push_back(how % 6 == 3 ? in.text() : names[i % names.size()]);
  }
  const H5 type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, H5T_VARIABLE);
  const hsize_t count = values.size();
  const H5 space{H5Screate_simple(1, &count, nullptr), H5Sclose};
  const H5 attr{H5Acreate2(object, "channels", type.id, space.id, H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose};
  std::vector<const char*> texts;
  for (const auto& v : values) texts.push_back(v.c_str());
  H5Awrite(attr.id, type.id, texts.data());
}

/// The bytes of the HDF5 file the input describes (libhdf5's core driver, in memory).
std::string hostile_file(Bytes& in, const char* dataset) {
  const H5 fapl{H5Pcreate(H5P_FILE_ACCESS), H5Pclose};
  H5Pset_fapl_core(fapl.id, 1 << 16, false);
  const H5 fcpl{H5Pcreate(H5P_FILE_CREATE), H5Pclose};
  H5Pset_userblock(fcpl.id, control::kSealBytes);  // the seal's room, as the daemon's files
  const H5 file{H5Fcreate("/dev/null/fuzz-image", H5F_ACC_TRUNC, fcpl.id, fapl.id), H5Fclose};
  if (file.id < 0) fuzz::violated("libhdf5 could not make an in-memory file");
  lying_attribute(in, file.id, "schema", "shaketable.run.v1", 1.0, true);
  const int rank = 1 + in.next() % 3;
  hsize_t dims[3] = {static_cast<hsize_t>(in.next() % 40), static_cast<hsize_t>(in.next() % 9),
                     static_cast<hsize_t>(1 + in.next() % 2)};
  const hid_t types[] = {H5T_IEEE_F64LE, H5T_IEEE_F32LE, H5T_STD_I32LE, H5T_IEEE_F64BE};
  const hid_t file_type = types[in.next() % 4];
  const char* name = in.next() % 8 == 0 ? "other" : dataset;
  const H5 space{H5Screate_simple(rank, dims, nullptr), H5Sclose};
  const H5 set{
      H5Dcreate2(file.id, name, file_type, space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose};
  hsize_t cells = 1;
  for (int i = 0; i < rank; ++i) cells *= dims[i];
  std::vector<double> values(cells);
  for (double& v : values) v = in.next() % 4 == 0 ? in.number() : (in.next() - 128) / 64.0;
  if (cells > 0) H5Dwrite(set.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  lying_attribute(in, set.id, "unit", "g", 1.0, true);
  lying_attribute(in, set.id, "fs_hz", "1000", 1000.0, false);
  channels_attribute(in, set.id);
  H5Fflush(file.id, H5F_SCOPE_GLOBAL);
  const ssize_t size = H5Fget_file_image(file.id, nullptr, 0);
  std::string bytes(size > 0 ? static_cast<std::size_t>(size) : 0, '\0');
  if (size > 0) H5Fget_file_image(file.id, bytes.data(), bytes.size());
  return bytes;
}

void signal_file(const std::string& description, bool reference) {
  Bytes in(description);
  const std::string bytes =
      daemon::file_seal().sealed(hostile_file(in, reference ? "reference" : "response"));
  const std::string path = std::string(kFolder) + "-" + std::to_string(getpid()) + ".h5";
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  fuzz::refusals_allowed([&] {
    if (reference) {
      const control::Reference r = daemon::read_reference_file(path);
      if (!r.g.allFinite() || r.g.cols() != static_cast<Eigen::Index>(r.channels.size())) {
        fuzz::violated("an accepted reference that is not finite or not one column a channel");
      }
    } else {
      const auto& rig = fuzz::shipped_rig();
      const Eigen::MatrixXd s =
          daemon::read_run_signal(path, "response", config::channel_names(rig), rig.fs_hz);
      if (!s.allFinite() || s.cols() != static_cast<Eigen::Index>(rig.channels.size())) {
        fuzz::violated("an accepted run signal that is not finite or not the rig's channels");
      }
    }
  });
  unlink(path.c_str());
}

/// A state of the input's method, channels and lines, with values from it.
control::iterate::IterationState small_state(Bytes& in) {
  using namespace control::iterate;
  IterationState st;
  st.method = static_cast<config::IterationMethod>(in.next() % 3);
  const Eigen::Index n = 1 + in.next() % 6, lines = 1 + in.next() % 24;
  const auto spectra = [&](Eigen::Index rows, Eigen::Index cols) {
    control::Spectra x(rows, cols);
    for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = {(in.next() - 128) / 64.0, 0.0};
    return x;
  };
  st.reference = spectra(n, lines);
  if (in.next() % 2 == 0) st.noise_floor = spectra(n, lines).cwiseAbs().cast<control::cplx>();
  st.drive = spectra(n, lines);
  st.response = spectra(n, lines);
  st.planned = spectra(n, lines);
  st.impedance = control::LineMatrices(n, n, lines);
  st.impedance.data() = spectra(n, n * lines);
  st.alpha = Eigen::VectorXcd::Constant(lines, {0.5, 0.0});
  st.active = LineFlags::Constant(lines, 1);
  st.frozen = LineFlags::Zero(lines);
  st.gain_source = Eigen::Array<GainSource, Eigen::Dynamic, 1>::Constant(lines, GainSource::None);
  st.broyden =
      Eigen::Array<BroydenOutcome, Eigen::Dynamic, 1>::Constant(lines, BroydenOutcome::None);
  st.has_response = in.next() % 2 == 0;
  if (st.method == config::IterationMethod::Secant) {
    st.band_lines = static_cast<std::int32_t>(1 + in.next() % lines);
    const Eigen::Index bands = (lines + st.band_lines - 1) / st.band_lines;
    st.model_input = spectra(n, lines);
    st.model_planned = spectra(n, lines);
    st.band_uu = control::LineMatrices(n, n, bands);
    st.band_yu = control::LineMatrices(n, n, bands);
    st.line_fit = neutral_line_fit(lines);
  }
  return st;
}

/// The changes the input makes to a state file on disk: counts, the method, datasets gone or
/// of another shape or type.
void tamper(Bytes& in, const std::string& path) {
  const H5 file{H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose};
  if (file.id < 0) fuzz::violated("the state file written cannot be opened");
  const char* counts[] = {"version",       "next_kind", "has_response", "iteration",
                          "learning_runs", "channels",  "lines",        "band_lines"};
  const char* sets[] = {"reference", "noise_floor", "drive",      "response",    "planned",
                        "impedance", "alpha",       "active",     "gain_source", "broyden",
                        "band_uu",   "line_fit",    "model_input"};
  for (int change = in.next() % 4; change > 0; --change) {
    switch (in.next() % 4) {
      case 0: {  // a count of any value (the attribute made again: its type too may change)
        const char* name = counts[in.next() % 8];
        H5Adelete(file.id, name);
        std::int64_t v = 0;
        for (int i = 0; i < 4; ++i) v = (v << 8) | in.next();
        if (in.next() % 4 == 0) v = -v;
        const H5 space{H5Screate(H5S_SCALAR), H5Sclose};
        const H5 attr{H5Acreate2(file.id, name, in.next() % 5 == 0 ? H5T_IEEE_F64LE : H5T_STD_I64LE,
                                 space.id, H5P_DEFAULT, H5P_DEFAULT),
                      H5Aclose};
        H5Awrite(attr.id, H5T_NATIVE_INT64, &v);
        break;
      }
      case 1:
        H5Adelete(file.id, "method");
        string_attribute(file.id, "method", in.next() % 2 ? in.text() : "secant");
        break;
      case 2:
        H5Ldelete(file.id, sets[in.next() % 13], H5P_DEFAULT);
        break;
      default: {  // a dataset of the input's rank, shape and type in place of one
        const char* name = sets[in.next() % 13];
        H5Ldelete(file.id, name, H5P_DEFAULT);
        const int rank = 1 + in.next() % 3;
        const hsize_t dims[3] = {static_cast<hsize_t>(in.next() % 30),
                                 static_cast<hsize_t>(in.next() % 7),
                                 static_cast<hsize_t>(in.next() % 7)};
        const hid_t types[] = {H5T_IEEE_F64LE, H5T_STD_U8LE, H5T_STD_I32LE};
        const H5 space{H5Screate_simple(rank, dims, nullptr), H5Sclose};
        const H5 set{H5Dcreate2(file.id, name, types[in.next() % 3], space.id, H5P_DEFAULT,
                                H5P_DEFAULT, H5P_DEFAULT),
                     H5Dclose};
        break;
      }
    }
  }
}

void state_file(const std::string& description) {
  using namespace control::iterate;
  Bytes in(description);
  const IterationState st = small_state(in);
  const control::FileSeal seal = daemon::file_seal();
  const std::string path = std::string(kFolder) + "-" + std::to_string(getpid()) + "-state.h5";
  save_state(st, path, StateEncoding::Hdf5, &seal);
  tamper(in, path);
  std::string bytes;
  {
    std::ifstream f(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  if (bytes.size() <= control::kSealBytes) fuzz::violated("a state file without its image");
  seal.seal_in_place(bytes);  // sealed again, as the daemon's own
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  fuzz::refusals_allowed([&] {
    IterationState loaded = load_state(path, &seal);
    if (loaded.channels() < 1 || loaded.lines() < 1) fuzz::violated("an empty state accepted");
    config::IterationConfig settings = fuzz::shipped_rig().iteration;
    settings.method = loaded.method;
    SpectralIteration resumed(std::move(loaded), settings);
  });
  unlink(path.c_str());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string rest = fuzz::as_text(data + 1, size - 1);
  switch (data[0] % 5) {
    case 0:
      campaign_json(rest);
      break;
    case 1:
      summary_json(rest);
      break;
    case 2:
      signal_file(rest, true);
      break;
    case 3:
      signal_file(rest, false);
      break;
    default:
      state_file(rest);
      break;
  }
  return 0;
}
