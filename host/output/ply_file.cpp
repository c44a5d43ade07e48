// PLY export: binary little-endian vertices (x, y, z float; red, green, blue uchar) and faces.
#include "output/ply_file.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "output/tone_map.h"

namespace radiosity {

namespace {

static_assert(sizeof(float) == 4, "PLY floats are 4 bytes");

// Little-endian on every machine this builds for; the check keeps it honest.
void append_le(std::string& bytes, const void* value, std::size_t size) {
  const std::uint16_t probe = 1;
  unsigned char first = 0;
  std::memcpy(&first, &probe, 1);
  const char* p = static_cast<const char*>(value);
  if (first == 1) {
    bytes.append(p, size);
  } else {
    for (std::size_t i = size; i-- > 0;) bytes.push_back(p[i]);
  }
}

std::uint8_t srgb_byte(float linear) {
  return static_cast<std::uint8_t>(std::lround(255.0 * srgb_encode(linear)));
}

}  // namespace

void write_ply(OutputFile& file, const ExportedMesh& mesh) {
  std::string bytes = "ply\nformat binary_little_endian 1.0\ncomment radiosity " RADIOSITY_VERSION
                      ": colours tone-mapped as the PNG output is\n";
  bytes += "element vertex " + std::to_string(mesh.positions.size()) + "\n";
  bytes += "property float x\nproperty float y\nproperty float z\n";
  bytes += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  bytes += "element face " + std::to_string(mesh.triangles.size()) + "\n";
  bytes += "property list uchar uint vertex_indices\nend_header\n";
  bytes.reserve(bytes.size() + 15 * mesh.positions.size() + 13 * mesh.triangles.size());
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    for (int c = 0; c < 3; ++c) append_le(bytes, &mesh.positions[v][c], 4);
    for (int c = 0; c < 3; ++c) bytes.push_back(static_cast<char>(srgb_byte(mesh.colour[v][c])));
  }
  for (const auto& triangle : mesh.triangles) {
    bytes.push_back(3);
    for (std::uint32_t index : triangle) append_le(bytes, &index, 4);
  }
  file.write(bytes);
}

}  // namespace radiosity
