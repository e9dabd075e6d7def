// Private: reading an input file whole, without blocking and without reading more than a limit.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <string>

#include "cmfm/error.hpp"

namespace cmfm::detail {

/// What a file of this st_mode is, for messages: "a directory", "a FIFO (named pipe)", "a device",
/// "a socket" (or "not a regular file").
const char* kind_of(mode_t mode);

/// The contents of the regular file at `path`, read whole. A path that is not a regular file (a
/// directory, a FIFO, a device, a socket) is refused before anything is read from it: it is opened
/// with O_NONBLOCK and checked with fstat on the opened descriptor, so that a FIFO cannot block the
/// open and a path swapped between a check and the open cannot slip through. A file larger than
/// `max_bytes` is refused from its size, before any allocation. `what` names the file in messages
/// ("the model file", "the PSD file"). Throws InputError whose where() is "path:1:1".
std::string read_input_file(const std::string& path, std::size_t max_bytes, const std::string& what);

/// read_input_file, with its refusal as an InputFileError at path:1:1 (IoError passes as it is):
/// for loaders whose other errors are InputFileErrors too.
std::string read_input_text(const std::string& path, std::size_t max_bytes, const std::string& what);

/// Line and column (1-based) of byte offset `at` in text (lines end with '\n').
SourceLocation position_in(const std::string& text, std::size_t at, const std::string& file);

}  // namespace cmfm::detail
