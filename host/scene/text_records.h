// The one tokenizer of OBJ and MTL text: records of words, each with the line it starts on.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace radiosity {

// Lines end at "\n", "\r\n" or a lone "\r"; words are separated by spaces, tabs, form feeds
// and vertical tabs; "#" starts a comment to the end of the line; a line whose last word ends
// in "\" continues on the next. Calls visit(line, words) for every record that has a word, in
// order; the views point into `text`.
template <typename Visit>
void for_each_record(const std::string& text, Visit visit) {
  const auto is_blank = [](char c) { return c == ' ' || c == '\t' || c == '\f' || c == '\v'; };
  std::vector<std::string_view> words;
  int line = 1;
  int record_line = 1;
  size_t at = 0;
  while (at < text.size()) {
    size_t end = at;
    while (end < text.size() && text[end] != '\n' && text[end] != '\r') ++end;
    const bool crlf = end + 1 < text.size() && text[end] == '\r' && text[end + 1] == '\n';
    const size_t next = end + (end == text.size() ? 0 : crlf ? 2 : 1);
    size_t content_end = at;
    while (content_end < end && text[content_end] != '#') ++content_end;
    const bool commented = content_end < end;
    while (content_end > at && is_blank(text[content_end - 1])) --content_end;
    const bool continues = !commented && content_end > at && text[content_end - 1] == '\\';
    if (continues) --content_end;
    for (size_t i = at; i < content_end;) {
      while (i < content_end && is_blank(text[i])) ++i;
      const size_t start = i;
      while (i < content_end && !is_blank(text[i])) ++i;
      if (i > start) words.emplace_back(text.data() + start, i - start);
    }
    ++line;
    if (!continues) {
      if (!words.empty()) visit(record_line, words);
      words.clear();
      record_line = line;
    }
    at = next;
  }
  if (!words.empty()) visit(record_line, words);
}

// Hands every record of `text` to parser.record(line, words), then returns parser.take().
template <typename Parser>
auto parse_records(Parser parser, const std::string& text) {
  for_each_record(text, [&](int line, const std::vector<std::string_view>& words) {
    parser.record(line, words);
  });
  return parser.take();
}

// The words from `first` on joined by single spaces: a name that may hold spaces.
inline std::string joined(const std::vector<std::string_view>& words, size_t first) {
  std::string out;
  for (size_t i = first; i < words.size(); ++i) {
    if (i > first) out += ' ';
    out += words[i];
  }
  return out;
}

}  // namespace radiosity
