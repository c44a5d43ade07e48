// --image-every-iteration: the solution after every iteration, kept until the solve ends and
// then drawn as numbered PNGs at the final picture's exposure, so that the series shows the
// light spreading (thesis figure 7.1) rather than each picture exposed on its own.
#pragma once

#include <cstddef>
#include <glm/vec3.hpp>
#include <memory>
#include <string>
#include <vector>

#include "mesh/mesh.h"
#include "output/render.h"

namespace radiosity {

// What the frames may hold until they are drawn; beyond it the run stops (exit 2).
constexpr std::size_t kMaxFrameBytes = std::size_t(1) << 30;

class IterationFrames {
 public:
  explicit IterationFrames(std::string directory) : directory_(std::move(directory)) {}

  // `elements` is copied only when it differs from the last frame's (a hierarchy's leaves).
  void record(const Mesh& elements, const std::vector<glm::dvec3>& radiosity);

  // Writes DIR/iteration-NNNN.png for every frame, each on its own (output/output_file.h), at
  // `png_scale` (the final picture's exposure). Returns the paths written.
  std::vector<std::string> write(const RenderOptions& options, double png_scale) const;

 private:
  struct Frame {
    std::shared_ptr<const Mesh> elements;
    std::vector<glm::vec3> radiosity;  // float: a frame is a picture, not a result
  };
  std::string directory_;
  std::vector<Frame> frames_;
  std::size_t bytes_ = 0;
};

}  // namespace radiosity
