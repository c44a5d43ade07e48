// TemporaryFile: a new file beside an output, under a name nobody can guess or pre-empt, that
// is removed again if SIGINT, SIGTERM, SIGHUP or SIGPIPE stops the process before it is renamed
// into place.
#pragma once

#include <sys/types.h>

#include <string>

namespace radiosity {

class TemporaryFile {
 public:
  // Creates `.NAME.partial-XXXXXX` (six random characters) in the folder of `target`, with
  // O_CREAT | O_EXCL | O_NOFOLLOW, so an existing file or symlink of that name is never opened,
  // and gives it `mode`. Throws std::runtime_error naming `target`.
  TemporaryFile(const std::string& target, mode_t mode);
  // Removes the file unless it was renamed.
  ~TemporaryFile();
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;

  int descriptor() const { return descriptor_; }
  const std::string& path() const { return path_; }
  // Flushes the data to the disk and closes; throws naming `target` on failure.
  void sync_and_close();
  // Renames the closed file over `target` (a symlink there is replaced, not followed), after
  // checking that the name still holds the file this process made.
  void rename_to(const std::string& target);

 private:
  std::string target_;
  std::string path_;
  int descriptor_ = -1;
  dev_t device_ = 0;
  ino_t inode_ = 0;
  int slot_ = -1;  // in the registry the signal handler removes files from
};

}  // namespace radiosity
