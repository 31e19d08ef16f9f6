#include "avsa/drivers/visca_camera.hpp"

#include <fcntl.h>
#include <libserialport.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <optional>

#include "avsa/common/error.hpp"

namespace avsa::drivers {

namespace {

std::string spError(const std::string& port, const char* what) {
  char* msg = sp_last_error_message();
  std::string s = port + ": " + what + (msg != nullptr ? std::string(": ") + msg : std::string());
  sp_free_error_message(msg);
  return s;
}

speed_t posixBaud(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 115200:
      return B115200;
    default:
      throw Error("serial: baud rate " + std::to_string(baud) +
                  ": expected 9600, 19200, 38400 or 115200");
  }
}

}  // namespace

struct SerialPort::Impl {
  sp_port* sp = nullptr;  ///< libserialport, or
  int fd = -1;            ///< a pseudo-terminal through termios
  ~Impl() {
    if (sp != nullptr) {
      sp_close(sp);
      sp_free_port(sp);
    }
    if (fd >= 0) ::close(fd);
  }
};

SerialPort::SerialPort(const std::string& device, int baud)
    : device_(device), impl_(std::make_unique<Impl>()) {
  if (device.empty())
    throw Error("serial: no device configured (expected a path, e.g. /dev/ttyUSB0)");
  if (device.rfind("/dev/pts/", 0) == 0) {
    impl_->fd = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (impl_->fd < 0) throw Error(device + ": cannot open: " + std::strerror(errno));
    termios t{};
    if (::tcgetattr(impl_->fd, &t) != 0) throw Error(device + ": not a terminal");
    ::cfmakeraw(&t);
    ::cfsetispeed(&t, posixBaud(baud));
    ::cfsetospeed(&t, posixBaud(baud));
    ::tcsetattr(impl_->fd, TCSANOW, &t);
    return;
  }
  if (sp_get_port_by_name(device.c_str(), &impl_->sp) != SP_OK) {
    impl_->sp = nullptr;
    throw Error(spError(device, "no such serial port"));
  }
  if (sp_open(impl_->sp, SP_MODE_READ_WRITE) != SP_OK) {
    const auto e = spError(device, "cannot open");
    sp_free_port(impl_->sp);
    impl_->sp = nullptr;
    throw Error(e);
  }
  if (sp_set_baudrate(impl_->sp, baud) != SP_OK || sp_set_bits(impl_->sp, 8) != SP_OK ||
      sp_set_parity(impl_->sp, SP_PARITY_NONE) != SP_OK || sp_set_stopbits(impl_->sp, 1) != SP_OK ||
      sp_set_flowcontrol(impl_->sp, SP_FLOWCONTROL_NONE) != SP_OK)
    throw Error(spError(device, "cannot configure 8N1"));
}

SerialPort::~SerialPort() = default;

void SerialPort::write(const std::vector<std::uint8_t>& bytes, int timeout_ms) {
  if (impl_->sp != nullptr) {
    const auto n =
        sp_blocking_write(impl_->sp, bytes.data(), bytes.size(), static_cast<unsigned>(timeout_ms));
    if (n < 0 || static_cast<std::size_t>(n) != bytes.size())
      throw Error(spError(device_, "cannot write"));
    return;
  }
  std::size_t done = 0;
  while (done < bytes.size()) {
    pollfd p{impl_->fd, POLLOUT, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) throw Error(device_ + ": write timed out");
    const auto n = ::write(impl_->fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) throw Error(device_ + ": cannot write: " + std::strerror(errno));
    done += static_cast<std::size_t>(n);
  }
}

std::optional<std::uint8_t> SerialPort::read(int timeout_ms) {
  std::uint8_t b = 0;
  if (impl_->sp != nullptr) {
    const auto n =
        sp_blocking_read(impl_->sp, &b, 1, static_cast<unsigned>(std::max(timeout_ms, 1)));
    if (n < 0) throw Error(spError(device_, "cannot read"));
    if (n == 0) return std::nullopt;
    return b;
  }
  pollfd p{impl_->fd, POLLIN, 0};
  if (::poll(&p, 1, std::max(timeout_ms, 0)) <= 0) return std::nullopt;
  const auto n = ::read(impl_->fd, &b, 1);
  if (n <= 0) return std::nullopt;
  return b;
}

void SerialPort::flushInput() {
  if (impl_->sp != nullptr) {
    sp_flush(impl_->sp, SP_BUF_INPUT);
  } else {
    ::tcflush(impl_->fd, TCIFLUSH);
  }
}

ViscaCamera::ViscaCamera(ViscaConfig config) : c_(std::move(config)), port_(c_.port, c_.baud) {}

ViscaCamera::~ViscaCamera() = default;

void ViscaCamera::send(const visca::Packet& p) {
  port_.write(p, c_.reply_timeout_ms);
}

std::optional<visca::Packet> ViscaCamera::readPacket(int timeout_ms) {
  visca::Packet p;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now())
                          .count();
    if (left <= 0) return std::nullopt;
    const auto b = port_.read(static_cast<int>(left));
    if (!b) return std::nullopt;
    p.push_back(*b);
    if (*b == 0xFF) return p;
    if (p.size() > 16) return p;  // longer than any reply: garbage (decoding says so)
  }
}

void ViscaCamera::command(const visca::Packet& p, const char* what) {
  std::string last;
  for (int attempt = 0; attempt <= c_.retries; ++attempt) {
    port_.flushInput();
    send(p);
    auto ack = readPacket(c_.reply_timeout_ms);
    if (!ack) {
      last = "no reply within " + std::to_string(c_.reply_timeout_ms) + " ms";
      continue;
    }
    visca::Reply r;
    try {
      r = visca::decodeReply(*ack);
    } catch (const Error& e) {
      last = e.what();
      continue;
    }
    if (r.kind == visca::Reply::Kind::kError)
      throw Error(c_.port + ": VISCA " + what + " (" + visca::hex(p) + "): camera error " +
                  visca::errorText(r.error));
    if (r.kind == visca::Reply::Kind::kAck) {
      const auto done = readPacket(c_.completion_timeout_ms);
      if (!done) {
        last = "acknowledged but no completion within " + std::to_string(c_.completion_timeout_ms) +
               " ms";
        continue;
      }
      r = visca::decodeReply(*done);
      if (r.kind == visca::Reply::Kind::kError)
        throw Error(c_.port + ": VISCA " + what + ": camera error " + visca::errorText(r.error));
    }
    if (r.kind == visca::Reply::Kind::kCompletion) return;
    last = "unexpected reply " + visca::hex(*ack);
  }
  throw Error(c_.port + ": VISCA " + what + " (" + visca::hex(p) + ") failed after " +
              std::to_string(c_.retries + 1) + " attempts: " + last);
}

visca::Reply ViscaCamera::inquiry(const visca::Packet& p, const char* what) {
  std::string last;
  for (int attempt = 0; attempt <= c_.retries; ++attempt) {
    port_.flushInput();
    send(p);
    const auto reply = readPacket(c_.reply_timeout_ms);
    if (!reply) {
      last = "no reply within " + std::to_string(c_.reply_timeout_ms) + " ms";
      continue;
    }
    try {
      const auto r = visca::decodeReply(*reply);
      if (r.kind == visca::Reply::Kind::kError)
        throw Error(c_.port + ": VISCA " + what + ": camera error " + visca::errorText(r.error));
      if (r.kind == visca::Reply::Kind::kInquiry) return r;
      last = "unexpected reply " + visca::hex(*reply);
    } catch (const Error& e) {
      last = e.what();
    }
  }
  throw Error(c_.port + ": VISCA " + what + " failed after " + std::to_string(c_.retries + 1) +
              " attempts: " + last);
}

void ViscaCamera::panTilt(double pan_deg, double tilt_deg) {
  pan_deg = std::clamp(pan_deg, -c_.pan_limit_deg, c_.pan_limit_deg);
  tilt_deg = std::clamp(tilt_deg, -c_.tilt_limit_deg, c_.tilt_limit_deg);
  command(visca::panTiltAbsolute(c_.address, c_.pan_speed, c_.tilt_speed,
                                 visca::degreesToUnits(pan_deg), visca::degreesToUnits(tilt_deg)),
          "pan-tilt absolute");
}

void ViscaCamera::zoom(double factor) {
  command(visca::zoomDirect(c_.address, visca::zoomToUnits(factor, c_.zoom_max)), "zoom direct");
}

std::pair<double, double> ViscaCamera::panTiltPosition() {
  const auto [p, t] =
      visca::panTiltUnits(inquiry(visca::panTiltPositionInquiry(c_.address), "pan-tilt inquiry"));
  return {visca::unitsToDegrees(p), visca::unitsToDegrees(t)};
}

double ViscaCamera::zoomFactor() {
  return visca::unitsToZoom(
      visca::zoomUnits(inquiry(visca::zoomPositionInquiry(c_.address), "zoom inquiry")),
      c_.zoom_max);
}

// --- the emulator ---

double ViscaEmulator::Axis::now() const {
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double d = to - from;
  const double moved = std::min(std::abs(d), rate * dt);
  return from + (d >= 0 ? moved : -moved);
}

bool ViscaEmulator::Axis::arrived() const {
  return std::abs(now() - to) < 1e-9;
}

ViscaEmulator::ViscaEmulator(int address) : address_(address) {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0)
    throw Error("VISCA emulator: cannot create a pseudo-terminal");
  slave_ = ::ptsname(master_);
  termios t{};
  ::tcgetattr(master_, &t);
  ::cfmakeraw(&t);
  ::tcsetattr(master_, TCSANOW, &t);
  thread_ = std::thread([this] { run(); });
}

ViscaEmulator::~ViscaEmulator() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (master_ >= 0) ::close(master_);
}

std::pair<int, int> ViscaEmulator::panTiltUnitsNow() const {
  std::lock_guard<std::mutex> lock(m_);
  return {static_cast<int>(std::lround(pan_.now())), static_cast<int>(std::lround(tilt_.now()))};
}

void ViscaEmulator::reply(const visca::Packet& p) {
  if (::write(master_, p.data(), p.size()) < 0) {
    // The client went away; nothing to tell.
  }
}

void ViscaEmulator::handle(const visca::Packet& p) {
  ++commands_;
  const auto y = static_cast<std::uint8_t>((address_ + 8) << 4);
  const Mode mode = mode_;
  if (mode == Mode::kSilent) return;
  if (mode == Mode::kGarbage) {
    reply({0x12, 0x34, 0x56, 0xFF});
    return;
  }
  if (p.size() < 4 || p[0] != (0x80 | address_)) return;  // not for this camera
  const bool is_command = p[1] == 0x01;
  if (is_command && mode == Mode::kNotExecutable) {
    reply({y, 0x61, 0x41, 0xFF});
    return;
  }
  const auto value = [&](std::size_t at) {
    int v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = (v << 4) | (p[at + i] & 0x0F);
    return v;
  };
  std::lock_guard<std::mutex> lock(m_);
  if (is_command && p.size() == 15 && p[2] == 0x06 && p[3] == 0x02) {  // pan-tilt absolute
    for (auto* a : {&pan_, &tilt_}) {
      a->from = a->now();
      a->start = std::chrono::steady_clock::now();
    }
    pan_.to = static_cast<std::int16_t>(value(6));
    tilt_.to = static_cast<std::int16_t>(value(10));
    pan_.rate = 4.0 * p[4] * visca::kUnitsPerDegree;
    tilt_.rate = 4.0 * p[5] * visca::kUnitsPerDegree;
    reply({y, 0x41, 0xFF});
    completion_due_ = true;
    completion_socket_ = 1;
  } else if (is_command && p.size() == 9 && p[2] == 0x04 && p[3] == 0x47) {  // zoom direct
    zoom_.from = zoom_.now();
    zoom_.start = std::chrono::steady_clock::now();
    zoom_.to = value(4);
    zoom_.rate = visca::kZoomTeleUnits;
    reply({y, 0x41, 0xFF});
    completion_due_ = true;
  } else if (p[1] == 0x09 && p.size() == 5 && p[2] == 0x06 && p[3] == 0x12) {
    visca::Packet r = {y, 0x50};
    for (double v : {pan_.now(), tilt_.now()})
      visca::appendNibbles(r, static_cast<int>(std::lround(v)));
    r.push_back(0xFF);
    reply(r);
  } else if (p[1] == 0x09 && p.size() == 5 && p[2] == 0x04 && p[3] == 0x47) {
    visca::Packet r = {y, 0x50};
    visca::appendNibbles(r, static_cast<int>(std::lround(zoom_.now())));
    r.push_back(0xFF);
    reply(r);
  } else {
    reply({y, 0x60, 0x02, 0xFF});  // syntax error
  }
}

void ViscaEmulator::run() {
  visca::Packet buf;
  while (!stop_) {
    pollfd fd{master_, POLLIN, 0};
    const int n = ::poll(&fd, 1, 5);
    if (n > 0 && (fd.revents & POLLIN) != 0) {
      std::uint8_t bytes[64];
      const auto got = ::read(master_, bytes, sizeof(bytes));
      for (ssize_t i = 0; i < got; ++i) {
        buf.push_back(bytes[i]);
        if (bytes[i] == 0xFF) {
          handle(buf);
          buf.clear();
        }
      }
    }
    std::lock_guard<std::mutex> lock(m_);
    if (completion_due_ && pan_.arrived() && tilt_.arrived() && zoom_.arrived()) {
      completion_due_ = false;
      reply({static_cast<std::uint8_t>((address_ + 8) << 4),
             static_cast<std::uint8_t>(0x50 | completion_socket_), 0xFF});
    }
  }
}

}  // namespace avsa::drivers
