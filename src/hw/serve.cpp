#include "planegrip/hw/serve.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

#include "planegrip/core/error.hpp"

namespace planegrip::hw {

void ServeInRealTime(BytePort* port, double period_s, const DeviceStep& step,
                     const std::atomic<bool>& stop) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto period = std::chrono::microseconds(static_cast<int64_t>(std::llround(period_s * 1e6)));
  auto next = start + period;
  std::vector<uint8_t> in, out;
  uint8_t buffer[4096];
  while (!stop) {
    // Gather what arrives until the period ends.
    in.clear();
    for (;;) {
      const auto now = Clock::now();
      if (now >= next) break;
      const int wait_ms = static_cast<int>(
          std::chrono::duration_cast<std::chrono::milliseconds>(next - now).count());
      const long n = port->Read(buffer, sizeof buffer, std::max(0, wait_ms));
      if (n > 0) in.insert(in.end(), buffer, buffer + n);
      if (n <= 0 && wait_ms <= 0) break;
    }
    const double now_s = std::chrono::duration<double>(Clock::now() - start).count();
    out.clear();
    step(in.data(), in.size(), now_s, &out);
    if (!out.empty()) port->Write(out.data(), out.size());
    // A cycle that ran late is not caught up by a burst: the next is at least half a period
    // away, so the device's millisecond clock advances between cycles as a timer's would.
    next += period;
    if (next < Clock::now() + period / 2) next = Clock::now() + period;
  }
}

CameraServer::CameraServer(const std::string& path, std::function<sensor::DepthImage()> frame,
                           double depth_scale_m)
    : path_(path), frame_(std::move(frame)), depth_scale_m_(depth_scale_m) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.size() >= sizeof address.sun_path) {
    throw InputError(path + ": too long for a socket path");
  }
  std::strncpy(address.sun_path, path.c_str(), sizeof address.sun_path - 1);
  // Only a socket (a stale one, left by an emulator that was killed) is replaced; any other
  // file at the path is someone's, and is left alone.
  struct stat existing {};
  if (lstat(path.c_str(), &existing) == 0) {
    if (!S_ISSOCK(existing.st_mode)) {
      throw InputError(path + ": exists and is not a socket; not replacing it");
    }
    unlink(path.c_str());
  }
  listen_fd_ = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0 ||
      bind(listen_fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
      listen(listen_fd_, 4) != 0) {
    const std::string why = strerror(errno);
    if (listen_fd_ >= 0) close(listen_fd_);
    throw InputError(path + ": cannot serve the camera there (" + why + ")");
  }
  thread_ = std::thread([this] { Serve(); });
}

CameraServer::~CameraServer() {
  quit_ = true;
  if (thread_.joinable()) thread_.join();
  close(listen_fd_);
  unlink(path_.c_str());
}

void CameraServer::Serve() {
  std::vector<int> clients;
  while (!quit_) {
    std::vector<pollfd> fds{{listen_fd_, POLLIN, 0}};
    for (int c : clients) fds.push_back({c, POLLIN, 0});
    if (poll(fds.data(), fds.size(), 50) <= 0) continue;
    if (fds[0].revents & POLLIN) {
      const int c = accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
      if (c >= 0) clients.push_back(c);
    }
    for (size_t k = 1; k < fds.size(); ++k) {
      const int c = fds[k].fd;
      if (!(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      uint8_t request = 0;
      if (read(c, &request, 1) != 1) {
        close(c);
        clients.erase(std::find(clients.begin(), clients.end(), c));
        continue;
      }
      if (request != 'F') continue;
      const sensor::DepthImage image = frame_();
      const uint32_t scale_um = static_cast<uint32_t>(std::lround(depth_scale_m_ * 1e6));
      std::vector<uint8_t> reply = {
          static_cast<uint8_t>(image.width),    static_cast<uint8_t>(image.width >> 8),
          static_cast<uint8_t>(image.height),   static_cast<uint8_t>(image.height >> 8),
          static_cast<uint8_t>(scale_um),       static_cast<uint8_t>(scale_um >> 8),
          static_cast<uint8_t>(scale_um >> 16), static_cast<uint8_t>(scale_um >> 24)};
      for (uint16_t d : image.data) reply.push_back(d & 0xFF), reply.push_back(d >> 8);
      size_t done = 0;
      while (done < reply.size()) {
        const ssize_t w = write(c, reply.data() + done, reply.size() - done);
        if (w <= 0) break;
        done += static_cast<size_t>(w);
      }
    }
  }
  for (int c : clients) close(c);
}

}  // namespace planegrip::hw
