// Shared by cmfm and cmfm-control: JSON text that never throws, "-" for standard output, the checks
// of output paths before a computation, and the reports of the catch handlers at main.
#pragma once

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <new>
#include <string>

#include <nlohmann/json.hpp>

#include "cmfm/error.hpp"
#include "cmfm/io/atomic_file.hpp"

namespace cli {

constexpr int kExitIo = 3;

/// The JSON text of `value`. Text that is not valid UTF-8 (a file name, a label from a file) gets
/// U+FFFD in place of its bad bytes: nlohmann::json would otherwise throw type_error 316.
inline std::string json_text(const nlohmann::json& value, int indent = 2) {
  return value.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

/// "-" names standard output for the single-file outputs that are text (CSV, JSON).
inline bool is_standard_output(const std::string& path) {
  return path == "-";
}

/// Writes standard output and flushes it; a failed write (a full disk, a closed pipe), now or of
/// anything printed before (std::cout and printf share the stdout buffer), is IoError.
inline void write_standard_output(const std::string& contents) {
  std::cout.flush();
  const bool written = std::fwrite(contents.data(), 1, contents.size(), stdout) == contents.size();
  if (std::fflush(stdout) != 0 || !written || std::ferror(stdout) || !std::cout.good())
    throw cmfm::IoError("standard output", std::string("could not be written: ") + std::strerror(errno),
                        "check the disk or the pipe that standard output goes to");
}

/// Writes `contents` to `path` atomically, or to standard output for "-".
inline void write_output(const std::string& path, const std::string& contents) {
  if (is_standard_output(path))
    write_standard_output(contents);
  else
    cmfm::write_file_atomically(path, contents);
}

/// Refuses, before anything is computed, an output file `path` given with `option` that cannot be
/// written (a directory, a FIFO, a device in the way; a missing directory). "-" passes, unless the
/// command also prints a --json report (`json_report`) there.
inline void check_output(const std::string& option, const std::string& path, bool json_report = false) {
  if (is_standard_output(path) && json_report) {
    throw cmfm::InputError(option + " -", "and --json would both write to standard output",
                           "give " + option + " a file name, or leave out --json");
  }
  if (!is_standard_output(path))
    cmfm::check_output_file(path, option + " " + path);
}

/// At the end of main: a report that could not be written out is an I/O failure, not success.
inline void finish_standard_output() {
  write_standard_output("");
}

/// Prints an InputError that is about the command line (where() is "--option VALUE") or about an
/// output path (where() is "file '...'" or "directory '...'") and returns true: these have no
/// position in an input file. Returns false for any other error, which the caller places.
inline bool print_command_line_error(const cmfm::InputError& error) {
  const std::string& where = error.where();
  if (where.rfind('-', 0) == 0) {
    std::fprintf(stderr, "error: %s: %s. %s\n", where.c_str(), error.problem().c_str(), error.fix().c_str());
    return true;
  }
  if (where.rfind("file '", 0) == 0 || where.rfind("directory '", 0) == 0) {
    std::fprintf(stderr, "%s: error: %s. %s\n", where.c_str(), error.problem().c_str(), error.fix().c_str());
    return true;
  }
  return false;
}

/// A file that could not be read or written for a reason other than its content: exit status 3.
inline int report_io_error(const cmfm::IoError& error) {
  std::fprintf(stderr, "%s: error: %s. %s\n", error.where().c_str(), error.problem().c_str(),
               error.fix().c_str());
  return kExitIo;
}

/// For `catch (...)` at the outside of main: any exception that is not cmfm's own (out of memory,
/// an exception of a library) becomes a message and exit status 1, never an abort.
inline int report_unexpected_exception(const char* program) noexcept {
  try {
    throw;
  } catch (const cmfm::IoError& error) {
    return report_io_error(error);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr,
                 "%s: error: out of memory. give a smaller problem or run where more memory is free\n",
                 program);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "%s: internal error: %s. please report it with the command that caused it\n",
                 program, error.what());
  } catch (...) {
    std::fprintf(stderr, "%s: internal error: an unknown exception. please report it with the command\n",
                 program);
  }
  return 1;
}

/// The body of both programs' main: `run(argc, argv)` with everything caught (above), and SIGPIPE
/// ignored, so that a closed pipe (cmfm frf ... --csv - | head) is a failed write, reported as an
/// I/O error (exit 3), not a silent death by the signal.
inline int run_main(const char* program, int (*run)(int, char**), int argc, char** argv) {
  std::signal(SIGPIPE, SIG_IGN);
  try {
    return run(argc, argv);
  } catch (...) {
    return report_unexpected_exception(program);
  }
}

}  // namespace cli
