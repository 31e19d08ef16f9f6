#pragma once
// A VISCA pan/tilt/zoom camera on a serial port (libserialport), and an emulator of one on a
// pseudo-terminal for tests and for trying the stack without hardware.
#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include "avsa/drivers/visca.hpp"

namespace avsa::drivers {

/// A serial line, 8N1 without flow control: libserialport for serial devices; pseudo-terminals
/// (which libserialport cannot identify: it looks ports up in sysfs, where a pty has no entry)
/// through POSIX termios, so that emulators on a pty are driven by the same code.
class SerialPort {
 public:
  /// Opens the device at `baud`. Throws avsa::Error naming the device.
  SerialPort(const std::string& device, int baud);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;
  void write(const std::vector<std::uint8_t>& bytes, int timeout_ms);
  /// One byte, or nothing within the timeout.
  std::optional<std::uint8_t> read(int timeout_ms);
  void flushInput();
  [[nodiscard]] const std::string& device() const { return device_; }

 private:
  struct Impl;
  std::string device_;
  std::unique_ptr<Impl> impl_;
};

struct ViscaConfig {
  std::string port;  ///< e.g. /dev/ttyUSB0
  int address = 1;
  int baud = 9600;
  int reply_timeout_ms = 300;        ///< acknowledge or inquiry reply
  int completion_timeout_ms = 5000;  ///< a move's completion
  int retries = 2;                   ///< resends after a timeout or a garbled reply
  int pan_speed = 0x18;
  int tilt_speed = 0x14;
  // The camera model's limits (models/sig.xml: cameras pan +-30, tilt +-15 deg; zoom x3).
  double pan_limit_deg = 30.0;
  double tilt_limit_deg = 15.0;
  double zoom_max = 3.0;
};

class ViscaCamera {
 public:
  /// Opens and configures the port (8N1, no flow control). Throws avsa::Error naming the port.
  explicit ViscaCamera(ViscaConfig config);
  ~ViscaCamera();
  ViscaCamera(const ViscaCamera&) = delete;
  ViscaCamera& operator=(const ViscaCamera&) = delete;

  /// Pan-tilt absolute (degrees, pan positive right, tilt positive up), clamped to the limits;
  /// returns when the camera reports completion. Throws avsa::Error on an error reply, a
  /// timeout after the retries, or a malformed reply.
  void panTilt(double pan_deg, double tilt_deg);
  void zoom(double factor);
  /// Pan-tiltPosInq, in degrees.
  std::pair<double, double> panTiltPosition();
  double zoomFactor();
  [[nodiscard]] const ViscaConfig& config() const { return c_; }

 private:
  void command(const visca::Packet& p, const char* what);
  visca::Reply inquiry(const visca::Packet& p, const char* what);
  void send(const visca::Packet& p);
  /// The next reply packet, or nothing within the timeout.
  std::optional<visca::Packet> readPacket(int timeout_ms);

  ViscaConfig c_;
  SerialPort port_;
};

/// A VISCA camera on a pseudo-terminal: answers commands and inquiries as the camera does,
/// moving at its speed (pan speed byte v: 4 v degrees per second, tilt alike; zoom at 0x4000
/// units per second). It can be told to stay silent (timeouts), to answer with garbage, or to
/// refuse commands (error 41).
class ViscaEmulator {
 public:
  enum class Mode { kNormal, kSilent, kGarbage, kNotExecutable };
  explicit ViscaEmulator(int address = 1);
  ~ViscaEmulator();
  ViscaEmulator(const ViscaEmulator&) = delete;
  ViscaEmulator& operator=(const ViscaEmulator&) = delete;

  /// The device path a ViscaCamera opens (the pseudo-terminal's slave side).
  [[nodiscard]] const std::string& port() const { return slave_; }
  void setMode(Mode m) { mode_ = m; }
  /// Where the head is now (units).
  [[nodiscard]] std::pair<int, int> panTiltUnitsNow() const;
  [[nodiscard]] int commandsReceived() const { return commands_; }

 private:
  void run();
  void handle(const visca::Packet& p);
  void reply(const visca::Packet& p);

  int address_;
  int master_ = -1;
  std::string slave_;
  std::atomic<Mode> mode_{Mode::kNormal};
  std::atomic<bool> stop_{false};
  std::atomic<int> commands_{0};
  mutable std::mutex m_;
  struct Axis {
    double from = 0.0;  ///< units
    double to = 0.0;
    double rate = 1.0;  ///< units per second
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    [[nodiscard]] double now() const;
    [[nodiscard]] bool arrived() const;
  };
  Axis pan_;
  Axis tilt_;
  Axis zoom_;
  bool completion_due_ = false;
  int completion_socket_ = 1;
  std::thread thread_;
};

}  // namespace avsa::drivers
