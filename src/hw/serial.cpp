#include "planegrip/hw/serial.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "planegrip/core/error.hpp"

namespace planegrip::hw {
namespace {

speed_t Speed(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 921600:
      return B921600;
    default:
      return B0;
  }
}

// Raw 8N1: no echo, no line editing, no translation, no flow control.
bool MakeRaw(int fd, speed_t speed) {
  termios t{};
  if (tcgetattr(fd, &t) != 0) return false;
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  if (speed != B0) {
    cfsetispeed(&t, speed);
    cfsetospeed(&t, speed);
  }
  return tcsetattr(fd, TCSANOW, &t) == 0;
}

}  // namespace

bool IsStandardBaud(int baud) { return Speed(baud) != B0; }

SerialPort::SerialPort(const std::string& path, int baud) {
  if (!IsStandardBaud(baud)) {
    throw InputError("--baud: " + std::to_string(baud) +
                     " is not a standard rate (9600 to 921600)");
  }
  fd_ = open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw InputError(path + ": cannot open the serial device (" + strerror(errno) + ")");
  if (!isatty(fd_) || !MakeRaw(fd_, Speed(baud))) {
    close(fd_);
    fd_ = -1;
    throw InputError(path + ": not a serial device (a terminal)");
  }
}

SerialPort::SerialPort(int fd) : fd_(fd) {
  MakeRaw(fd_, B0);
  fcntl(fd_, F_SETFL, fcntl(fd_, F_GETFL) | O_NONBLOCK);
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) close(fd_);
}

long SerialPort::Read(uint8_t* out, size_t capacity, int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  const int ready = poll(&p, 1, timeout_ms);
  if (ready <= 0) return 0;
  if (!(p.revents & POLLIN) && (p.revents & (POLLHUP | POLLERR))) return -1;
  const ssize_t n = read(fd_, out, capacity);
  if (n > 0) return n;
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
  return n == 0 ? 0 : -1;
}

bool SerialPort::Write(const uint8_t* data, size_t n) {
  size_t done = 0;
  while (done < n) {
    const ssize_t w = write(fd_, data + done, n - done);
    if (w > 0) {
      done += static_cast<size_t>(w);
      continue;
    }
    if (w < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd p{fd_, POLLOUT, 0};
      if (poll(&p, 1, 100) <= 0) return false;  // nobody reads: give up on this write
      continue;
    }
    return false;
  }
  return true;
}

PtyPair OpenPty() {
  PtyPair pty;
  pty.master_fd = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (pty.master_fd < 0 || grantpt(pty.master_fd) != 0 || unlockpt(pty.master_fd) != 0) {
    if (pty.master_fd >= 0) close(pty.master_fd);
    throw InputError(std::string("cannot open a pseudo-terminal (") + strerror(errno) + ")");
  }
  const char* name = ptsname(pty.master_fd);
  if (name == nullptr) {
    close(pty.master_fd);
    throw InputError("cannot name the pseudo-terminal");
  }
  pty.slave_path = name;
  pty.slave_fd = open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (pty.slave_fd < 0 || !MakeRaw(pty.slave_fd, B0)) {
    close(pty.master_fd);
    throw InputError("cannot open the pseudo-terminal " + pty.slave_path);
  }
  MakeRaw(pty.master_fd, B0);
  return pty;
}

}  // namespace planegrip::hw
