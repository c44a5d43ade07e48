// LiveServer: the HTTP side of `radiosity serve`. It serves the viewer's files and the live
// session: GET /live/scene (the materials), GET /model.glb (the solved mesh), and POST
// /live/relight (changes as JSON, material_change.h), answered by a stream of JSON lines as the
// solve goes: {"type": "progress", "iteration", "residual"} after each iteration, then
// {"type": "done", ...} with what LiveSession::solve returns, or {"type": "error", "message"}.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>

#include "live/live_session.h"

namespace httplib {
class Server;
}

namespace radiosity {

constexpr const char* kDefaultServeHost = "127.0.0.1";
constexpr int kDefaultServePort = 8080;

// Whether `host` is a loopback address or name: a server bound there takes requests from this
// machine only, and LiveServer then also refuses any whose Host header names another (a page of
// another site reaching it through DNS rebinding).
bool is_loopback_host(const std::string& host);

// One page at a time: a relight while another solves is answered 409. A page that goes away
// mid-solve leaves the solve to finish; the next page loads its result.
class LiveServer {
 public:
  // `viewer_dir` holds index.html and node_modules/three (viewer_dir.h).
  LiveServer(LiveSession& session, const std::string& viewer_dir);
  ~LiveServer();

  // Binds to `host` at `port` (0: a free port). Returns the port; throws InputError when the
  // address cannot be bound.
  int bind(const std::string& host, int port);
  // Serves on this thread until stop() (from another), which may come before run() has begun
  // (then run() returns at once).
  void run();
  void stop();

 private:
  void add_routes();

  LiveSession& session_;
  std::mutex session_mutex_;
  std::mutex relight_mutex_;  // held by the relight in progress, from request to last line
  bool loopback_ = true;
  std::unique_ptr<httplib::Server> server_;
  // httplib's stop() does nothing until its listen loop has begun, so a stop() that came first
  // left run() serving for ever: stop() says it is wanted, and waits for a run() under way to
  // begin listening before it stops the loop.
  std::atomic<bool> stop_wanted_{false};
  std::atomic<bool> running_{false};
};

}  // namespace radiosity
