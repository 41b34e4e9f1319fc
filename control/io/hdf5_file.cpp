#include "control/io/hdf5_file.hpp"

#include <cmath>
#include <stdexcept>

#include "config/diagnostic.hpp"
#include "control/io/file_seal.hpp"
#include "control/io/text_file.hpp"

namespace shake::control {

namespace {

// The in-memory driver refuses an image whose name exists on disk: a name that never can.
constexpr const char* kImageName = "/dev/null/shaketable-hdf5-image";

bool is_vl_string(hid_t attr) {
  const Hdf5Handle type(H5Aget_type(attr), H5Tclose);
  return H5Tget_class(type.get()) == H5T_STRING && H5Tis_variable_str(type.get()) > 0;
}

}  // namespace

std::mutex& hdf5_mutex() {
  static std::mutex m;
  static const bool quiet = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)quiet;
  return m;
}

Hdf5Handle vl_string_type() {
  const hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  return Hdf5Handle(t, H5Tclose);
}

void hdf5_check(herr_t status, const std::string& path, const std::string& what) {
  if (status < 0) throw std::runtime_error(path + ": libhdf5 could not " + what);
}

void write_string_attribute(hid_t object, const char* name, const std::string& value,
                            const std::string& path) {
  const Hdf5Handle type = vl_string_type();
  const Hdf5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const Hdf5Handle attr(H5Acreate2(object, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                        H5Aclose);
  const char* text = value.c_str();
  hdf5_check(attr.ok() ? H5Awrite(attr.get(), type.get(), &text) : -1, path,
             std::string("write attribute ") + name);
}

void write_strings_attribute(hid_t object, const char* name, const std::vector<std::string>& values,
                             const std::string& path) {
  const Hdf5Handle type = vl_string_type();
  const hsize_t n = values.size();
  const Hdf5Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  const Hdf5Handle attr(H5Acreate2(object, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                        H5Aclose);
  std::vector<const char*> texts;
  for (const auto& v : values) texts.push_back(v.c_str());
  hdf5_check(attr.ok() ? H5Awrite(attr.get(), type.get(), texts.data()) : -1, path,
             std::string("write attribute ") + name);
}

void write_double_attribute(hid_t object, const char* name, double value, const std::string& path) {
  const Hdf5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const Hdf5Handle attr(
      H5Acreate2(object, name, H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  hdf5_check(attr.ok() ? H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, &value) : -1, path,
             std::string("write attribute ") + name);
}

void write_int_attribute(hid_t object, const char* name, std::int64_t value,
                         const std::string& path) {
  const Hdf5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const Hdf5Handle attr(
      H5Acreate2(object, name, H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  hdf5_check(attr.ok() ? H5Awrite(attr.get(), H5T_NATIVE_INT64, &value) : -1, path,
             std::string("write attribute ") + name);
}

namespace {

/// The in-memory file of Hdf5Image, its properties set first.
hid_t create_image(const std::string& path, hid_t fapl, hid_t fcpl, std::size_t increment,
                   bool sealed) {
  hdf5_check(H5Pset_fapl_core(fapl, increment, false), path, "use the in-memory driver");
  if (sealed) hdf5_check(H5Pset_userblock(fcpl, kSealBytes), path, "reserve the seal's block");
  const hid_t file = H5Fcreate(kImageName, H5F_ACC_TRUNC, fcpl, fapl);
  if (file < 0) throw std::runtime_error(path + ": libhdf5 could not create the file");
  return file;
}

}  // namespace

Hdf5Image::Hdf5Image(const std::string& path, std::size_t increment, bool sealed)
    : path_(path),
      fapl_(H5Pcreate(H5P_FILE_ACCESS), H5Pclose),
      fcpl_(H5Pcreate(H5P_FILE_CREATE), H5Pclose),
      file_(create_image(path, fapl_.get(), fcpl_.get(), increment, sealed), H5Fclose) {}

std::string Hdf5Image::bytes(std::size_t reserve) {
  hdf5_check(H5Fflush(file_.get(), H5F_SCOPE_GLOBAL), path_, "flush the file");
  const ssize_t size = H5Fget_file_image(file_.get(), nullptr, 0);
  if (size <= 0) throw std::runtime_error(path_ + ": libhdf5 gave no file image");
  std::string out(reserve + static_cast<std::size_t>(size), '\0');
  if (H5Fget_file_image(file_.get(), out.data() + reserve, static_cast<std::size_t>(size)) !=
      size) {
    throw std::runtime_error(path_ + ": libhdf5 gave a short file image");
  }
  return out;
}

Hdf5Reader::Hdf5Reader(const std::string& path, std::size_t max_bytes, const FileSeal* seal,
                       const std::string& schema)
    : path_(path),
      bytes_(read_text_file(path, max_bytes)),
      fapl_(H5Pcreate(H5P_FILE_ACCESS), H5Pclose),
      file_(open(seal), H5Fclose) {
  if (!file_.ok()) fail("", "not an HDF5 file (or a truncated one)");
  const std::string found = string_attribute(file_.get(), "schema", "");
  if (found != schema) fail("schema", "'" + found + "' is not " + schema);
}

void Hdf5Reader::fail(const std::string& key, const std::string& message) const {
  throw config::InputError(config::Diagnostic{path_, 0, 0, key, message});
}

hid_t Hdf5Reader::open(const FileSeal* seal) {
  // The seal before libhdf5 reads a byte: it is not safe on a forged file.
  if (seal != nullptr) {
    if (const std::string why = seal->why_not_sealed(bytes_); !why.empty()) fail("", why);
  }
  H5Pset_fapl_core(fapl_.get(), 1 << 20, false);
  if (H5Pset_file_image(fapl_.get(), bytes_.data(), bytes_.size()) < 0) return -1;
  return H5Fopen(kImageName, H5F_ACC_RDONLY, fapl_.get());
}

std::string Hdf5Reader::string_attribute(hid_t object, const char* name,
                                         const std::string& where) const {
  const std::string key = where.empty() ? name : where + "." + name;
  if (H5Aexists(object, name) <= 0) fail(key, "missing attribute");
  const Hdf5Handle attr(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
  const Hdf5Handle space(H5Aget_space(attr.get()), H5Sclose);
  if (!is_vl_string(attr.get()) || H5Sget_simple_extent_type(space.get()) != H5S_SCALAR) {
    fail(key, "not a string");
  }
  const Hdf5Handle type = vl_string_type();
  char* text = nullptr;
  if (H5Aread(attr.get(), type.get(), &text) < 0 || text == nullptr) fail(key, "cannot be read");
  std::string out(text);
  H5free_memory(text);
  return out;
}

std::vector<std::string> Hdf5Reader::strings_attribute(hid_t object, const char* name,
                                                       const std::string& where,
                                                       std::size_t max_count) const {
  const std::string key = where.empty() ? name : where + "." + name;
  if (H5Aexists(object, name) <= 0) fail(key, "missing attribute");
  const Hdf5Handle attr(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
  const Hdf5Handle space(H5Aget_space(attr.get()), H5Sclose);
  hsize_t n = 0;
  if (!is_vl_string(attr.get()) || H5Sget_simple_extent_ndims(space.get()) != 1) {
    fail(key, "not a list of strings");
  }
  H5Sget_simple_extent_dims(space.get(), &n, nullptr);
  if (n < 1 || n > max_count) fail(key, std::to_string(n) + " names");
  const Hdf5Handle type = vl_string_type();
  std::vector<char*> texts(n, nullptr);
  if (H5Aread(attr.get(), type.get(), texts.data()) < 0) fail(key, "cannot be read");
  std::vector<std::string> out;
  for (char* t : texts) out.emplace_back(t != nullptr ? t : "");
  H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, texts.data());
  return out;
}

bool Hdf5Reader::read_scalar(hid_t object, const char* name, const std::string& key,
                             H5T_class_t kind, hid_t memory_type, void* out) const {
  if (H5Aexists(object, name) <= 0) fail(key, "missing attribute");
  const Hdf5Handle attr(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
  const Hdf5Handle space(H5Aget_space(attr.get()), H5Sclose);
  const Hdf5Handle type(H5Aget_type(attr.get()), H5Tclose);
  return H5Tget_class(type.get()) == kind && H5Sget_simple_extent_type(space.get()) == H5S_SCALAR &&
         H5Aread(attr.get(), memory_type, out) >= 0;
}

double Hdf5Reader::double_attribute(hid_t object, const char* name,
                                    const std::string& where) const {
  const std::string key = where.empty() ? name : where + "." + name;
  double value = 0;
  if (!read_scalar(object, name, key, H5T_FLOAT, H5T_NATIVE_DOUBLE, &value) ||
      !std::isfinite(value)) {
    fail(key, "not a finite number");
  }
  return value;
}

std::int64_t Hdf5Reader::int_attribute(hid_t object, const char* name,
                                       const std::string& where) const {
  const std::string key = where.empty() ? name : where + "." + name;
  std::int64_t value = 0;
  if (!read_scalar(object, name, key, H5T_INTEGER, H5T_NATIVE_INT64, &value)) {
    fail(key, "not an integer");
  }
  return value;
}

}  // namespace shake::control
