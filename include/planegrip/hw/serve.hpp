#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "planegrip/hw/serial.hpp"
#include "planegrip/sensor/organized_cloud.hpp"

namespace planegrip::hw {

/// One period of a device on a serial line: the bytes that arrived, the time (s since the
/// start), and the bytes to send back (appended to `out`).
using DeviceStep =
    std::function<void(const uint8_t* in, size_t n, double now_s, std::vector<uint8_t>* out)>;

/// Runs `step` once per `period_s` of wall-clock time with what arrived on `port`, writing
/// what it returns, until `stop` is set. A period that overruns is not made up for.
void ServeInRealTime(BytePort* port, double period_s, const DeviceStep& step,
                     const std::atomic<bool>& stop);

/// Serves depth frames on a Unix socket (docs/protocol.md, "Depth frames"): each client byte
/// 'F' is answered with one frame from `frame`. Binds in the constructor (InputError naming
/// the path when it cannot; a stale socket file there is replaced) and serves from a thread
/// until destroyed, which removes the socket file.
class CameraServer {
 public:
  CameraServer(const std::string& path, std::function<sensor::DepthImage()> frame,
               double depth_scale_m);
  ~CameraServer();
  CameraServer(const CameraServer&) = delete;
  CameraServer& operator=(const CameraServer&) = delete;

 private:
  void Serve();
  std::string path_;
  std::function<sensor::DepthImage()> frame_;
  double depth_scale_m_;
  int listen_fd_ = -1;
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

}  // namespace planegrip::hw
