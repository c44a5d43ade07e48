// Reading a scene's text files whole, with the errors users see for a missing or bad path.
#include "scene/text_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "util/input_error.h"

namespace radiosity {

namespace {

std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "is a directory, not a file";
  if (S_ISFIFO(mode)) return "is a FIFO (named pipe), not a regular file";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "is a device, not a regular file";
  if (S_ISSOCK(mode)) return "is a socket, not a regular file";
  return "is not a regular file";
}

void require_regular_file(const std::string& path, const struct stat& info, std::size_t max_bytes) {
  if (!S_ISREG(info.st_mode)) throw InputError(path, kind_of(info.st_mode));
  if (static_cast<unsigned long long>(info.st_size) > max_bytes) {
    throw InputError(path, "is " + std::to_string(info.st_size) + " bytes, more than the " +
                               std::to_string(max_bytes) + " a scene file may have");
  }
}

// Closes the descriptor however the read ends.
struct Descriptor {
  int fd;
  ~Descriptor() { ::close(fd); }
};

}  // namespace

std::string read_text_file(const std::string& path, std::size_t max_bytes) {
  // stat first, so that a FIFO is refused before an open that would wait for a writer;
  // O_NONBLOCK and fstat after opening, in case the path was swapped in between.
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    throw InputError(path, std::string("cannot open file: ") + std::strerror(errno));
  }
  require_regular_file(path, info, max_bytes);
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw InputError(path, std::string("cannot open file: ") + std::strerror(errno));
  const Descriptor descriptor{fd};
  if (::fstat(fd, &info) != 0) {
    throw InputError(path, std::string("cannot read file: ") + std::strerror(errno));
  }
  require_regular_file(path, info, max_bytes);

  // One byte more than stat promised shows a file that grows while it is read.
  std::string text(static_cast<std::size_t>(info.st_size) + 1, '\0');
  std::size_t filled = 0;
  for (;;) {
    if (filled == text.size()) {
      if (text.size() > max_bytes) throw InputError(path, "grew past the size limit while read");
      text.resize(std::min(max_bytes + 1, 2 * text.size()));
    }
    const ssize_t got = ::read(fd, text.data() + filled, text.size() - filled);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw InputError(path, std::string("cannot read file: ") + std::strerror(errno));
    if (got == 0) break;
    filled += static_cast<std::size_t>(got);
  }
  text.resize(filled);
  return text;
}

}  // namespace radiosity
