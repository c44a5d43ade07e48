// Byte counts for messages: "3.2 GiB".
#pragma once

#include <string>

namespace radiosity {

// MiB below a GiB, GiB below a TiB, then TiB.
std::string format_bytes(double bytes);

}  // namespace radiosity
