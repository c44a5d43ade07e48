// What the OBJ and MTL parsers share: the file they fill, the record's line and its numbers.
#pragma once

#include <string>
#include <string_view>
#include <utility>

#include "scene/input_warnings.h"
#include "scene/text_number.h"

namespace radiosity {

// The base of a parser for parse_records (text_records.h) that fills a File (ObjFile, MtlFile:
// each has its `path`). The parser sets line_ to the line of each record it is handed.
template <typename File>
class RecordParser {
 public:
  RecordParser(const std::string& path, InputWarnings& warnings) : warnings_(warnings) {
    file_.path = path;
  }

  File take() { return std::move(file_); }

 protected:
  // "file:line" of the record at hand: where its errors and warnings point.
  std::string where() const { return file_.path + ":" + std::to_string(line_); }

  // A number of the record at hand, part of `what` ("vertex", "Kd").
  double number(std::string_view word, const std::string& what) {
    return record_number(word, what, where(), warnings_);
  }

  InputWarnings& warnings_;
  File file_;
  int line_ = 0;
};

}  // namespace radiosity
