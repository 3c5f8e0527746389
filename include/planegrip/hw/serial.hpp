#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace planegrip::hw {

/// A byte stream to the motor controller: a serial device, or one end of a pseudo-terminal.
/// Owns its file descriptor.
/// A byte stream to the robot's controller, as LinkRobot and the serve loop use it: a serial
/// port or a pty (SerialPort), or a test's own.
class BytePort {
 public:
  virtual ~BytePort() = default;
  /// Reads what is there, waiting up to `timeout_ms` for the first byte; 0 on timeout. -1
  /// when the other end is gone.
  virtual long Read(uint8_t* out, size_t capacity, int timeout_ms) = 0;
  /// Writes all of `data`; false when the other end is gone.
  virtual bool Write(const uint8_t* data, size_t n) = 0;
};

class SerialPort : public BytePort {
 public:
  /// Opens `path` raw (8N1, no flow control, no echo) at `baud` (a standard rate: 9600 to
  /// 921600). Throws InputError naming the device when it cannot, or when the rate is not one.
  SerialPort(const std::string& path, int baud);
  /// Takes a descriptor already open (a pty master), and sets it raw.
  explicit SerialPort(int fd);
  ~SerialPort() override;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  long Read(uint8_t* out, size_t capacity, int timeout_ms) override;
  bool Write(const uint8_t* data, size_t n) override;

  int fd() const { return fd_; }

 private:
  int fd_ = -1;
};

/// A pseudo-terminal pair: the master (the emulator's end) and the slave's device name,
/// which the host opens like a serial port. Throws InputError when the system has none.
struct PtyPair {
  int master_fd = -1;
  /// The slave, kept open (and set raw) so that the master never sees the line hang up, and
  /// the terminal never echoes what the master writes.
  int slave_fd = -1;
  std::string slave_path;
};
PtyPair OpenPty();

/// Whether `baud` is a rate SerialPort takes.
bool IsStandardBaud(int baud);

}  // namespace planegrip::hw
