#include "control/io/shuffle_deflate.hpp"

#include <zlib.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace shake::control {

namespace {

// Shuffled doubles: runs of equal bytes (zero lines, shared exponents) are what packs; Z_RLE
// finds them at half level 1's time, level 4 packs 4 % smaller at 2.4 times the time
// (a 12 MB state image: 40 ms, 73 ms, 95 ms).
constexpr int kLevel = 1;

std::string shuffle(std::string_view in, std::size_t k) {
  std::string out(in.size(), '\0');
  const std::size_t n = in.size() / k;
  for (std::size_t b = 0; b < k; ++b) {
    for (std::size_t i = 0; i < n; ++i) out[b * n + i] = in[i * k + b];
  }
  for (std::size_t i = n * k; i < in.size(); ++i) out[i] = in[i];
  return out;
}

std::string unshuffle(std::string_view in, std::size_t k) {
  std::string out(in.size(), '\0');
  const std::size_t n = in.size() / k;
  for (std::size_t b = 0; b < k; ++b) {
    for (std::size_t i = 0; i < n; ++i) out[i * k + b] = in[b * n + i];
  }
  for (std::size_t i = n * k; i < in.size(); ++i) out[i] = in[i];
  return out;
}

/// zlib counts in uInt: large inputs go through in pieces.
constexpr std::size_t kPiece = std::numeric_limits<uInt>::max() / 2;

}  // namespace

std::string shuffle_deflate(std::string_view raw, std::size_t element_size) {
  const std::string shuffled = shuffle(raw, element_size);
  z_stream z{};
  if (deflateInit2(&z, kLevel, Z_DEFLATED, 15, 8, Z_RLE) != Z_OK)
    throw std::runtime_error("zlib: deflateInit failed");
  std::string out(deflateBound(&z, static_cast<uLong>(shuffled.size())), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(shuffled.data()));
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  std::size_t in_left = shuffled.size(), out_left = out.size();
  int status = Z_OK;
  while (status == Z_OK) {
    const std::size_t in_now = std::min(in_left, kPiece), out_now = std::min(out_left, kPiece);
    z.avail_in = static_cast<uInt>(in_now);
    z.avail_out = static_cast<uInt>(out_now);
    status = deflate(&z, in_now == in_left ? Z_FINISH : Z_NO_FLUSH);
    in_left -= in_now - z.avail_in;
    out_left -= out_now - z.avail_out;
  }
  deflateEnd(&z);
  if (status != Z_STREAM_END) throw std::runtime_error("zlib: deflate failed");
  out.resize(out.size() - out_left);
  return out;
}

std::string inflate_unshuffle(std::string_view packed, std::size_t raw_size,
                              std::size_t element_size) {
  // The buffer grows with what inflates (deflate packs at most ~1000:1), never to an announced
  // size that a few damaged bytes could make a gigabyte.
  std::string shuffled(std::min(raw_size, 4 * packed.size() + 64), '\0');
  z_stream z{};
  if (inflateInit(&z) != Z_OK) throw std::runtime_error("zlib: inflateInit failed");
  std::size_t in_used = 0, out_used = 0;
  int status = Z_OK;
  while (status == Z_OK) {
    if (out_used == shuffled.size() && shuffled.size() < raw_size) {
      shuffled.resize(std::min(raw_size, 2 * shuffled.size()));
    }
    const std::size_t in_now = std::min(packed.size() - in_used, kPiece);
    const std::size_t out_now = std::min(shuffled.size() - out_used, kPiece);
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(packed.data() + in_used));
    z.next_out = reinterpret_cast<Bytef*>(shuffled.data() + out_used);
    z.avail_in = static_cast<uInt>(in_now);
    z.avail_out = static_cast<uInt>(out_now);
    status = inflate(&z, Z_NO_FLUSH);
    in_used += in_now - z.avail_in;
    out_used += out_now - z.avail_out;
    const bool stalled = in_now - z.avail_in == 0 && out_now - z.avail_out == 0;
    if (status == Z_BUF_ERROR || (status == Z_OK && stalled)) break;
  }
  const std::string why = z.msg != nullptr ? z.msg : "";
  inflateEnd(&z);
  if (status == Z_DATA_ERROR || status == Z_NEED_DICT) {
    throw std::runtime_error("corrupt compressed data (" + why + ")");
  }
  if (status != Z_STREAM_END) {
    throw std::runtime_error(out_used == raw_size
                                 ? "the compressed data holds more than the " +
                                       std::to_string(raw_size) + " bytes announced"
                                 : "the compressed data is truncated");
  }
  if (out_used != raw_size || in_used != packed.size()) {
    throw std::runtime_error("the compressed data holds " + std::to_string(out_used) + " bytes, " +
                             std::to_string(raw_size) + " announced" +
                             (in_used != packed.size() ? ", and data after its end" : ""));
  }
  return unshuffle(shuffled, element_size);
}

}  // namespace shake::control
