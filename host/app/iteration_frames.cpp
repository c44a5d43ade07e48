// --image-every-iteration: the solution after every iteration, drawn as numbered PNGs.
#include "app/iteration_frames.h"

#include <cstdio>
#include <filesystem>

#include "output/image_file.h"
#include "output/output_file.h"
#include "util/input_error.h"

namespace radiosity {

namespace {

bool same_elements(const Mesh& a, const Mesh& b) {
  return a.vertices == b.vertices && a.elements.size() == b.elements.size();
}

std::size_t mesh_bytes(const Mesh& mesh) {
  return mesh.vertices.size() * sizeof(glm::dvec3) + mesh.elements.size() * sizeof(Element);
}

}  // namespace

void IterationFrames::record(const Mesh& elements, const std::vector<glm::dvec3>& radiosity) {
  Frame frame;
  if (!frames_.empty() && same_elements(*frames_.back().elements, elements)) {
    frame.elements = frames_.back().elements;
  } else {
    frame.elements = std::make_shared<const Mesh>(elements);
    bytes_ += mesh_bytes(elements);
  }
  frame.radiosity.assign(radiosity.begin(), radiosity.end());
  bytes_ += radiosity.size() * sizeof(glm::vec3);
  if (bytes_ > kMaxFrameBytes) {
    throw InputError("--image-every-iteration",
                     std::to_string(frames_.size() + 1) + " iterations of " +
                         std::to_string(radiosity.size()) +
                         " elements are more than the 1 GiB the pictures may hold until the "
                         "solve ends; cap the iterations with --max-iterations");
  }
  frames_.push_back(std::move(frame));
}

std::vector<std::string> IterationFrames::write(const RenderOptions& options,
                                                double png_scale) const {
  std::error_code error;
  std::filesystem::create_directories(directory_, error);
  if (error) throw std::runtime_error(directory_ + ": cannot create directory: " + error.message());
  std::vector<std::string> paths;
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    const std::vector<glm::dvec3> radiosity(frames_[i].radiosity.begin(),
                                            frames_[i].radiosity.end());
    char name[48];
    std::snprintf(name, sizeof name, "/iteration-%04zu.png", i + 1);
    OutputFile file(directory_ + name);
#if RADIOSITY_HAVE_IMAGES
    write_exposed_image_to(file, render(*frames_[i].elements, radiosity, options), png_scale);
#endif
    commit_output(file);
    paths.push_back(file.path());
  }
  return paths;
}

}  // namespace radiosity
