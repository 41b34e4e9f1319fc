// What the project's HDF5 files share (run files, signal_file.hpp; iteration state,
// control/iterate/state_file.hpp): libhdf5 serialised (Debian builds it without thread
// safety), identifiers closed by their owner, files made in memory and written atomically
// by the caller, files read from bytes whose seal is checked before libhdf5 sees one, and
// attributes read back with errors that name the file and the key.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

namespace shake::control {

class FileSeal;

/// Held around every libhdf5 call (its error printing is turned off once: each failure here
/// becomes an exception that says what is wrong).
std::mutex& hdf5_mutex();

/// An HDF5 identifier closed with its own close function.
class Hdf5Handle {
 public:
  Hdf5Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Hdf5Handle(const Hdf5Handle&) = delete;
  Hdf5Handle& operator=(const Hdf5Handle&) = delete;
  ~Hdf5Handle() {
    if (id_ >= 0) close_(id_);
  }
  [[nodiscard]] hid_t get() const { return id_; }
  [[nodiscard]] bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

/// Variable-length UTF-8 strings.
Hdf5Handle vl_string_type();

/// Throws std::runtime_error "<path>: libhdf5 could not <what>" for a negative status.
void hdf5_check(herr_t status, const std::string& path, const std::string& what);

void write_string_attribute(hid_t object, const char* name, const std::string& value,
                            const std::string& path);
void write_strings_attribute(hid_t object, const char* name, const std::vector<std::string>& values,
                             const std::string& path);
void write_double_attribute(hid_t object, const char* name, double value, const std::string& path);
void write_int_attribute(hid_t object, const char* name, std::int64_t value,
                         const std::string& path);

/// An HDF5 file made in memory (the core driver, no backing store) growing by `increment`
/// bytes, with a user block for the seal when `sealed`. Caller holds hdf5_mutex().
class Hdf5Image {
 public:
  Hdf5Image(const std::string& path, std::size_t increment, bool sealed);
  [[nodiscard]] hid_t get() const { return file_.get(); }
  /// The file's bytes after `reserve` bytes left for the caller (the seal's block).
  [[nodiscard]] std::string bytes(std::size_t reserve);

 private:
  std::string path_;
  Hdf5Handle fapl_;
  Hdf5Handle fcpl_;
  Hdf5Handle file_;
};

/// An HDF5 file read from its bytes (at most `max_bytes`), its seal checked first when one is
/// given, whose root attribute `schema` must be `schema`. Throws config::InputError naming
/// the file. Caller holds hdf5_mutex().
class Hdf5Reader {
 public:
  Hdf5Reader(const std::string& path, std::size_t max_bytes, const FileSeal* seal,
             const std::string& schema);
  [[nodiscard]] hid_t get() const { return file_.get(); }
  [[nodiscard]] const std::string& path() const { return path_; }

  /// Attributes of `object` (`where` prefixes the key in messages: "response.unit").
  [[nodiscard]] std::string string_attribute(hid_t object, const char* name,
                                             const std::string& where) const;
  [[nodiscard]] std::vector<std::string> strings_attribute(hid_t object, const char* name,
                                                           const std::string& where,
                                                           std::size_t max_count) const;
  [[nodiscard]] double double_attribute(hid_t object, const char* name,
                                        const std::string& where) const;
  [[nodiscard]] std::int64_t int_attribute(hid_t object, const char* name,
                                           const std::string& where) const;
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

 private:
  hid_t open(const FileSeal* seal);
  /// Attribute `name` read into `out` when it is a scalar of class `kind` (fails naming `key`
  /// when it is missing).
  bool read_scalar(hid_t object, const char* name, const std::string& key, H5T_class_t kind,
                   hid_t memory_type, void* out) const;
  std::string path_;
  std::string bytes_;
  Hdf5Handle fapl_;
  Hdf5Handle file_;
};

}  // namespace shake::control
