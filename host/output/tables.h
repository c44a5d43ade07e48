// Tabular outputs: the elements CSV and the JSON report.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "mesh/mesh.h"
#include "output/output_file.h"
#include "solve/solution.h"

namespace radiosity {

// Both write into `file`; the caller commits it once every output is written.

// One row per element: surface,x,y,z,area,r,g,b (centroid, area, radiosity B).
void write_elements_csv(OutputFile& file, const Mesh& mesh, const Solution& solution);

// `report`, pretty-printed.
void write_report(OutputFile& file, const nlohmann::json& report);

}  // namespace radiosity
