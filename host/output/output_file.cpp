// OutputFile: one output of a run (an image, the elements, the report), which either appears
// complete or leaves what was there before.
#include "output/output_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <optional>
#include <stdexcept>

namespace radiosity {

namespace {

std::runtime_error write_error(const std::string& path, int error) {
  return std::runtime_error(path + ": cannot write: " + std::strerror(error));
}

// The open descriptor a path stands for, as a shell redirection takes it: "-" and /dev/stdout
// are 1, /dev/stderr 2, /dev/fd/N and /proc/self/fd/N are N. Written where it stands, not
// reopened, so that output redirected to a file is not written over from its start.
std::optional<int> named_descriptor(const std::string& path) {
  if (path == "-" || path == "/dev/stdout") return 1;
  if (path == "/dev/stderr") return 2;
  for (const std::string prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    const std::string number =
        path.substr(0, prefix.size()) == prefix ? path.substr(prefix.size()) : std::string();
    if (!number.empty() && number.size() <= 9 &&
        std::all_of(number.begin(), number.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      return std::stoi(number);
    }
  }
  return std::nullopt;
}

// The permissions a new file gets: those of the file it replaces, else 0666 less the umask
// (from /proc, since umask() cannot read it without setting it under the other threads).
mode_t new_file_mode(const struct stat* replaced) {
  if (replaced) return replaced->st_mode & 0777;
  std::ifstream status("/proc/self/status");
  mode_t mask = 022;
  for (std::string key; status >> key;) {
    if (key == "Umask:") {
      std::string octal;
      status >> octal;
      mask = static_cast<mode_t>(std::strtoul(octal.c_str(), nullptr, 8));
      break;
    }
  }
  return 0666 & ~mask;
}

void write_all(int descriptor, std::string_view bytes, const std::string& path) {
  while (!bytes.empty()) {
    const ssize_t written = ::write(descriptor, bytes.data(), bytes.size());
    if (written < 0 && errno == EINTR) continue;
    if (written <= 0) throw write_error(path, written < 0 ? errno : EIO);
    bytes.remove_prefix(static_cast<size_t>(written));
  }
}

}  // namespace

OutputFile::OutputFile(std::string path) : path_(std::move(path)) {
  if (const std::optional<int> descriptor = named_descriptor(path_)) {
    inherited_descriptor_ = *descriptor;
    return;
  }
  struct stat target {};
  const bool exists = stat(path_.c_str(), &target) == 0;
  if (exists && !S_ISREG(target.st_mode)) return;  // a FIFO, a device: written directly
  temporary_ = std::make_unique<TemporaryFile>(path_, new_file_mode(exists ? &target : nullptr));
}

void OutputFile::write(std::string_view bytes) {
  if (temporary_) {
    write_all(temporary_->descriptor(), bytes, path_);
  } else {
    pending_.append(bytes);
  }
}

void OutputFile::finish() {
  if (temporary_) {
    temporary_->sync_and_close();
    return;
  }
  if (inherited_descriptor_ >= 0) {
    if (inherited_descriptor_ == 1) std::fflush(stdout);
    write_all(inherited_descriptor_, pending_, path_);
    return;
  }
  // No O_CREAT: what is opened is the special file found when this output was made.
  const int descriptor = open(path_.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
  if (descriptor < 0) throw write_error(path_, errno);
  struct stat opened {};
  if (fstat(descriptor, &opened) != 0 || S_ISREG(opened.st_mode)) {
    close(descriptor);
    throw std::runtime_error(path_ + ": cannot write: it was replaced by a regular file");
  }
  try {
    write_all(descriptor, pending_, path_);
  } catch (...) {
    close(descriptor);
    throw;
  }
  if (close(descriptor) != 0) throw write_error(path_, errno);
}

void OutputFile::replace() {
  if (temporary_) temporary_->rename_to(path_);
}

void commit_outputs(const std::vector<std::unique_ptr<OutputFile>>& files) {
  for (const auto& file : files) {
    if (file->replaces_path()) file->finish();
  }
  for (const auto& file : files) {
    if (!file->replaces_path()) file->finish();
  }
  for (const auto& file : files) file->replace();
}

void commit_output(OutputFile& file) {
  file.finish();
  file.replace();
}

}  // namespace radiosity
