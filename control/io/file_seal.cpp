#include "control/io/file_seal.hpp"

#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace shake::control {
namespace {

constexpr std::string_view kMagic = kSealMagic;
constexpr std::size_t kHexDigits = 16;

std::uint64_t rotl(std::uint64_t x, int b) {
  return (x << b) | (x >> (64 - b));
}

std::uint64_t load64(const unsigned char* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

struct SipState {
  std::uint64_t v0, v1, v2, v3;
  void round() {
    v0 += v1;
    v1 = rotl(v1, 13);
    v1 ^= v0;
    v0 = rotl(v0, 32);
    v2 += v3;
    v3 = rotl(v3, 16);
    v3 ^= v2;
    v0 += v3;
    v3 = rotl(v3, 21);
    v3 ^= v0;
    v2 += v1;
    v1 = rotl(v1, 17);
    v1 ^= v2;
    v2 = rotl(v2, 32);
  }
  void absorb(std::uint64_t m) {
    v3 ^= m;
    round();
    round();
    v0 ^= m;
  }
};

[[noreturn]] void key_error(const std::string& path, const std::string& why) {
  throw std::runtime_error(path + ": " + why);
}

std::array<std::uint8_t, 16> random_key() {
  std::array<std::uint8_t, 16> key{};
  std::size_t done = 0;
  while (done < key.size()) {
    const ssize_t n = ::getrandom(key.data() + done, key.size() - done, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error(std::string("getrandom: ") + std::strerror(errno));
    done += static_cast<std::size_t>(n);
  }
  return key;
}

std::string hex(std::uint64_t v) {
  char out[kHexDigits + 1];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(v));
  return out;
}

}  // namespace

std::uint64_t siphash24(const std::array<std::uint8_t, 16>& key, std::string_view bytes) {
  const std::uint64_t k0 = load64(key.data()), k1 = load64(key.data() + 8);
  SipState s{0x736f6d6570736575ULL ^ k0, 0x646f72616e646f6dULL ^ k1, 0x6c7967656e657261ULL ^ k0,
             0x7465646279746573ULL ^ k1};
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t whole = bytes.size() / 8 * 8;
  for (std::size_t i = 0; i < whole; i += 8) s.absorb(load64(p + i));
  std::uint64_t last = static_cast<std::uint64_t>(bytes.size() & 0xff) << 56;
  for (std::size_t i = whole; i < bytes.size(); ++i) {
    last |= static_cast<std::uint64_t>(p[i]) << (8 * (i - whole));
  }
  s.absorb(last);
  s.v2 ^= 0xff;
  for (int i = 0; i < 4; ++i) s.round();
  return s.v0 ^ s.v1 ^ s.v2 ^ s.v3;
}

FileSeal FileSeal::random() {
  return FileSeal(random_key());
}

FileSeal FileSeal::load_or_create(const std::string& path) {
  int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0 && errno == ENOENT) {
    const auto key = random_key();
    const int out =
        ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (out >= 0) {
      const bool written =
          ::write(out, key.data(), key.size()) == static_cast<ssize_t>(key.size()) &&
          ::fsync(out) == 0;
      ::close(out);
      if (!written)
        key_error(path, std::string("cannot write the file-seal key: ") + std::strerror(errno));
      return FileSeal(key);
    }
    if (errno != EEXIST)
      key_error(path, std::string("cannot make the file-seal key: ") + std::strerror(errno));
    fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);  // another start made it
  }
  if (fd < 0)
    key_error(path, std::string("cannot open the file-seal key: ") + std::strerror(errno));
  struct stat st {};
  std::array<std::uint8_t, 16> key{};
  const bool ok = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_uid == ::geteuid() &&
                  (st.st_mode & 077) == 0 && st.st_size == static_cast<off_t>(key.size()) &&
                  ::read(fd, key.data(), key.size()) == static_cast<ssize_t>(key.size());
  ::close(fd);
  if (!ok) {
    key_error(path, "not a file-seal key of this user (16 bytes, mode 0600, owned by uid " +
                        std::to_string(::geteuid()) + "): remove it and the next start makes one");
  }
  return FileSeal(key);
}

std::string FileSeal::sealed(std::string_view image) const {
  std::string file(kSealBytes, '\0');
  file.append(image);
  seal_in_place(file);
  return file;
}

void FileSeal::seal_in_place(std::string& file) const {
  if (file.size() < kSealBytes) throw std::invalid_argument("seal_in_place: no room for the seal");
  const std::string_view image = std::string_view(file).substr(kSealBytes);
  const std::string line = std::string(kMagic) + hex(siphash24(key_, image)) + "\n";
  std::memset(file.data(), 0, kSealBytes);
  std::memcpy(file.data(), line.data(), line.size());
}

std::string FileSeal::why_not_sealed(std::string_view file) const {
  if (file.size() < kSealBytes || file.substr(0, kMagic.size()) != kMagic) {
    return "carries no seal of the daemon (not a run file it wrote, or from a version before "
           "seals)";
  }
  const std::string expected = hex(siphash24(key_, file.substr(kSealBytes)));
  if (file.substr(kMagic.size(), kHexDigits) != expected) {
    return "its seal does not hold: the file was changed after the daemon wrote it, or "
           "another daemon (another data folder's key) wrote it";
  }
  return {};
}

}  // namespace shake::control
