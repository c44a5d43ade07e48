// `radiosity serve SCENE`: the live session on its HTTP server.
#include "app/serve_command.h"

#include <cstdio>

#include "live/live_server.h"
#include "live/live_session.h"
#include "live/viewer_dir.h"

namespace radiosity {

int serve_scene(const RunOptions& options, const Scene& scene, ClRuntime* runtime) {
  const ServeOptions& serve = *options.serve;
  const std::string viewer_dir = find_viewer_dir(serve.viewer_dir);
  // The page shows the progress of every solve after this one.
  SolveSettings settings = options.solve;
  settings.progress = nullptr;
  if (!options.quiet) std::fprintf(stderr, "solving %s\n", scene.source.c_str());
  LiveSession session(scene, settings, runtime, options.camera,
                      static_cast<double>(options.width) / options.height);
  LiveServer server(session, viewer_dir);
  const int port = server.bind(serve.host, serve.port);
  const std::string host =
      serve.host.find(':') != std::string::npos ? "[" + serve.host + "]" : serve.host;
  std::printf("serving %s at http://%s:%d/ (Ctrl-C stops)\n", scene.source.c_str(), host.c_str(),
              port);
  std::fflush(stdout);
  server.run();
  return 0;
}

}  // namespace radiosity
