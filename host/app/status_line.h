// StatusLine: one self-overwriting progress line on stderr, only when stderr is a terminal.
#pragma once

#include <chrono>
#include <mutex>
#include <string>

namespace radiosity {

class StatusLine {
 public:
  explicit StatusLine(bool enabled);
  ~StatusLine();
  // Thread-safe; shows at most ten updates a second.
  void show(const std::string& text);
  void clear();

 private:
  bool enabled_;
  bool shown_ = false;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace radiosity
