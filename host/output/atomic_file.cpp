// AtomicFile: write to a temporary file beside the target, rename into place on commit.
#include "output/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace radiosity {

namespace {
// Keeps the extension last, since some writers (OpenImageIO) pick the format from it.
std::string temporary_name(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  const bool has_extension =
      dot != std::string::npos && (slash == std::string::npos || dot > slash);
  const std::string tag = ".partial-" + std::to_string(getpid());
  return has_extension ? path.substr(0, dot) + tag + path.substr(dot) : path + tag;
}
}  // namespace

AtomicFile::AtomicFile(std::string path)
    : path_(std::move(path)), temporary_path_(temporary_name(path_)) {}

AtomicFile::~AtomicFile() {
  if (stream_.is_open()) stream_.close();
  if (!committed_) std::remove(temporary_path_.c_str());
}

std::ofstream& AtomicFile::stream() {
  if (!stream_.is_open()) {
    stream_.open(temporary_path_, std::ios::out | std::ios::trunc);
    if (!stream_) {
      throw std::runtime_error(path_ + ": cannot write: " + std::strerror(errno));
    }
  }
  return stream_;
}

void AtomicFile::commit() {
  if (stream_.is_open()) {
    stream_.flush();
    const bool ok = static_cast<bool>(stream_);
    stream_.close();
    if (!ok) throw std::runtime_error(path_ + ": write failed");
  }
  if (std::rename(temporary_path_.c_str(), path_.c_str()) != 0) {
    throw std::runtime_error(path_ + ": cannot write: " + std::strerror(errno));
  }
  committed_ = true;
}

}  // namespace radiosity
