// Private: whole-or-nothing output of one file (a unique temporary and a rename) and of a set of
// files (a sibling temporary directory swapped in). The public side is cmfm/io/atomic_file.hpp.
#pragma once

#include <cerrno>
#include <cstdio>
#include <string>

#include "cmfm/io/atomic_file.hpp"

namespace cmfm::detail {

/// A new file next to its target, ".NAME.RANDOM.partial", created with O_CREAT | O_EXCL |
/// O_NOFOLLOW (so a planted file or symlink at that name is never opened, let alone written
/// through) and open as `stream`.
struct TemporaryFile {
  std::string path;
  std::FILE* stream = nullptr;
};

/// Creates the temporary for `target`. Throws InputError (a directory that does not exist or is not
/// one) or IoError (no permission, a full disk) naming the target.
TemporaryFile create_temporary_file(const std::string& target);

/// Flushes and fsyncs the temporary, checks that its name still holds the file that was created,
/// renames it onto `target` (rename(2) replaces a symlink at the target, it does not write through
/// it) and fsyncs the directory. On failure removes the temporary and throws IoError.
void commit_temporary_file(TemporaryFile& temporary, const std::string& target);

/// Closes and removes the temporary (after a failure).
void discard_temporary_file(TemporaryFile& temporary) noexcept;

/// Throws IoError "file 'target': could not be written: <errno text>".
[[noreturn]] void throw_write_error(const std::string& target, int error);

/// `write(temporary_path, stream)` writes the contents, to the stream or (matio, which opens files
/// itself) to the path of the already created temporary, and returns whether it succeeded; then
/// the temporary is committed onto `path`. An existing `path` that is not a regular file or a
/// symlink (a directory, a FIFO, a device, a socket) is refused with InputError before anything is
/// written. Any old file stays intact on failure and no temporary is left.
template <class Write>
void write_atomically(const std::string& path, Write&& write) {
  check_output_file(path, "file '" + path + "'");
  TemporaryFile temporary = create_temporary_file(path);
  bool written = false;
  try {
    errno = 0;
    written = write(temporary.path, temporary.stream);
  } catch (...) {
    discard_temporary_file(temporary);
    throw;
  }
  if (!written) {
    const int error = errno;
    discard_temporary_file(temporary);
    throw_write_error(path, error);
  }
  commit_temporary_file(temporary, path);
}

}  // namespace cmfm::detail
