// Tabular outputs: the elements CSV and the JSON report.
#include "output/tables.h"

#include <charconv>
#include <string>

namespace radiosity {

namespace {

// Rows are handed to the file in chunks of about this many bytes.
constexpr size_t kChunkBytes = size_t(1) << 20;

// The shortest text that reads back as the same number (std::to_chars without a format): a
// double survives the round trip, written in an eighth of the time %.17g took.
template <typename Number>
void append(std::string& out, Number value, char separator) {
  char text[32];
  const char* end = std::to_chars(text, text + sizeof text, value).ptr;
  out.append(text, static_cast<size_t>(end - text));
  out += separator;
}

}  // namespace

void write_elements_csv(OutputFile& file, const Mesh& mesh, const Solution& solution) {
  std::string chunk = "surface,x,y,z,area,r,g,b\n";
  for (size_t i = 0; i < mesh.elements.size(); ++i) {
    const Element& e = mesh.elements[i];
    const glm::dvec3& b = solution.radiosity[i];
    append(chunk, e.surface, ',');
    for (double v : {e.centroid.x, e.centroid.y, e.centroid.z, e.area, b.x, b.y}) {
      append(chunk, v, ',');
    }
    append(chunk, b.z, '\n');
    if (chunk.size() >= kChunkBytes) {
      file.write(chunk);
      chunk.clear();
    }
  }
  file.write(chunk);
}

void write_report(OutputFile& file, const nlohmann::json& report) {
  file.write(report.dump(2) + "\n");
}

}  // namespace radiosity
