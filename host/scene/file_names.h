// File names in scene files: extensions, and names written relative to the file naming them.
#pragma once

#include <cctype>
#include <string>

namespace radiosity {

// ".obj" for "Model.OBJ"; "" where the last path component has no dot.
inline std::string lowercase_extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// A name as written in `file`: absolute, or relative to the file's folder.
inline std::string beside(const std::string& file, const std::string& name) {
  if (!name.empty() && name[0] == '/') return name;
  const auto slash = file.find_last_of('/');
  return (slash == std::string::npos ? std::string() : file.substr(0, slash + 1)) + name;
}

}  // namespace radiosity
