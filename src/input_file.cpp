#include "input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "cmfm/error.hpp"

namespace cmfm::detail {

namespace {

// Closes the descriptor on every path out of read_input_file.
class Descriptor {
 public:
  explicit Descriptor(int fd) : fd_(fd) {}
  Descriptor(const Descriptor&) = delete;
  Descriptor& operator=(const Descriptor&) = delete;
  ~Descriptor() {
    if (fd_ >= 0)
      ::close(fd_);
  }
  int get() const { return fd_; }

 private:
  int fd_;
};

}  // namespace

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode))
    return "a directory";
  if (S_ISFIFO(mode))
    return "a FIFO (named pipe)";
  if (S_ISCHR(mode) || S_ISBLK(mode))
    return "a device";
  if (S_ISSOCK(mode))
    return "a socket";
  return "not a regular file";
}

std::string read_input_file(const std::string& path, std::size_t max_bytes, const std::string& what) {
  const std::string where = path + ":1:1";
  if (path.find('\0') != std::string::npos)
    throw InputError(where, "the path of " + what + " contains a NUL byte", "give the path without it");
  const Descriptor file(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY));
  if (file.get() < 0) {
    const int error = errno;
    throw InputError(where, "cannot read " + what + ": " + std::strerror(error),
                     error == ENOENT ? "check the path" : "check the path and the permissions");
  }
  struct stat status {};
  if (::fstat(file.get(), &status) != 0)
    throw InputError(where, "cannot read " + what + ": " + std::strerror(errno), "check the path");
  if (!S_ISREG(status.st_mode)) {
    throw InputError(where,
                     "cannot read " + what + ": it is " + kind_of(status.st_mode) + ", not a regular file",
                     "give the path of a file");
  }
  const auto size = static_cast<std::size_t>(status.st_size);
  if (size > max_bytes) {
    throw InputError(where,
                     what + " is " + std::to_string(size) + " bytes, more than the limit of " +
                         std::to_string(max_bytes) + " bytes",
                     "give a smaller file");
  }
  std::string text(size, '\0');
  std::size_t done = 0;
  while (done < size) {
    const ssize_t got = ::read(file.get(), text.data() + done, size - done);
    if (got < 0 && errno == EINTR)
      continue;
    if (got < 0)
      throw IoError(where, "cannot read " + what + ": " + std::strerror(errno),
                    "check the file and the disk");
    if (got == 0)
      break;  // shrank while read: what is there is the file now
    done += static_cast<std::size_t>(got);
  }
  text.resize(done);
  return text;
}

std::string read_input_text(const std::string& path, std::size_t max_bytes, const std::string& what) {
  try {
    return read_input_file(path, max_bytes, what);
  } catch (const IoError&) {
    throw;
  } catch (const InputError& error) {
    throw InputFileError({path, 1, 1}, error.problem(), error.fix());
  }
}

SourceLocation position_in(const std::string& text, std::size_t at, const std::string& file) {
  int line = 1, column = 1;
  for (std::size_t k = 0; k < at && k < text.size(); ++k) {
    if (text[k] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {file, line, column};
}

}  // namespace cmfm::detail
