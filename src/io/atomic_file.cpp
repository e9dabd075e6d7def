#include "atomic_write.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <system_error>
#include <vector>

#include "../input_file.hpp"
#include "cmfm/error.hpp"

namespace cmfm {

namespace fs = std::filesystem;

namespace detail {

namespace {

constexpr const char* kWriteFix = "check that the directory is writable and that the disk is not full";
constexpr std::size_t kManifestMaxBytes = 1 << 20;

// An errno that says the path itself is wrong (bad input), not that the disk or the permissions
// failed (an I/O error).
bool is_bad_path(int error) {
  return error == ENOENT || error == ENOTDIR || error == EISDIR || error == ELOOP || error == ENAMETOOLONG ||
         error == EEXIST || error == ENOTEMPTY;
}

[[noreturn]] void throw_path_error(const std::string& where, const std::string& what, int error) {
  const std::string problem = what + ": " + std::strerror(error);
  if (is_bad_path(error))
    throw InputError(where, problem,
                     "check that the directory exists (or can be created) and that nothing is in the way");
  throw IoError(where, problem, kWriteFix);
}

// ".NAME.RANDOM.partial" next to `target`: 64 random bits, so that no other run (and no one
// planting a file in advance) can know it; the caller creates it exclusively and retries on EEXIST.
// The name is cut to stay under NAME_MAX (255).
std::string temporary_name(const fs::path& target) {
  thread_local std::mt19937_64 generator(
      std::random_device{}() ^ (static_cast<std::uint64_t>(::getpid()) << 32) ^
      static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()));
  char random[17];
  std::snprintf(random, sizeof random, "%016llx", static_cast<unsigned long long>(generator()));
  const std::string base = target.filename().string().substr(0, 200);
  return (target.parent_path() / ("." + base + "." + random + ".partial")).string();
}

std::string directory_of(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

// fsync of a directory makes a rename in it durable. Some file systems refuse it (EINVAL): then
// there is nothing more to do.
int sync_directory(const std::string& directory) {
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0)
    return errno;
  const int error = ::fsync(fd) == 0 || errno == EINVAL ? 0 : errno;
  ::close(fd);
  return error;
}

void sync_directory_or_throw(const std::string& directory, const std::string& where) {
  if (const int error = sync_directory(directory))
    throw IoError(where,
                  std::string("was written but its directory could not be synced: ") + std::strerror(error),
                  kWriteFix);
}

std::string regular_file_kind(mode_t mode) {
  return S_ISREG(mode) ? std::string("a regular file") : std::string(kind_of(mode));
}

// The names listed in the manifest of `directory`; none when it has no manifest (or one cmfm cannot
// read, which it then treats as none: nothing there is known to be cmfm's).
std::optional<std::set<std::string>> manifest_names(const fs::path& directory) {
  std::string text;
  try {
    text = read_input_file((directory / kManifestName).string(), kManifestMaxBytes, "the manifest");
  } catch (const Error&) {
    return std::nullopt;
  }
  std::set<std::string> names;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    // Only plain names count: a manifest naming "../x" must not make cmfm delete outside the set.
    if (!line.empty() && line[0] != '#' && line.find('/') == std::string::npos && line != "." && line != "..")
      names.insert(line);
  }
  return names;
}

// The entries of `directory` that are not its manifest or regular files listed in it.
std::vector<std::string> foreign_entries(const fs::path& directory, const std::string& where) {
  std::error_code error;
  fs::directory_iterator entries(directory, error);
  if (error)
    throw_path_error(where, "cannot be listed", error.value());
  const auto listed = manifest_names(directory);
  std::vector<std::string> foreign;
  for (const fs::directory_entry& entry : entries) {
    const std::string name = entry.path().filename().string();
    if (listed && name == kManifestName)
      continue;
    if (!listed || listed->count(name) == 0 || entry.is_symlink(error) || !entry.is_regular_file(error))
      foreign.push_back(name);
  }
  std::sort(foreign.begin(), foreign.end());
  return foreign;
}

// Deletes a set that was swapped out: its manifest's files, the manifest, then the directory. A
// file that is not in the manifest (put there while the set was being replaced) keeps the
// directory, under its temporary name, rather than being deleted.
void remove_replaced_set(const fs::path& directory) {
  if (const auto listed = manifest_names(directory)) {
    for (const std::string& name : *listed)
      ::unlink((directory / name).c_str());
  }
  ::unlink((directory / kManifestName).c_str());
  ::rmdir(directory.c_str());
}

// `directory` as an absolute path without a trailing separator, through a symlink to a directory
// (the set replaces the directory the link points to, not the link).
fs::path resolved_directory(const std::string& directory) {
  fs::path path = fs::absolute(fs::path(directory)).lexically_normal();
  if (path.filename().empty() && path.has_parent_path() && path != path.root_path())
    path = path.parent_path();
  std::error_code error;
  if (fs::is_symlink(path, error)) {
    const fs::path target = fs::canonical(path, error);
    if (!error)
      return target;
  }
  return path;
}

void write_manifest(const fs::path& directory) {
  std::vector<std::string> names;
  std::error_code error;
  for (const fs::directory_entry& entry : fs::directory_iterator(directory, error))
    names.push_back(entry.path().filename().string());
  if (error)
    throw_path_error("directory '" + directory.string() + "'", "cannot be listed", error.value());
  std::sort(names.begin(), names.end());
  std::string text =
      "# cmfm: the files of this set; cmfm replaces this directory only while it holds no other file\n";
  for (const std::string& name : names)
    text += name + "\n";
  write_file_atomically((directory / kManifestName).string(), text);
}

}  // namespace

[[noreturn]] void throw_write_error(const std::string& target, int error) {
  throw IoError("file '" + target + "'",
                std::string("could not be written") + (error ? std::string(": ") + std::strerror(error) : ""),
                kWriteFix);
}

TemporaryFile create_temporary_file(const std::string& target) {
  const std::string where = "file '" + target + "'";
  int fd = -1;
  std::string name;
  // EEXIST means a name taken by chance (or planted): draw another. Ten in a row is not chance.
  for (int attempt = 0; attempt < 10 && fd < 0; ++attempt) {
    name = temporary_name(fs::path(target));
    fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST)
      throw_path_error(where, "could not be written", errno);
  }
  if (fd < 0)
    throw IoError(where, "could not be written: no unused temporary name in its directory", kWriteFix);
  // A replaced file keeps its permissions; a new one gets 0666 less the umask (from open).
  struct stat old {};
  if (::stat(target.c_str(), &old) == 0 && S_ISREG(old.st_mode))
    ::fchmod(fd, old.st_mode & 07777);
  std::FILE* stream = ::fdopen(fd, "wb");
  if (!stream) {
    const int error = errno;
    ::close(fd);
    ::unlink(name.c_str());
    throw_write_error(target, error);
  }
  return {name, stream};
}

void discard_temporary_file(TemporaryFile& temporary) noexcept {
  if (temporary.stream)
    std::fclose(temporary.stream);
  temporary.stream = nullptr;
  ::unlink(temporary.path.c_str());
}

void commit_temporary_file(TemporaryFile& temporary, const std::string& target) {
  int error = 0;
  if (std::fflush(temporary.stream) != 0 || ::fsync(::fileno(temporary.stream)) != 0)
    error = errno;
  // The name must still hold the file created exclusively (matio reopens it by name).
  struct stat opened {
  }, named{};
  const bool same = ::fstat(::fileno(temporary.stream), &opened) == 0 &&
                    ::lstat(temporary.path.c_str(), &named) == 0 && S_ISREG(named.st_mode) &&
                    opened.st_dev == named.st_dev && opened.st_ino == named.st_ino;
  if (std::fclose(temporary.stream) != 0 && !error)
    error = errno;
  temporary.stream = nullptr;
  if (!same && !error) {
    // Not ours any more: leave that name alone.
    throw IoError(
        "file '" + target + "'",
        "could not be written: its temporary " + temporary.path + " was replaced while it was written",
        "check what else writes into that directory");
  }
  if (error) {
    ::unlink(temporary.path.c_str());
    throw_write_error(target, error);
  }
  if (std::rename(temporary.path.c_str(), target.c_str()) != 0) {
    error = errno;
    ::unlink(temporary.path.c_str());
    throw_path_error("file '" + target + "'", "could not be replaced", error);
  }
  sync_directory_or_throw(directory_of(target), "file '" + target + "'");
}

}  // namespace detail

void write_file_atomically(const std::string& path, const std::string& contents) {
  detail::write_atomically(path, [&](const std::string&, std::FILE* out) {
    return std::fwrite(contents.data(), 1, contents.size(), out) == contents.size();
  });
}

void check_output_file(const std::string& path, const std::string& where) {
  if (path.empty())
    throw InputError(where, "is an empty file name", "give the path of the file to write");
  struct stat status {};
  if (::lstat(path.c_str(), &status) == 0) {
    if (S_ISREG(status.st_mode) || S_ISLNK(status.st_mode))
      return;
    throw InputError(
        where,
        "could not be written: it is " + detail::regular_file_kind(status.st_mode) +
            ", not a regular file, and cmfm does not replace it",
        S_ISDIR(status.st_mode) ? "give a file name, not a directory" : "give the path of a regular file");
  }
  if (errno != ENOENT)
    detail::throw_path_error(where, "could not be written", errno);
  const std::string directory = detail::directory_of(path);
  if (::stat(directory.c_str(), &status) != 0) {
    detail::throw_path_error(where, "could not be written: its directory " + directory + " is not there",
                             errno);
  }
  if (!S_ISDIR(status.st_mode)) {
    throw InputError(where, "could not be written: " + directory + " is not a directory",
                     "check that the directory exists");
  }
}

void check_output_directory(const std::string& directory, const std::string& where) {
  if (directory.empty())
    throw InputError(where, "is an empty directory name", "give the directory to write");
  // "-" is standard output for the file options; a set of files cannot go there.
  if (directory == "-")
    throw InputError(where, "is standard output, which cannot hold a set of files", "give a directory name");
  struct stat status {};
  if (::stat(directory.c_str(), &status) != 0) {
    const int stat_error = errno;
    struct stat link {};
    // A dangling symbolic link cannot be replaced by the new set (found only after the whole
    // computation otherwise).
    if (stat_error == ENOENT && ::lstat(directory.c_str(), &link) == 0 && S_ISLNK(link.st_mode)) {
      throw InputError(where, "is a symbolic link to a missing target",
                       "give a new directory name, or create the link's target directory");
    }
    if (stat_error == ENOENT)
      return;  // created when the set is written
    detail::throw_path_error(where, "could not be created", stat_error);
  }
  if (!S_ISDIR(status.st_mode)) {
    throw InputError(
        where,
        "could not be created: it is " + detail::regular_file_kind(status.st_mode) + ", not a directory",
        "give the name of a new or empty directory, or of an earlier cmfm export");
  }
  const std::vector<std::string> foreign = detail::foreign_entries(directory, where);
  if (foreign.empty())
    return;
  std::string names;
  for (std::size_t i = 0; i < foreign.size() && i < 5; ++i)
    names += (i ? ", " : "") + foreign[i];
  if (foreign.size() > 5)
    names += " and " + std::to_string(foreign.size() - 5) + " more";
  throw InputError(where,
                   "could not be written: it holds files that cmfm did not write (" + names +
                       "); cmfm replaces a directory only when it is empty or holds exactly an earlier "
                       "cmfm export (listed in its " +
                       kManifestName + ")",
                   "give a new or empty directory, or move those files away");
}

void write_directory_atomically(const std::string& directory,
                                const std::function<void(const std::string&)>& fill) {
  const std::string where = "directory '" + directory + "'";
  check_output_directory(directory, where);
  const fs::path target = detail::resolved_directory(directory);
  std::error_code error;
  fs::create_directories(target.parent_path(), error);
  if (error)
    detail::throw_path_error(where, "could not be created", error.value());
  std::string temporary;
  for (int attempt = 0; attempt < 10 && temporary.empty(); ++attempt) {
    const std::string name = detail::temporary_name(target);
    if (::mkdir(name.c_str(), 0777) == 0)
      temporary = name;
    else if (errno != EEXIST)
      detail::throw_path_error(where, "could not be created", errno);
  }
  if (temporary.empty())
    throw IoError(where, "could not be created: no unused temporary name next to it", detail::kWriteFix);
  struct stat old {};
  if (::stat(target.c_str(), &old) == 0 && S_ISDIR(old.st_mode))
    ::chmod(temporary.c_str(), old.st_mode & 07777);
  try {
    fill(temporary);
    detail::write_manifest(temporary);
  } catch (...) {
    fs::remove_all(temporary, error);
    throw;
  }
  // A target that does not exist (or is an empty directory) is replaced by a plain rename. One that
  // holds files must be an earlier export, checked again now that another run may have written it,
  // and is exchanged with the new set in one step; the old set, now under the temporary name, is
  // deleted.
  for (int attempt = 0;; ++attempt) {
    if (std::rename(temporary.c_str(), target.c_str()) == 0)
      break;
    int failure = errno;
    if (failure == ENOTEMPTY || failure == EEXIST) {
      try {
        check_output_directory(target.string(), where);
      } catch (...) {
        fs::remove_all(temporary, error);
        throw;
      }
      if (::renameat2(AT_FDCWD, temporary.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) == 0) {
        detail::remove_replaced_set(temporary);
        break;
      }
      failure = errno;
      if (failure == EINVAL || failure == ENOSYS) {
        // No RENAME_EXCHANGE on this file system: move the old set aside, then the new one in.
        const std::string aside = detail::temporary_name(target);
        if (std::rename(target.c_str(), aside.c_str()) == 0) {
          if (std::rename(temporary.c_str(), target.c_str()) == 0) {
            detail::remove_replaced_set(aside);
            break;
          }
          failure = errno;
          std::rename(aside.c_str(), target.c_str());
        } else {
          failure = errno;
        }
      }
    }
    // ENOENT: the target went away between the two calls; try the plain rename again.
    if (failure != ENOENT || attempt >= 3) {
      fs::remove_all(temporary, error);
      detail::throw_path_error(where, "could not be replaced", failure);
    }
  }
  detail::sync_directory_or_throw(target.parent_path().string(), where);
}

}  // namespace cmfm
