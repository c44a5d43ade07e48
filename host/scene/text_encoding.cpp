// Text encodings of scene files: UTF-8 with or without a byte-order mark, UTF-16 with one.
#include "scene/text_encoding.h"

#include <cstdint>
#include <cstdio>

#include "util/input_error.h"

namespace radiosity {

namespace {

bool starts_with(const std::string& bytes, const char* prefix, size_t length) {
  return bytes.size() >= length && bytes.compare(0, length, prefix, length) == 0;
}

void append_utf8(uint32_t code_point, std::string& out) {
  if (code_point < 0x80) {
    out += static_cast<char>(code_point);
  } else if (code_point < 0x800) {
    out += static_cast<char>(0xC0 | (code_point >> 6));
    out += static_cast<char>(0x80 | (code_point & 0x3F));
  } else if (code_point < 0x10000) {
    out += static_cast<char>(0xE0 | (code_point >> 12));
    out += static_cast<char>(0x80 | ((code_point >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (code_point & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (code_point >> 18));
    out += static_cast<char>(0x80 | ((code_point >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((code_point >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (code_point & 0x3F));
  }
}

// UTF-16 after its byte-order mark, big- or little-endian, as UTF-8.
std::string utf8_of_utf16(const std::string& path, const std::string& bytes, bool big_endian) {
  if (bytes.size() % 2 != 0) throw InputError(path, "not valid UTF-16: an odd number of bytes");
  const auto unit = [&](size_t i) {
    const auto hi = static_cast<unsigned char>(bytes[big_endian ? i : i + 1]);
    const auto lo = static_cast<unsigned char>(bytes[big_endian ? i + 1 : i]);
    return static_cast<uint32_t>(hi << 8 | lo);
  };
  std::string out;
  out.reserve(bytes.size() / 2);
  for (size_t i = 2; i < bytes.size(); i += 2) {
    uint32_t code_point = unit(i);
    if (code_point >= 0xD800 && code_point < 0xDC00 && i + 2 < bytes.size() &&
        unit(i + 2) >= 0xDC00 && unit(i + 2) < 0xE000) {
      code_point = 0x10000 + ((code_point - 0xD800) << 10) + (unit(i + 2) - 0xDC00);
      i += 2;
    } else if (code_point >= 0xD800 && code_point < 0xE000) {
      throw InputError(path, "not valid UTF-16: an unpaired surrogate");
    }
    append_utf8(code_point, out);
  }
  return out;
}

bool is_binary(unsigned char c) { return c < 0x20 && !(c >= '\t' && c <= '\r'); }

int line_at(const std::string& text, size_t offset) {
  int line = 1;
  for (size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n' || (text[i] == '\r' && (i + 1 >= text.size() || text[i + 1] != '\n'))) {
      ++line;
    }
  }
  return line;
}

}  // namespace

std::string decoded_text(const std::string& path, std::string bytes) {
  if (starts_with(bytes, "\xEF\xBB\xBF", 3)) {
    bytes.erase(0, 3);
  } else if (starts_with(bytes, "\xFE\xFF", 2)) {
    bytes = utf8_of_utf16(path, bytes, true);
  } else if (starts_with(bytes, "\xFF\xFE", 2)) {
    bytes = utf8_of_utf16(path, bytes, false);
  }
  for (size_t i = 0; i < bytes.size(); ++i) {
    const auto c = static_cast<unsigned char>(bytes[i]);
    if (is_binary(c)) {
      char shown[8];
      std::snprintf(shown, sizeof shown, "0x%02X", c);
      throw InputError::at_line(path, line_at(bytes, i),
                                std::string("not a text file: it holds the byte ") + shown);
    }
  }
  return bytes;
}

}  // namespace radiosity
