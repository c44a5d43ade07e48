// Text encodings of scene files: UTF-8 with or without a byte-order mark, UTF-16 with one.
#pragma once

#include <string>

namespace radiosity {

// The file's text as UTF-8 without a byte-order mark (UTF-16 files, as some Windows tools
// write, are converted). Throws InputError at file:line when the bytes are not text: a NUL or
// another control character than tab, line feed, vertical tab, form feed and carriage return.
std::string decoded_text(const std::string& path, std::string bytes);

}  // namespace radiosity
