// radiosity serve over HTTP: a relight streamed back as JSON lines, bad requests refused with
// their reason, the loopback default, and a page that goes away mid-solve.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "live/live_server.h"
#include "live/live_session.h"
#include "scene/scene_file.h"

namespace radiosity {
namespace {

using nlohmann::json;

SolveSettings coarse_settings() {
  SolveSettings settings;
  settings.method = Method::hierarchical;
  settings.hierarchical.eps = 1e-3;
  settings.threads = 2;
  return settings;
}

// A live session of the Cornell box on a free port of 127.0.0.1, served on its own thread.
class LiveServerTest : public ::testing::Test {
 protected:
  LiveServerTest()
      : session_(load_scene(std::string(RADIOSITY_SCENES_DIR) + "/cornell-box.json").scene,
                 coarse_settings(), nullptr, std::nullopt, 1.0),
        server_(session_, RADIOSITY_VIEWER_DIR),
        port_(server_.bind(kDefaultServeHost, 0)),
        thread_([this] { server_.run(); }),
        client_(kDefaultServeHost, port_) {}
  ~LiveServerTest() override {
    server_.stop();
    thread_.join();
  }

  // The JSON lines of a relight's answer; fails the test unless it is 200. `tries`: a 409 (a
  // solve another page began is running) is asked again, up to that many times.
  std::vector<json> relight(const std::string& body, int tries = 1) {
    httplib::Result result = client_.Post("/live/relight", body, "application/json");
    for (int retry = 1; retry < tries && result && result->status == 409; ++retry) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      result = client_.Post("/live/relight", body, "application/json");
    }
    EXPECT_TRUE(result);
    if (!result) return {};
    EXPECT_EQ(result->status, 200) << result->body;
    std::vector<json> lines;
    std::istringstream in(result->body);
    for (std::string line; std::getline(in, line);) lines.push_back(json::parse(line));
    return lines;
  }

  double light_intensity() {
    const json scene = json::parse(client_.Get("/live/scene")->body);
    for (const json& material : scene["materials"]) {
      if (material["name"] == "light") return material["intensity"];
    }
    ADD_FAILURE() << "no light in " << scene.dump();
    return 0.0;
  }

  LiveSession session_;
  LiveServer server_;
  int port_;
  std::thread thread_;
  httplib::Client client_;
};

// An update's radiance: base64 of little-endian float32s.
std::vector<float> floats_of(const json& base64) {
  const std::string digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string bytes;
  unsigned bits = 0;
  int count = 0;
  for (char c : base64.get<std::string>()) {
    if (c == '=') break;
    bits = (bits << 6) | static_cast<unsigned>(digits.find(c));
    count += 6;
    if (count >= 8) {
      count -= 8;
      bytes.push_back(static_cast<char>((bits >> count) & 0xff));
    }
  }
  std::vector<float> values(bytes.size() / sizeof(float));
  std::memcpy(values.data(), bytes.data(), values.size() * sizeof(float));
  return values;
}

std::string intensity_request(double intensity) {
  return json{{"material", "light"}, {"intensity", intensity}}.dump();
}

TEST_F(LiveServerTest, RelightStreamsProgressThenTheRadianceOfTwiceTheLight) {
  const double intensity = light_intensity();
  ASSERT_GT(intensity, 0.0);
  const std::vector<json> same = relight(intensity_request(intensity));
  ASSERT_FALSE(same.empty());
  const json& first = same.back();
  ASSERT_EQ(first["type"], "done") << first.dump();

  const std::vector<json> lines = relight(intensity_request(2.0 * intensity));
  ASSERT_GE(lines.size(), 2u);
  for (size_t i = 0; i + 1 < lines.size(); ++i) {
    EXPECT_EQ(lines[i]["type"], "progress");
    EXPECT_EQ(lines[i]["iteration"], static_cast<long long>(i + 1));
    EXPECT_TRUE(lines[i]["residual"].is_number());
  }
  const json& done = lines.back();
  ASSERT_EQ(done["type"], "done") << done.dump();
  EXPECT_TRUE(done["converged"]);
  EXPECT_EQ(done["iterations"], static_cast<long long>(lines.size() - 1));
  // The same links carry twice the light: no new mesh, the vertex colours only.
  EXPECT_FALSE(done["mesh_changed"]);
  ASSERT_TRUE(done.contains("radiance"));
  const std::vector<float> before = floats_of(first["radiance"]);
  const std::vector<float> after = floats_of(done["radiance"]);
  ASSERT_EQ(after.size(), before.size());
  ASSERT_EQ(after.size() % 3, 0u);
  double sum_before = 0.0, sum_after = 0.0;
  for (size_t i = 0; i < after.size(); ++i) {
    sum_before += before[i];
    sum_after += after[i];
  }
  EXPECT_NEAR(sum_after / sum_before, 2.0, 2e-3);
  EXPECT_NEAR(done["radiated_power"].get<double>() / first["radiated_power"].get<double>(), 2.0,
              2e-3);
  EXPECT_DOUBLE_EQ(light_intensity(), 2.0 * intensity);

  const json dark = relight(R"({"material": "light", "on": false})").back();
  EXPECT_EQ(dark["radiated_power"], 0.0);
  const std::vector<float> black = floats_of(dark["radiance"]);
  EXPECT_EQ(black.size(), floats_of(first["radiance"]).size());
  for (float r : black) ASSERT_EQ(r, 0.0f);
}

TEST_F(LiveServerTest, ServesTheMeshAndTheViewer) {
  const httplib::Result model = client_.Get("/model.glb");
  ASSERT_TRUE(model);
  EXPECT_EQ(model->status, 200);
  EXPECT_EQ(model->body.substr(0, 4), "glTF");
  const httplib::Result page = client_.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("viewer.js"), std::string::npos);
  EXPECT_EQ(client_.Get("/../CMakeLists.txt")->status, 404);
}

TEST_F(LiveServerTest, BadRequestsAreRefusedWithTheirReason) {
  const httplib::Result malformed = client_.Post("/live/relight", "{oops", "application/json");
  ASSERT_TRUE(malformed);
  EXPECT_EQ(malformed->status, 400);
  EXPECT_NE(json::parse(malformed->body)["error"].get<std::string>().find("malformed JSON"),
            std::string::npos);
  const httplib::Result unknown =
      client_.Post("/live/relight", R"({"material": "lamp", "on": true})", "application/json");
  EXPECT_EQ(unknown->status, 400);
  const httplib::Result form = client_.Post("/live/relight", "material=light", "text/plain");
  EXPECT_EQ(form->status, 415);
  // Nothing was applied: the light is as it was and the next relight still works.
  EXPECT_EQ(relight(R"({"material": "light", "on": true})").back()["type"], "done");
}

TEST_F(LiveServerTest, RefusesARequestForAnotherHostName) {
  // What a page of another site reaching 127.0.0.1 through DNS rebinding sends.
  const httplib::Result result = client_.Get("/live/scene", {{"Host", "example.com"}});
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 403);
}

// The addresses (hex, as /proc/net/tcp writes them) listening on TCP `port`.
std::vector<std::string> listening_addresses(int port) {
  std::ifstream table("/proc/net/tcp");
  std::vector<std::string> found;
  std::string line;
  std::getline(table, line);  // the header
  char wanted[8];
  std::snprintf(wanted, sizeof wanted, "%04X", port);
  while (std::getline(table, line)) {
    std::istringstream fields(line);
    std::string slot, local, remote, state;
    fields >> slot >> local >> remote >> state;
    const size_t colon = local.find(':');
    if (state == "0A" && local.substr(colon + 1) == wanted) found.push_back(local.substr(0, colon));
  }
  return found;
}

TEST_F(LiveServerTest, ListensOnLoopbackByDefault) {
  EXPECT_STREQ(kDefaultServeHost, "127.0.0.1");
  EXPECT_TRUE(is_loopback_host(kDefaultServeHost));
  EXPECT_FALSE(is_loopback_host("0.0.0.0"));
  if (!std::ifstream("/proc/net/tcp")) GTEST_SKIP() << "no /proc/net/tcp to read";
  // 127.0.0.1 alone, not 0.0.0.0 (every address): no other host can reach it.
  EXPECT_EQ(listening_addresses(port_), std::vector<std::string>{"0100007F"});
}

// A page that sends a relight and goes away once the stream has begun.
void relight_and_vanish(int port, const std::string& body) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  inet_pton(AF_INET, "127.0.0.1", &address.sin_addr);
  ASSERT_EQ(connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
  const std::string request =
      "POST /live/relight HTTP/1.1\r\nHost: 127.0.0.1\r\n"
      "Content-Type: application/json\r\nContent-Length: " +
      std::to_string(body.size()) + "\r\n\r\n" + body;
  ASSERT_EQ(send(fd, request.data(), request.size(), 0), static_cast<ssize_t>(request.size()));
  char first[64];
  EXPECT_GT(recv(fd, first, sizeof first, 0), 0);
  close(fd);
}

TEST_F(LiveServerTest, APageThatGoesAwayMidSolveLeavesTheServerServing) {
  const double intensity = light_intensity();
  relight_and_vanish(port_, intensity_request(3.0 * intensity));
  // The solve went on without the page: the next one sees its light and its result, and may
  // relight once that solve is done.
  EXPECT_DOUBLE_EQ(light_intensity(), 3.0 * intensity);
  const json done = relight(intensity_request(intensity), 50).back();
  EXPECT_EQ(done["type"], "done");
  EXPECT_TRUE(done["converged"]);
}

}  // namespace
}  // namespace radiosity
