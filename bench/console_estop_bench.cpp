// The emergency stop under a crowd: `planegrip serve --link` driving `planegrip emulator`
// (the motor controller over a pseudo-terminal) through a mission; with 300 idle or half-sent
// connections and 200 event streams open, an authorised POST /api/estop is timed from its
// first byte to its answer. The console answers only once the controller's telemetry says it
// has stopped (LinkRobot::EmergencyStop waits for it), so the answer is the robot stopped.
// Prints the median and the worst over the tries (the console's goal: median <= 200 ms).
//   console_estop_bench [TRIES [IDLE [STREAMS]]]   (default 20 300 200)
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "support/http_client.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using planegrip::testing::Connect;
using planegrip::testing::Json;
using planegrip::testing::Request;

bool WaitForFile(const std::string& path, double seconds) {
  for (int i = 0; i < seconds * 20; ++i) {
    if (access(path.c_str(), F_OK) == 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// The crowd: idle connections (every other one half a request head) and event streams, each
// stream's answer head read so that it is known to be open.
std::vector<int> Crowd(int port, const std::string& token, int idle, int streams) {
  std::vector<int> fds;
  for (int i = 0; i < idle; ++i) {
    const int fd = Connect(port);
    if (fd < 0) continue;
    if (i % 2 == 1)
      send(fd, "POST /api/estop HTTP/1.1\r\nHost: 127.0.0.1\r\nCont", 46, MSG_NOSIGNAL);
    fds.push_back(fd);
  }
  const std::string watch =
      "GET /api/events?token=" + token + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  for (int i = 0; i < streams; ++i) {
    const int fd = Connect(port);
    if (fd < 0) continue;
    send(fd, watch.data(), watch.size(), MSG_NOSIGNAL);
    fds.push_back(fd);
  }
  for (size_t i = fds.size() - streams; i < fds.size(); ++i) {
    char buffer[512];
    recv(fds[i], buffer, sizeof buffer, 0);  // the stream's head
  }
  return fds;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const int tries = argc > 1 ? std::max(1, std::atoi(argv[1])) : 20;
  const int idle = argc > 2 ? std::max(0, std::atoi(argv[2])) : 300;
  const int streams = argc > 3 ? std::max(0, std::atoi(argv[3])) : 200;
  char dir[] = "/tmp/planegrip_estop_bench_XXXXXX";
  if (mkdtemp(dir) == nullptr) return 1;
  const std::string pty = std::string(dir) + "/robot";
  const std::string emulator = std::string(PLANEGRIP_BINARY) + " emulator --scene " +
                               PLANEGRIP_SOURCE_DIR "/config/scenes/paper_box.yaml --pty " + pty +
                               " > " + dir + "/emulator.log 2>&1 & echo $! > " + dir +
                               "/emulator.pid";
  if (std::system(emulator.c_str()) != 0 || !WaitForFile(pty + ".camera", 30)) {
    std::fprintf(stderr, "console_estop_bench: the emulator did not start (%s)\n", dir);
    return 1;
  }
  int code = 0;
  {
    planegrip::testing::Server server(std::string(dir), "", "--link " + pty);
    if (server.port == 0) {
      std::fprintf(stderr, "console_estop_bench: the server did not start:\n%s",
                   server.Log().c_str());
      return 1;
    }
    const std::string& t = server.token;
    std::vector<double> answered_ms;
    for (int k = 0; k < tries && code == 0; ++k) {
      Request(server.port, "POST", "/api/reset", t, "{}");
      if (Request(server.port, "POST", "/api/start", t, "{}").status != 202) {
        std::fprintf(stderr, "console_estop_bench: try %d: the mission did not start\n", k);
        code = 1;
        break;
      }
      // Into the mission (its first view seen and planned, the base on its way to P), then
      // the crowd, then the stop.
      for (int i = 0; i < 100; ++i) {
        const nlohmann::json s = Json(Request(server.port, "GET", "/api/state", t));
        if (s.is_object() && s["events"].get<int>() >= 2) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      const std::vector<int> crowd = Crowd(server.port, t, idle, streams);
      const Clock::time_point sent = Clock::now();
      const int status = Request(server.port, "POST", "/api/estop", t, "{}").status;
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - sent).count();
      for (int fd : crowd) close(fd);
      const nlohmann::json end = server.WaitForEnd();
      if (status != 200 || !end.is_object() || end["result"]["state"] != "robot_stopped") {
        std::fprintf(stderr, "console_estop_bench: try %d: E-STOP %d, the mission ended %s\n", k,
                     status, end.dump().c_str());
        code = 1;
        break;
      }
      answered_ms.push_back(ms);
      std::printf("console_estop_bench: try %2d: answered (the controller stopped) in %.1f ms\n",
                  k + 1, ms);
    }
    if (code == 0) {
      std::printf(
          "console_estop_bench: E-STOP over the link with %d idle and %d streaming connections: "
          "median %.1f ms, worst %.1f ms over %d tries (goal: median <= 200 ms)\n",
          idle, streams, Median(answered_ms),
          *std::max_element(answered_ms.begin(), answered_ms.end()), tries);
    }
  }
  std::system(("kill $(cat " + std::string(dir) + "/emulator.pid) 2>/dev/null").c_str());
  return code;
}
