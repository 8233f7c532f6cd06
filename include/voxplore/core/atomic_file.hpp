// Writing a file so that it is never seen half written: the bytes go to "<path>.tmp" beside
// it, are flushed, and the temporary file is renamed over `path` (rename is atomic on POSIX
// file systems). A write that fails (disk full, a killed process) leaves the previous file, or
// none, and no temporary file behind.
#pragma once

#include <functional>
#include <ostream>
#include <string>

namespace voxplore {

/// Calls `write` on a binary stream into "<path>.tmp", then renames it over `path`. Throws
/// Error naming `path` when the file cannot be opened, written or renamed (after removing the
/// temporary file); what `write` throws is passed on, also after removing it.
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

/// The same for bytes already in memory.
void writeFileAtomically(const std::string& path, const std::string& bytes);

}  // namespace voxplore
