// Test support: a plain HTTP/1.1 client over a socket, and `planegrip serve` run in the
// background, for the console's tests.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "support/temp_dir.hpp"

namespace planegrip::testing {

inline constexpr const char* kPaperScene =
    "--scene " PLANEGRIP_SOURCE_DIR "/config/scenes/paper_box.yaml";

struct Http {
  int status = 0;
  std::string head, body;
};

inline int Connect(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval timeout{10, 0};  // a bound: the server must answer within it
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  if (connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

// Sends `raw` as it is and reads the whole answer (the server closes each connection).
inline Http Raw(int port, const std::string& raw) {
  Http r;
  const int fd = Connect(port);
  if (fd < 0) return r;
  for (size_t sent = 0; sent < raw.size();) {
    const ssize_t n = send(fd, raw.data() + sent, raw.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<size_t>(n);
  }
  shutdown(fd, SHUT_WR);  // all of it: a body shorter than it said ends here
  std::string answer;
  char buffer[4096];
  for (ssize_t n; (n = recv(fd, buffer, sizeof buffer, 0)) > 0;) answer.append(buffer, n);
  close(fd);
  const size_t end = answer.find("\r\n\r\n");
  r.head = answer.substr(0, end);
  r.body = end == std::string::npos ? "" : answer.substr(end + 4);
  if (answer.rfind("HTTP/1.", 0) == 0 && answer.size() > 12)
    r.status = std::stoi(answer.substr(9, 3));
  return r;
}

inline Http Request(int port, const std::string& method, const std::string& path,
                    const std::string& token, const std::string& body = "") {
  std::string raw = method + " " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n";
  if (!token.empty()) raw += "Authorization: Bearer " + token + "\r\n";
  if (method == "POST" || !body.empty()) {
    raw +=
        "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) + "\r\n";
  }
  return Raw(port, raw + "Connection: close\r\n\r\n" + body);
}

// A request with exactly the header lines given (each ending in \r\n), and its body.
inline Http WithHeaders(int port, const std::string& method, const std::string& path,
                        const std::string& headers, const std::string& body = "") {
  return Raw(port, method + " " + path + " HTTP/1.1\r\n" + headers + "Content-Length: " +
                       std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body);
}

inline nlohmann::json Json(const Http& r) { return nlohmann::json::parse(r.body, nullptr, false); }

// `planegrip serve` on a free port of 127.0.0.1, with a known token; stopped by SIGTERM.
// `robot` is "--scene FILE" (by default the paper's) or "--link PATH".
class Server {
 public:
  Server(const TempDir& dir, const std::string& extra = "", const std::string& robot = kPaperScene)
      : Server(dir.path().string(), extra, robot) {}
  Server(const std::string& dir, const std::string& extra, const std::string& robot = kPaperScene)
      : dir_(dir) {
    std::ofstream(File("token")) << token << "\n";
    // A server started before in this directory left its URL in the log: gone first, or a
    // loaded machine's slow start is read as that server's port.
    std::remove(File("serve.log").c_str());
    const std::string command = "exec " PLANEGRIP_BINARY " serve " + robot +
                                " --bind 127.0.0.1:0 --token-file " + File("token") + " --out " +
                                File("out") + " " + extra + " >" + File("serve.log") + " 2>&1";
    pid_ = fork();
    if (pid_ == 0) {
      execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    for (int i = 0; i < 400 && port == 0; ++i) {  // up to 20 s for it to listen
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      std::ifstream log(File("serve.log"));
      std::string line;
      while (std::getline(log, line)) {
        const size_t at = line.find("http://127.0.0.1:");
        if (at == std::string::npos) continue;
        port = std::stoi(line.substr(at + 17));
        url = line.substr(at);
      }
    }
  }
  ~Server() {
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  std::string Log() const {
    std::ifstream in(File("serve.log"));
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
  // Polls the state until the mission has ended (a bound, not a timing goal).
  nlohmann::json WaitForEnd(int seconds = 120) const {
    for (int i = 0; i < 10 * seconds; ++i) {
      const nlohmann::json state = Json(Request(port, "GET", "/api/state", token));
      if (state.is_object() && state["status"] != "running" && !state["result"].is_null()) {
        return state;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return {};
  }

  // Polls the state until the mission under way has published `count` events (the first
  // view is the first: the robot is then on its way to P); false if it ends or the bound
  // passes first.
  bool WaitForEvents(size_t count, int seconds = 120) const {
    for (int i = 0; i < 10 * seconds; ++i) {
      const nlohmann::json state = Json(Request(port, "GET", "/api/state", token));
      if (state.is_object() && state["status"] == "running" &&
          state.value("events", size_t{0}) >= count) {
        return true;
      }
      if (state.is_object() && !state["result"].is_null()) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }

  const std::string token = "test-token-0123456789abcdef";
  int port = 0;
  std::string url;

 private:
  std::string File(const std::string& name) const { return dir_ + "/" + name; }
  const std::string dir_;
  pid_t pid_ = -1;
};

}  // namespace planegrip::testing
