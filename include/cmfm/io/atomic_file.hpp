// cmfm/io/atomic_file.hpp: whole-or-nothing file output.
//
// One file: written to a unique temporary in the target's directory (".NAME.RANDOM.partial",
// created exclusively, never through a symlink), fsynced, renamed onto the target and the directory
// fsynced. Two runs writing the same file each have their own temporary: the result is wholly one
// of them. A symlink at the target is replaced by the new file, not written through.
//
// A set of files (a matrix export, a folder of curves): written into a sibling temporary directory
// ".NAME.RANDOM.partial" which is then swapped in for the target directory in one step
// (renameat2 RENAME_EXCHANGE; where the file system lacks it, two renames with a moment without
// the directory). The set carries a manifest, kManifestName, listing its files. An existing target
// directory is replaced only when it is empty or holds exactly the files of its manifest (an
// earlier cmfm export): cmfm never deletes a file it did not write.
//
// Errors: a target that is in the way (a directory where a file goes, a FIFO, a device, a socket,
// a directory holding other files, a parent that is not a directory) is InputError; a failed write,
// a full disk, a missing permission or a failed rename is IoError. Either way an old file or set is
// left intact and no temporary is left behind.
#pragma once

#include <functional>
#include <string>

namespace cmfm {

/// The manifest of a set of files written by write_directory_atomically: a comment line, then the
/// name of every file of the set, one a line.
inline constexpr const char* kManifestName = ".cmfm-manifest";

/// Writes `contents` to `path` atomically (see above).
void write_file_atomically(const std::string& path, const std::string& contents);

/// Throws InputError naming `where` (e.g. "--csv out.csv") if `path` exists and is not a regular
/// file or a symlink, or if its parent exists and is not a directory; nothing is created. For
/// checking an output before the computation that produces it.
void check_output_file(const std::string& path, const std::string& where);

/// Throws InputError naming `where` if `directory` exists and is not a directory (or a symlink to
/// one), or holds files that are not in its manifest; nothing is created.
void check_output_directory(const std::string& directory, const std::string& where);

/// Creates a temporary directory next to `directory` (its parents are created if missing), calls
/// `fill(temporary_directory)` to write the files of the set into it (regular files only), writes
/// the manifest and swaps the set in for `directory`; the set it replaces is deleted. If `fill`
/// throws, the temporary directory is deleted and the exception passed on.
void write_directory_atomically(const std::string& directory,
                                const std::function<void(const std::string&)>& fill);

}  // namespace cmfm
