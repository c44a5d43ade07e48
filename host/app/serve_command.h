// `radiosity serve SCENE`: the live session (live/live_session.h) on its HTTP server.
#pragma once

#include "app/run_options.h"
#include "cl/runtime.h"
#include "scene/scene.h"

namespace radiosity {

// Solves the scene, then serves the viewer and the session at options.serve's address until
// the program is stopped; `runtime` is the OpenCL device for --backend opencl, else null.
int serve_scene(const RunOptions& options, const Scene& scene, ClRuntime* runtime);

}  // namespace radiosity
