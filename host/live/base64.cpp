// Base64 (RFC 4648, with padding).
#include "live/base64.h"

#include <cstdint>

namespace radiosity {

std::string base64(const void* bytes, size_t size) {
  static const char kDigits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* in = static_cast<const std::uint8_t*>(bytes);
  std::string out(4 * ((size + 2) / 3), '=');
  char* digit = out.data();
  for (size_t i = 0; i < size; i += 3, digit += 4) {
    // Three bytes (zeros past the end) make four six-bit digits; '=' stands for those past it.
    const std::uint32_t group = (std::uint32_t{in[i]} << 16) |
                                (i + 1 < size ? std::uint32_t{in[i + 1]} << 8 : 0) |
                                (i + 2 < size ? std::uint32_t{in[i + 2]} : 0);
    digit[0] = kDigits[group >> 18];
    digit[1] = kDigits[(group >> 12) & 63];
    if (i + 1 < size) digit[2] = kDigits[(group >> 6) & 63];
    if (i + 2 < size) digit[3] = kDigits[group & 63];
  }
  return out;
}

}  // namespace radiosity
