// Byte counts for messages: "3.2 GiB".
#include "util/byte_format.h"

#include <cstdio>

namespace radiosity {

std::string format_bytes(double bytes) {
  char text[32];
  if (bytes >= double(1ull << 40)) {
    std::snprintf(text, sizeof text, "%.3g TiB", bytes / double(1ull << 40));
  } else if (bytes >= 1 << 30) {
    std::snprintf(text, sizeof text, "%.1f GiB", bytes / (1 << 30));
  } else {
    std::snprintf(text, sizeof text, "%.1f MiB", bytes / (1 << 20));
  }
  return text;
}

}  // namespace radiosity
