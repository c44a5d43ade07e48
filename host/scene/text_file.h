// Reading a scene's text files whole, with the errors users see for a missing or bad path.
#pragma once

#include <cstddef>
#include <string>

namespace radiosity {

// Largest files read, so that a mistaken path or a hostile file is refused rather than
// exhausting memory.
constexpr std::size_t kMaxObjBytes = std::size_t(1) << 30;
constexpr std::size_t kMaxMtlBytes = std::size_t(64) << 20;
constexpr std::size_t kMaxJsonBytes = std::size_t(16) << 20;

// The file's bytes; throws InputError naming the path when it is not a regular file (a folder,
// a device such as /dev/zero, a FIFO), is larger than `max_bytes`, cannot be opened or read.
std::string read_text_file(const std::string& path, std::size_t max_bytes);

}  // namespace radiosity
