// Private: whole-or-nothing file output through "path.partial" and a rename.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>

#include "cmfm/error.hpp"

namespace cmfm::detail {

/// `write(temporary)` returns whether it succeeded; then the temporary is renamed onto path.
/// Throws InputError naming the path on failure, leaving no temporary and any old file intact.
template <class Write>
void write_atomically(const std::string& path, Write&& write) {
  const std::string temporary = path + ".partial";
  bool ok = false;
  try {
    ok = write(temporary);
  } catch (...) {
    std::remove(temporary.c_str());
    throw;
  }
  std::error_code error;
  if (ok)
    std::filesystem::rename(temporary, path, error);
  if (!ok || error) {
    std::remove(temporary.c_str());
    throw InputError("file '" + path + "'",
                     "could not be written" + (error ? ": " + error.message() : std::string()),
                     "check that the directory exists and is writable and that the disk is not full");
  }
}

/// Creates `directory` and its parents if missing; InputError naming it otherwise.
inline void create_directory(const std::string& directory) {
  std::error_code error;
  std::filesystem::create_directories(directory, error);
  if (error) {
    throw InputError("directory '" + directory + "'", "could not be created: " + error.message(),
                     "give a writable directory");
  }
}

}  // namespace cmfm::detail
