// OutputFile: one output of a run (an image, the elements, the report), which either appears
// complete or leaves what was there before.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "output/temporary_file.h"

namespace radiosity {

// A path that holds a regular file, a symlink or nothing is written to a TemporaryFile in its
// folder and renamed over the path once everything was written: a symlink there is replaced by
// the new file, and the file it pointed to is left as it was. A path that names anything else
// is written directly and never replaced: "-" and /dev/stdout (standard output), /dev/stderr,
// /dev/fd/N, and an existing FIFO, device or socket (also through a symlink).
class OutputFile {
 public:
  // Creates the temporary; throws std::runtime_error naming the path when it cannot.
  explicit OutputFile(std::string path);

  const std::string& path() const { return path_; }
  // Whether the data goes to a temporary renamed over the path, rather than directly.
  bool replaces_path() const { return temporary_ != nullptr; }
  bool writes_standard_output() const { return inherited_descriptor_ == 1; }
  // Throws std::runtime_error naming the path on failure (a full disk, a closed pipe).
  void write(std::string_view bytes);
  // Everything that can fail: a temporary's data synced to the disk and closed, a direct
  // output's data (held until now) written.
  void finish();
  // Renames a finished temporary over the path; nothing for a direct output.
  void replace();

 private:
  std::string path_;
  std::unique_ptr<TemporaryFile> temporary_;  // null for a direct output
  int inherited_descriptor_ = -1;             // "-", /dev/stdout, /dev/fd/N: that descriptor
  std::string pending_;                       // a direct output's data
};

// Finishes the temporaries, then the direct outputs (so that a failure leaves them unwritten
// where it can), and only when all of them succeeded renames the temporaries into place.
void commit_outputs(const std::vector<std::unique_ptr<OutputFile>>& files);

// One file alone: written, finished and renamed.
void commit_output(OutputFile& file);

}  // namespace radiosity
