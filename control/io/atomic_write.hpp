// Writing a file so that a crash leaves the old content or the new one, never a torn file,
// and never a temporary that lingers.
//
// The content goes to `<path>.tmp.<pid>` in the same folder (created new: O_EXCL, O_NOFOLLOW;
// whatever held that name is unlinked first, so a planted symlink redirects nothing and a
// leftover blocks nothing), is fsync'ed and renamed over
// `path`, and the folder is fsync'ed (the rename itself survives a power loss). A process
// killed between open and rename (kill -9, power loss) leaves its temporary behind; the next
// write of the same target, and the loaders that call remove_stale_temporaries(), delete
// every `<name>.tmp.<pid>` of that target whose process is gone (or is this one: a restarted
// daemon can get its old pid back). Nothing else is touched: other names, other targets, and
// the temporaries of a live process that is writing the same target.
#pragma once

#include <string>
#include <string_view>

namespace shake::control {

/// Writes `content` to `path` atomically; throws std::system_error naming the path.
void write_file_atomically(const std::string& path, std::string_view content);

/// Deletes the stale temporaries of `path` (see above); returns how many. Never throws.
int remove_stale_temporaries(const std::string& path) noexcept;

}  // namespace shake::control
