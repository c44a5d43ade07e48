// LiveServer: the HTTP side of `radiosity serve`.
#include "live/live_server.h"

#include <httplib.h>
#include <signal.h>

#include <memory>
#include <thread>

#include "util/input_error.h"

namespace radiosity {

namespace {

using nlohmann::json;

constexpr const char* kJson = "application/json";

void send_error(httplib::Response& response, int status, const std::string& message) {
  response.status = status;
  response.set_content(json{{"error", message}}.dump(), kJson);
}

// The name of a Host header, without its port ("[::1]:8080" -> "[::1]").
std::string host_name(const std::string& header) {
  if (!header.empty() && header.front() == '[') return header.substr(0, header.find(']') + 1);
  return header.substr(0, header.find(':'));
}

// One line of an answer. The radiance, megabytes of base64 that need no escaping, is appended as
// it is rather than passed through the serializer, which looks at every character.
bool writes(httplib::DataSink& sink, json line) {
  std::string radiance;
  const bool has_radiance = line.contains("radiance");
  if (has_radiance) {
    radiance = std::move(line["radiance"].get_ref<std::string&>());
    line.erase("radiance");
  }
  std::string text = line.dump();
  if (has_radiance) {
    text.pop_back();  // the closing brace
    text += text.size() > 1 ? ",\"radiance\":\"" : "\"radiance\":\"";
    text += radiance;
    text += "\"}";
  }
  text += '\n';
  return sink.write(text.data(), text.size());
}

}  // namespace

bool is_loopback_host(const std::string& host) {
  return host == "localhost" || host == "::1" || host == "[::1]" || host.rfind("127.", 0) == 0;
}

LiveServer::LiveServer(LiveSession& session, const std::string& viewer_dir)
    : session_(session), server_(std::make_unique<httplib::Server>()) {
  if (!server_->set_mount_point("/", viewer_dir)) {
    throw InputError(viewer_dir, "is not a folder of the viewer's files (give --viewer-dir)");
  }
  server_->set_file_extension_and_mimetype_mapping("mjs", "text/javascript");
  add_routes();
}

LiveServer::~LiveServer() = default;

int LiveServer::bind(const std::string& host, int port) {
  loopback_ = is_loopback_host(host);
  const int bound =
      port == 0 ? server_->bind_to_any_port(host) : (server_->bind_to_port(host, port) ? port : -1);
  if (bound < 0) {
    throw InputError("--host " + host + " --port " + std::to_string(port),
                     "cannot listen there (in use, or not an address of this machine)");
  }
  return bound;
}

void LiveServer::run() {
  // A page that goes away mid-stream makes the next write fail; without this the signal of a
  // write to a closed socket would end the program.
  signal(SIGPIPE, SIG_IGN);
  running_ = true;
  if (!stop_wanted_) server_->listen_after_bind();
  running_ = false;
}

void LiveServer::stop() {
  stop_wanted_ = true;
  while (running_ && !server_->is_running()) std::this_thread::yield();
  server_->stop();
}

void LiveServer::add_routes() {
  server_->set_pre_routing_handler(
      [this](const httplib::Request& request, httplib::Response& response) {
        if (loopback_ && (!is_loopback_host(request.remote_addr) ||
                          !is_loopback_host(host_name(request.get_header_value("Host"))))) {
          send_error(response, 403, "this server takes requests from this machine only (--host)");
          return httplib::Server::HandlerResponse::Handled;
        }
        return httplib::Server::HandlerResponse::Unhandled;
      });

  server_->Get("/live/scene", [this](const httplib::Request&, httplib::Response& response) {
    const std::lock_guard<std::mutex> lock(session_mutex_);
    if (session_.pending()) session_.solve(nullptr);
    response.set_header("Cache-Control", "no-store");
    response.set_content(session_.description().dump(), kJson);
  });

  server_->Get("/model.glb", [this](const httplib::Request&, httplib::Response& response) {
    const std::lock_guard<std::mutex> lock(session_mutex_);
    if (session_.pending()) session_.solve(nullptr);
    response.set_header("Cache-Control", "no-store");
    response.set_content(session_.model_glb(), "model/gltf-binary");
  });

  server_->Post("/live/relight", [this](const httplib::Request& request,
                                        httplib::Response& response) {
    // A page of another site can send a form's content types without asking first, not JSON.
    if (request.get_header_value("Content-Type").rfind(kJson, 0) != 0) {
      send_error(response, 415, "a relight request is JSON (Content-Type: application/json)");
      return;
    }
    // Held until the solve is done, or until the stream's provider is destroyed unrun.
    auto relight = std::make_shared<std::unique_lock<std::mutex>>(relight_mutex_, std::try_to_lock);
    if (!relight->owns_lock()) {
      send_error(response, 409, "a solve is running; one at a time");
      return;
    }
    try {
      const std::lock_guard<std::mutex> lock(session_mutex_);
      session_.apply(parse_material_changes(request.body, session_.materials()));
    } catch (const InputError& e) {
      send_error(response, 400, e.what());
      return;
    }
    response.set_header("Cache-Control", "no-store");
    response.set_chunked_content_provider(
        "application/x-ndjson", [this, relight](size_t, httplib::DataSink& sink) {
          bool connected = true;
          // After a failed write the page is gone: the solve goes on, unheard.
          const auto stream = [&](json line) {
            connected = connected && writes(sink, std::move(line));
          };
          json last;
          {
            const std::lock_guard<std::mutex> lock(session_mutex_);
            try {
              last = session_.solve([&](long long iteration, double residual) {
                stream({{"type", "progress"}, {"iteration", iteration}, {"residual", residual}});
              });
              last["type"] = "done";
            } catch (const std::exception& e) {
              last = {{"type", "error"}, {"message", e.what()}};
            }
            // Free before the session, and before the page can see the end: whoever sees this
            // solve's result may relight at once.
            relight->unlock();
          }
          stream(std::move(last));
          if (connected) sink.done();
          return connected;
        });
  });
}

}  // namespace radiosity
