// The page's files, compiled into the program (daemon/web/page/, embedded at build time by
// cmake/embed_files.cmake): the console serves them itself and needs no network.
#pragma once

#include <optional>
#include <string_view>

namespace shake::web {

struct Asset {
  std::string_view content_type;
  std::string_view body;
};

/// The asset at URL path `path` ("/" is index.html), or nullopt.
std::optional<Asset> find_asset(std::string_view path);

}  // namespace shake::web
