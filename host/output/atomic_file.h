// AtomicFile: write to a temporary file beside the target, rename into place on commit.
#pragma once

#include <fstream>
#include <string>

namespace radiosity {

// Nothing appears at `path` unless commit() succeeds; a destroyed, uncommitted file is removed.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::string& path() const { return path_; }
  const std::string& temporary_path() const { return temporary_path_; }
  // A text stream on the temporary file (for writers that do not open the file themselves).
  std::ofstream& stream();
  // Flushes, closes and renames; throws std::runtime_error naming the file on failure.
  void commit();

 private:
  std::string path_;
  std::string temporary_path_;
  std::ofstream stream_;
  bool committed_ = false;
};

}  // namespace radiosity
