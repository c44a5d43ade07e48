// InputError: bad input from a user's file or flag; the command line turns it into exit code 2.
#pragma once

#include <stdexcept>
#include <string>

namespace radiosity {

class InputError : public std::runtime_error {
 public:
  // `where` is "file" or "file:line"; `what` says what is wrong and what is allowed.
  InputError(const std::string& where, const std::string& what)
      : std::runtime_error(where.empty() ? what : where + ": " + what) {}

  static InputError at_line(const std::string& file, int line, const std::string& what) {
    return InputError(line > 0 ? file + ":" + std::to_string(line) : file, what);
  }
};

}  // namespace radiosity
