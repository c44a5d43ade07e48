// Tabular outputs: the elements CSV and the JSON report.
#include "output/tables.h"

#include <cstdio>

namespace radiosity {

void write_elements_csv(AtomicFile& file, const Mesh& mesh, const Solution& solution) {
  std::ofstream& out = file.stream();
  out << "surface,x,y,z,area,r,g,b\n";
  char row[256];
  for (size_t i = 0; i < mesh.elements.size(); ++i) {
    const Element& e = mesh.elements[i];
    const glm::dvec3& b = solution.radiosity[i];
    // 17 significant digits: a double survives the round trip through text.
    std::snprintf(row, sizeof row, "%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", e.surface,
                  e.centroid.x, e.centroid.y, e.centroid.z, e.area, b.x, b.y, b.z);
    out << row;
  }
}

void write_report(AtomicFile& file, const nlohmann::json& report) {
  file.stream() << report.dump(2) << "\n";
}

}  // namespace radiosity
