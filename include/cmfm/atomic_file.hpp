// cmfm/atomic_file.hpp: whole-or-nothing file output.
#pragma once

#include <string>

namespace cmfm {

/// Writes `contents` to `path` through a temporary file in the same directory ("path.partial")
/// that is renamed into place once it is complete, so that a failed write (a full disk, a
/// missing directory) leaves no partial file and an old file intact. Throws InputError naming
/// the path.
void write_file_atomically(const std::string& path, const std::string& contents);

}  // namespace cmfm
