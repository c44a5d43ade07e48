// Base64 (RFC 4648, with padding): how live mode sends the page its vertex radiance, as the
// bytes of little-endian float32s, a quarter the size of the same numbers in JSON and decoded
// by the browser's atob into a Float32Array without parsing.
#pragma once

#include <cstddef>
#include <string>

namespace radiosity {

std::string base64(const void* bytes, size_t size);

}  // namespace radiosity
