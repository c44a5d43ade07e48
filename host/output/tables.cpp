// Tabular outputs: the elements CSV and the JSON report.
#include "output/tables.h"

#include <cstdio>
#include <string>

namespace radiosity {

namespace {
// Rows are handed to the file in chunks of about this many bytes.
constexpr size_t kChunkBytes = size_t(1) << 20;
}  // namespace

void write_elements_csv(OutputFile& file, const Mesh& mesh, const Solution& solution) {
  std::string chunk = "surface,x,y,z,area,r,g,b\n";
  char row[256];
  for (size_t i = 0; i < mesh.elements.size(); ++i) {
    const Element& e = mesh.elements[i];
    const glm::dvec3& b = solution.radiosity[i];
    // 17 significant digits: a double survives the round trip through text.
    std::snprintf(row, sizeof row, "%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", e.surface,
                  e.centroid.x, e.centroid.y, e.centroid.z, e.area, b.x, b.y, b.z);
    chunk += row;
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
