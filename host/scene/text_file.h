// Reading a scene's text files whole, with the errors users see for a missing or bad path.
#pragma once

#include <string>

namespace radiosity {

// The file's bytes; throws InputError naming the path when it is a folder, cannot be opened or
// cannot be read.
std::string read_text_file(const std::string& path);

}  // namespace radiosity
