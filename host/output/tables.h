// Tabular outputs: the elements CSV and the JSON report.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "mesh/mesh.h"
#include "solve/solution.h"

namespace radiosity {

// One row per element: surface,x,y,z,area,r,g,b (centroid, area, radiosity B). Atomic.
void write_elements_csv(const std::string& path, const Mesh& mesh, const Solution& solution);

// Writes `report` (pretty-printed) atomically.
void write_report(const std::string& path, const nlohmann::json& report);

}  // namespace radiosity
