// The RPC III header's fixed sizes (rpc3_loader.hpp describes the layout), shared by the reader
// and the writer.
#pragma once

#include <cstddef>

namespace shake::control::rpc3 {

inline constexpr std::size_t kBlockBytes = 512;   ///< a header block: four records
inline constexpr std::size_t kRecordBytes = 128;  ///< a keyword and its value
inline constexpr std::size_t kKeywordBytes = 32;
inline constexpr std::size_t kValueBytes = kRecordBytes - kKeywordBytes;

}  // namespace shake::control::rpc3
