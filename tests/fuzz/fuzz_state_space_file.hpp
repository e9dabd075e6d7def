// Shared by the state-space file fuzz targets: the readers take a path (the .mat reader needs a
// file), so every input is written to a file of this process first.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

namespace cmfm_fuzz {

// Writes `data` to a file named for this process in the temporary directory; returns its path.
inline std::string write_input(const std::uint8_t* data, std::size_t size, const std::string& extension) {
  static const std::string path = "/tmp/cmfm_fuzz_" + std::to_string(::getpid()) + extension;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace cmfm_fuzz
