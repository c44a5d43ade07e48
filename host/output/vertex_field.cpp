// The solved mesh as triangles with one radiosity per vertex, continuous from element to element.
#include "output/vertex_field.h"
#include "util/numbers.h"
#include "util/parallel_for.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <stdexcept>
#include <string>

namespace radiosity {

namespace {

// Vertices a thread of blend_radiosity takes at a time.
constexpr size_t kBlendChunk = 8192;

// Positions closer than this fraction of the mesh's bounding-box diagonal are one position: far
// below any element size, far above the rounding error of subdivision.
constexpr double kWeldFraction = 1e-7;

// An edge is split at its midpoint, then at its halves' midpoints, and so on while a vertex of
// the same surface lies there: a neighbour this many levels finer at most (the hierarchy's
// deepest is 15 levels).
constexpr int kMaxSplitDepth = 24;

// Grid coordinates fit 32 bits: the bounding box spans 1 / kWeldFraction cells at most.
struct GridCell {
  std::int32_t x, y, z;
  bool operator==(const GridCell& other) const {
    return x == other.x && y == other.y && z == other.z;
  }
};

// Open addressing with linear probing in one flat array: no allocation per entry, few cache
// misses, which is what welding a million vertices costs time in.
class CellTable {
 public:
  explicit CellTable(std::size_t expected_cells) {
    std::size_t capacity = 16;
    while (capacity < 2 * expected_cells) capacity *= 2;
    slots_.assign(capacity, Slot{});
    mask_ = capacity - 1;
  }

  // The id of `cell`, given `new_id` if this is its first time.
  int find_or_insert(const GridCell& cell, int new_id) {
    for (std::size_t i = hash(cell) & mask_;; i = (i + 1) & mask_) {
      Slot& slot = slots_[i];
      if (slot.id < 0) {
        slot = {cell, new_id};
        return new_id;
      }
      if (slot.cell == cell) return slot.id;
    }
  }

  // The id of `cell`, or -1.
  int find(const GridCell& cell) const {
    for (std::size_t i = hash(cell) & mask_;; i = (i + 1) & mask_) {
      const Slot& slot = slots_[i];
      if (slot.id < 0 || slot.cell == cell) return slot.id;
    }
  }

 private:
  struct Slot {
    GridCell cell{0, 0, 0};
    int id = -1;
  };

  // Odd multipliers and xor-shifts spread neighbouring cells, whose coordinates differ only in
  // their low bits, over the whole table.
  static std::size_t hash(const GridCell& cell) {
    std::uint64_t h = static_cast<std::uint32_t>(cell.x) * 0x9E3779B97F4A7C15ull ^
                      static_cast<std::uint32_t>(cell.y) * 0xC2B2AE3D27D4EB4Full ^
                      static_cast<std::uint32_t>(cell.z) * 0x165667B19E3779F9ull;
    h ^= h >> 29;
    h *= 0xBF58476D1CE4E5B9ull;
    return static_cast<std::size_t>(h ^ (h >> 32));
  }

  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
};

// The mesh's vertices welded into positions, and the elements around each position.
class Welding {
 public:
  explicit Welding(const Mesh& mesh) : table_(mesh.vertices.size()) {
    if (!mesh.vertices.empty()) {
      lo_ = hi_ = mesh.vertices.front();
      for (const glm::dvec3& v : mesh.vertices) {
        lo_ = glm::min(lo_, v);
        hi_ = glm::max(hi_, v);
      }
    }
    const double diagonal = glm::length(hi_ - lo_);
    cell_size_ = diagonal > 0.0 ? kWeldFraction * diagonal : 1.0;
    position_of_vertex.reserve(mesh.vertices.size());
    for (const glm::dvec3& v : mesh.vertices) {
      const int id = table_.find_or_insert(cell_of(v), static_cast<int>(positions.size()));
      if (id == static_cast<int>(positions.size())) positions.push_back(v);
      position_of_vertex.push_back(id);
    }
    // The elements around each position, in compressed rows.
    first_around.assign(positions.size() + 1, 0);
    for (const Element& e : mesh.elements) {
      for (int k = 0; k < e.corner_count; ++k) ++first_around[position_of_vertex[e.corners[k]] + 1];
    }
    for (std::size_t p = 0; p < positions.size(); ++p) first_around[p + 1] += first_around[p];
    around.resize(first_around.back());
    std::vector<int> next_slot(first_around.begin(), first_around.end() - 1);
    for (std::size_t i = 0; i < mesh.elements.size(); ++i) {
      const Element& e = mesh.elements[i];
      for (int k = 0; k < e.corner_count; ++k) {
        around[next_slot[position_of_vertex[e.corners[k]]]++] = static_cast<int>(i);
      }
    }
  }

  // The welded position at `point`, or -1.
  int find(const glm::dvec3& point) const {
    const glm::dvec3 q = glm::round((point - lo_) / cell_size_);
    if (!(q.x >= 0.0 && q.y >= 0.0 && q.z >= 0.0 && q.x < 2e9 && q.y < 2e9 && q.z < 2e9)) return -1;
    return table_.find(cell_of(point));
  }

  std::vector<glm::dvec3> positions;
  std::vector<int> position_of_vertex;
  std::vector<int> first_around;
  std::vector<int> around;

 private:
  GridCell cell_of(const glm::dvec3& v) const {
    const glm::dvec3 q = glm::round((v - lo_) / cell_size_);
    return {static_cast<std::int32_t>(q.x), static_cast<std::int32_t>(q.y),
            static_cast<std::int32_t>(q.z)};
  }

  CellTable table_;
  glm::dvec3 lo_{0.0}, hi_{0.0};
  double cell_size_ = 1.0;
};

class FieldBuilder {
 public:
  explicit FieldBuilder(const Mesh& mesh)
      : mesh_(mesh),
        welding_(mesh),
        min_cosine_(std::cos(kSmoothingAngleDeg * kPi / 180.0)),
        split_by_(welding_.positions.size()),
        first_vertex_at_(welding_.positions.size(), -1) {
    unit_normal_.reserve(mesh.elements.size());
    for (const Element& e : mesh.elements) unit_normal_.push_back(glm::normalize(e.normal));
  }

  VertexField build() {
    // Every element's outline as welded positions, its corners and the T-vertices between:
    // element i's is outline[first_outline[i]] up to first_outline[i + 1].
    std::vector<int> outline, first_outline;
    outline.reserve(4 * mesh_.elements.size());
    first_outline.reserve(mesh_.elements.size() + 1);
    for (std::size_t i = 0; i < mesh_.elements.size(); ++i) {
      const Element& e = mesh_.elements[i];
      first_outline.push_back(static_cast<int>(outline.size()));
      for (int k = 0; k < e.corner_count; ++k) {
        const int from = welding_.position_of_vertex[e.corners[k]];
        const int to = welding_.position_of_vertex[e.corners[(k + 1) % e.corner_count]];
        outline.push_back(from);
        add_split_points(static_cast<int>(i), from, to, 0, outline);
      }
    }
    first_outline.push_back(static_cast<int>(outline.size()));
    VertexField field;
    field.positions.reserve(welding_.positions.size());
    field.first_term.reserve(welding_.positions.size() + 1);
    field.first_term.push_back(0);
    field.triangles.reserve(2 * mesh_.elements.size());
    field.first_triangle.reserve(mesh_.elements.size() + 1);
    field.corner_vertex.assign(4 * mesh_.elements.size(), -1);
    std::vector<int> ring;
    for (std::size_t i = 0; i < mesh_.elements.size(); ++i) {
      const Element& e = mesh_.elements[i];
      field.first_triangle.push_back(static_cast<int>(field.triangles.size()));
      const int* element_outline = &outline[first_outline[i]];
      ring.clear();
      for (int r = 0; r < first_outline[i + 1] - first_outline[i]; ++r) {
        ring.push_back(field_vertex(static_cast<int>(i), element_outline[r], field));
      }
      if (static_cast<int>(ring.size()) == e.corner_count) {
        for (int k = 0; k < e.corner_count; ++k) field.corner_vertex[4 * i + k] = ring[k];
        for (int t = 0; t + 2 < e.corner_count; ++t) {
          field.triangles.push_back({ring[0], ring[t + 1], ring[t + 2]});
        }
        continue;
      }
      // The centre's value is the mean of its corners': their terms, each a corner_count-th.
      const int centre = static_cast<int>(field.positions.size());
      for (int k = 0, r = 0; k < e.corner_count; ++k) {
        while (element_outline[r] != welding_.position_of_vertex[e.corners[k]]) ++r;
        field.corner_vertex[4 * i + k] = ring[r];
        for (int t = field.first_term[ring[r]]; t < field.first_term[ring[r] + 1]; ++t) {
          field.term_element.push_back(field.term_element[t]);
          field.term_weight.push_back(field.term_weight[t] / e.corner_count);
        }
      }
      field.first_term.push_back(static_cast<int>(field.term_element.size()));
      field.positions.push_back(e.centroid);
      next_vertex_at_.push_back(-1);
      representative_of_.push_back(-1);
      for (std::size_t r = 0; r < ring.size(); ++r) {
        field.triangles.push_back({centre, ring[r], ring[(r + 1) % ring.size()]});
      }
    }
    field.first_triangle.push_back(static_cast<int>(field.triangles.size()));
    return field;
  }

 private:
  bool faces_alike(int element, const glm::dvec3& normal) const {
    return glm::dot(unit_normal_[element], normal) >= min_cosine_;
  }

  // The first element at `position` facing as `normal` does, or -1.
  int surface_element_at(int position, const glm::dvec3& normal) const {
    for (int s = welding_.first_around[position]; s < welding_.first_around[position + 1]; ++s) {
      if (faces_alike(welding_.around[s], normal)) return welding_.around[s];
    }
    return -1;
  }

  // The T-vertices strictly between positions `from` and `to` on element `element`'s edge, in
  // order: a vertex of the same surface at the midpoint, recursively on both halves.
  void add_split_points(int element, int from, int to, int depth, std::vector<int>& outline) {
    if (depth >= kMaxSplitDepth) return;
    const int middle = welding_.find(0.5 * (welding_.positions[from] + welding_.positions[to]));
    if (middle < 0 || middle == from || middle == to ||
        surface_element_at(middle, unit_normal_[element]) < 0) {
      return;
    }
    add_split_points(element, from, middle, depth + 1, outline);
    outline.push_back(middle);
    split_by_[middle].push_back(element);
    add_split_points(element, middle, to, depth + 1, outline);
  }

  // The field vertex of welded position `position` on element `element`'s surface: one per
  // position and way of facing, valued at the area-weighted mean of the elements that share it
  // (those with a corner there and those whose edge is split there).
  int field_vertex(int element, int position, VertexField& field) {
    const int representative = surface_element_at(position, unit_normal_[element]);
    for (int v = first_vertex_at_[position]; v >= 0; v = next_vertex_at_[v]) {
      if (representative_of_[v] == representative) return v;
    }
    const int vertex = static_cast<int>(field.positions.size());
    next_vertex_at_.push_back(first_vertex_at_[position]);
    representative_of_.push_back(representative);
    first_vertex_at_[position] = vertex;
    const glm::dvec3& normal = unit_normal_[representative];
    const size_t first = field.term_element.size();
    double total_area = 0.0;
    const auto add = [&](int i) {
      if (!faces_alike(i, normal)) return;
      field.term_element.push_back(i);
      field.term_weight.push_back(mesh_.elements[i].area);
      total_area += mesh_.elements[i].area;
    };
    for (int s = welding_.first_around[position]; s < welding_.first_around[position + 1]; ++s) {
      add(welding_.around[s]);
    }
    for (int i : split_by_[position]) add(i);
    // Elements of no area give their vertex no value (black), not a 0 / 0.
    if (total_area > 0.0) {
      for (size_t t = first; t < field.term_weight.size(); ++t) field.term_weight[t] /= total_area;
    } else {
      field.term_element.resize(first);
      field.term_weight.resize(first);
    }
    field.first_term.push_back(static_cast<int>(field.term_element.size()));
    field.positions.push_back(welding_.positions[position]);
    return vertex;
  }

  const Mesh& mesh_;
  const Welding welding_;
  const double min_cosine_;
  std::vector<glm::dvec3> unit_normal_;     // per element
  std::vector<std::vector<int>> split_by_;  // per position: the elements whose edge it splits
  // The field vertices of each position, one per way of facing, listed through next_vertex_at_,
  // with the first element of that facing at the position (both per field vertex; -1 for the
  // centres, which no position owns).
  std::vector<int> first_vertex_at_;
  std::vector<int> next_vertex_at_;
  std::vector<int> representative_of_;
};

}  // namespace

VertexField vertex_field(const Mesh& mesh, const std::vector<glm::dvec3>& element_radiosity) {
  if (element_radiosity.size() != mesh.elements.size()) {
    throw std::invalid_argument("radiosity has " + std::to_string(element_radiosity.size()) +
                                " values for " + std::to_string(mesh.elements.size()) +
                                " elements");
  }
  VertexField field = FieldBuilder(mesh).build();
  field.radiosity = blend_radiosity(field, element_radiosity);
  return field;
}

std::vector<glm::dvec3> blend_radiosity(const VertexField& field,
                                        const std::vector<glm::dvec3>& element_radiosity,
                                        int threads) {
  std::vector<glm::dvec3> radiosity(field.positions.size(), glm::dvec3(0.0));
  parallel_for(radiosity.size(), threads, kBlendChunk, [&](size_t begin, size_t end) {
    for (size_t v = begin; v < end; ++v) {
      for (int t = field.first_term[v]; t < field.first_term[v + 1]; ++t) {
        radiosity[v] += field.term_weight[t] * element_radiosity[field.term_element[t]];
      }
    }
  });
  return radiosity;
}

std::vector<glm::dvec3> vertex_radiosity(const Mesh& mesh,
                                         const std::vector<glm::dvec3>& element_radiosity) {
  const VertexField field = vertex_field(mesh, element_radiosity);
  // A vertex no element uses stays black.
  std::vector<glm::dvec3> result(mesh.vertices.size(), glm::dvec3(0.0));
  for (std::size_t i = 0; i < mesh.elements.size(); ++i) {
    for (int k = 0; k < mesh.elements[i].corner_count; ++k) {
      result[mesh.elements[i].corners[k]] = field.radiosity[field.corner_vertex[4 * i + k]];
    }
  }
  return result;
}

}  // namespace radiosity
