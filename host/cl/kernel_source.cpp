// Kernel sources: embedded at build time, or read from RADIOSITY_KERNEL_DIR for quick edits; a
// program is its file with the files it includes written in, each once.
#include "cl/kernel_source.h"

#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "embedded_sources.h"

namespace radiosity {

namespace {

// `#include "folder/name"` on a line of its own: the file is looked up by its name alone.
const std::regex& include_line() {
  static const std::regex line(R"re(^\s*#\s*include\s+"(?:[^"]*/)?([^"/]+)"\s*$)re");
  return line;
}

// Appends `name` to `out` with each of its includes written in where it stands, unless
// `written` holds it already; #line directives keep the compiler's messages on the file's own
// lines.
void write_in(const std::string& name, std::set<std::string>& written, std::string& out) {
  if (!written.insert(name).second) return;
  std::istringstream text(kernel_file(name));
  std::string line;
  int number = 0;
  out += "#line 1 \"" + name + "\"\n";
  while (std::getline(text, line)) {
    ++number;
    std::smatch match;
    if (!std::regex_match(line, match, include_line())) {
      out += line + "\n";
      continue;
    }
    try {
      write_in(match[1].str(), written, out);
    } catch (const std::logic_error& e) {
      throw std::logic_error(name + ":" + std::to_string(number) + ": " + e.what());
    }
    out += "#line " + std::to_string(number + 1) + " \"" + name + "\"\n";
  }
}

}  // namespace

std::string kernel_file(const std::string& name) {
  const char* directory = std::getenv(kKernelDirectoryVariable);
  if (directory && *directory) {
    std::ifstream in(std::string(directory) + "/" + name);
    if (in) {
      std::ostringstream text;
      text << in.rdbuf();
      return text.str();
    }
  }
  for (const EmbeddedSource& source : kEmbeddedSources) {
    if (name == source.name) return source.text;
  }
  throw std::logic_error("no embedded kernel source named " + name);
}

std::string program_source(const std::string& kernel_file_name) {
  std::set<std::string> written;
  std::string source;
  write_in(kernel_file_name, written, source);
  return source;
}

}  // namespace radiosity
