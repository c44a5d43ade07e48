// What nlohmann's parser does not bound or locate: nesting depth and numbers beyond double.
#include "scene/json_limits.h"

#include <cmath>
#include <cstdlib>

#include "util/input_error.h"

namespace radiosity {

namespace {

bool is_number_char(char c) {
  return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.' || c == 'e' || c == 'E';
}

}  // namespace

void check_json_limits(const std::string& path, const std::string& text, int max_depth) {
  int depth = 0;
  int line = 1;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
    } else if (c == '"') {
      // Skip the string, escapes included; a string left open is the parser's to report.
      for (++i; i < text.size() && text[i] != '"'; ++i) {
        if (text[i] == '\\') ++i;
        if (i < text.size() && text[i] == '\n') ++line;
      }
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) {
        throw InputError::at_line(path, line,
                                  "nested more than " + std::to_string(max_depth) + " levels deep");
      }
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      const size_t start = i;
      while (i + 1 < text.size() && is_number_char(text[i + 1])) ++i;
      const std::string number = text.substr(start, i - start + 1);
      if (std::isinf(std::strtod(number.c_str(), nullptr))) {
        throw InputError::at_line(path, line,
                                  "the number " + number + " is too large for a double");
      }
    }
  }
}

}  // namespace radiosity
