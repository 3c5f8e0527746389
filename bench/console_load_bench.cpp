// The console under load: the mission's own computation time (perception, fusion, planning,
// as report.json's compute_ms) with no watcher and with 20 watchers of its server-sent
// events, missions alternating, on `planegrip serve --pace 0`. Run by make bench; prints the
// medians and their ratio (the console's goal: at most 1.10).
//   console_load_bench [MISSIONS_EACH]   (default 10)
#include <stdlib.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "support/http_client.hpp"
#include "support/temp_dir.hpp"

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Holds an event stream open until the mission's end.
void Watch(int port, const std::string& token) {
  const int fd = planegrip::testing::Connect(port);
  if (fd < 0) return;
  const std::string request =
      "GET /api/events?token=" + token + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string text;
  char buffer[4096];
  for (ssize_t n; (n = recv(fd, buffer, sizeof buffer, 0)) > 0;) {
    text.append(buffer, n);
    if (text.find("\"type\":\"done\"") != std::string::npos) break;
  }
  close(fd);
}

}  // namespace

int main(int argc, char** argv) {
  const int each = argc > 1 ? std::max(1, std::atoi(argv[1])) : 10;
  char dir[] = "/tmp/planegrip_console_load_XXXXXX";
  if (mkdtemp(dir) == nullptr) return 1;
  planegrip::testing::Server server(std::string(dir), "--pace 0");
  if (server.port == 0) {
    std::fprintf(stderr, "console_load_bench: the server did not start:\n%s", server.Log().c_str());
    return 1;
  }
  std::vector<double> alone, watched;
  for (int i = 0; i < 2 * each; ++i) {
    const bool with_watchers = i % 2 == 1;
    std::vector<std::thread> watchers;
    if (with_watchers) {
      for (int w = 0; w < 20; ++w) watchers.emplace_back(Watch, server.port, server.token);
      std::this_thread::sleep_for(std::chrono::milliseconds(300));  // all connected
    }
    const std::string body = "{\"seed\": " + std::to_string(i / 2 + 1) + "}";
    if (planegrip::testing::Request(server.port, "POST", "/api/start", server.token, body).status !=
        202) {
      std::fprintf(stderr, "console_load_bench: the mission did not start\n");
      return 1;
    }
    const nlohmann::json end = server.WaitForEnd();
    for (auto& w : watchers) w.join();
    if (!end.is_object() || end["result"]["state"] != "carried") {
      std::fprintf(stderr, "console_load_bench: a mission did not carry: %s\n", end.dump().c_str());
      return 1;
    }
    (with_watchers ? watched : alone).push_back(end["result"]["compute_ms"].get<double>());
  }
  const double a = Median(alone), w = Median(watched);
  std::printf(
      "console_load_bench: mission computation, median of %d each: %.2f ms alone, "
      "%.2f ms with 20 watchers: ratio %.3f (goal <= 1.10)\n",
      each, a, w, w / a);
  return 0;
}
