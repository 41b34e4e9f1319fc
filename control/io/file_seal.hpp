// A seal on the files the daemon writes and must trust when it reads them back: a keyed MAC
// (SipHash-2-4, 64 bits) of the file's bytes under a key only the daemon holds.
//
// Why: libhdf5 is not memory-safe on a forged file (a crafted global heap overruns a buffer in
// H5HG_read; tests/fuzz/campaign_folder/libhdf5/), and a campaign folder is written with the
// requesting operator's rights, so its files are theirs to replace. The daemon reads a run file
// back (`campaign --resume`, the last drive after a campaign) only when its seal holds, before
// libhdf5 sees a byte; a changed, foreign or corrupted file is refused, naming it. A forger
// would need the key or about 2^63 tries, each a `campaign --resume` request.
//
// The seal lives in the HDF5 user block (the 512 bytes before the superblock, which libhdf5,
// h5py and MATLAB skip): `shaketable-seal-v1 <16 hex digits>\n`, zero-padded, over the bytes
// after the block. The key is 16 random bytes in `<data_dir>/.file-seal-key` (mode 0600, the
// daemon's user): a folder resumed by the daemon that wrote it, or by any daemon with the
// same data folder, verifies.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace shake::control {

/// The user block's size: the seal's room, and where the HDF5 file proper begins.
inline constexpr std::size_t kSealBytes = 512;
/// How a sealed file begins (then the MAC in hex and a newline).
inline constexpr std::string_view kSealMagic = "shaketable-seal-v1 ";

/// SipHash-2-4 of `bytes` under the 128-bit `key` (Aumasson and Bernstein, 2012).
std::uint64_t siphash24(const std::array<std::uint8_t, 16>& key, std::string_view bytes);

class FileSeal {
 public:
  explicit FileSeal(const std::array<std::uint8_t, 16>& key) : key_(key) {}
  /// A key of this process only (tests, and programs that read back only what they wrote).
  static FileSeal random();
  /// The key in `path`, made (16 random bytes, mode 0600, O_EXCL) when there is none. Throws
  /// std::runtime_error naming the file when it cannot be made or read, or is not a key of
  /// this user that nobody else may read.
  static FileSeal load_or_create(const std::string& path);

  /// The file of `image` (an HDF5 file made with a kSealBytes user block, whose image, as
  /// H5Fget_file_image gives it, starts after the block): its seal block, then the image.
  [[nodiscard]] std::string sealed(std::string_view image) const;
  /// The same in place: `file` holds kSealBytes (any bytes) and then the image; its first
  /// kSealBytes become the seal block (no copy of a large image).
  void seal_in_place(std::string& file) const;
  /// Empty when `file` carries a seal of this key over the rest of it; else why not.
  [[nodiscard]] std::string why_not_sealed(std::string_view file) const;

 private:
  std::array<std::uint8_t, 16> key_;
};

}  // namespace shake::control
