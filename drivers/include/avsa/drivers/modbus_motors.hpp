#pragma once
// The robot's joint motor controller over Modbus (libmodbus; TCP or RTU on a serial port), with
// the register map of docs/hardware.md, commands clamped to the model's joint limits, a watchdog
// that commands hold when the loop stalls, and an emulator of the controller for tests.
#include <array>
#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <thread>

#include "avsa/robot/types.hpp"

struct _modbus;
struct _modbus_mapping_t;

namespace avsa::drivers {

/// Register map (holding registers), joint j at base 8 j, j in the order of robot::Joint.
namespace motor_registers {
inline constexpr int kStride = 8;
inline constexpr int kTarget = 0;      ///< int16, centidegrees
inline constexpr int kPosition = 1;    ///< int16, centidegrees (measured; read only)
inline constexpr int kSpeedLimit = 2;  ///< uint16, centidegrees per second
inline constexpr int kMoving = 3;      ///< 0 / 1 (read only)
inline constexpr int kFault = 4;       ///< 0 none, 1 over-current, 2 over-temperature, 3 stall
inline constexpr int kHold = 5;        ///< write 1: stop where it is (target := position)
inline constexpr int kCount = robot::kJointCount * kStride;
}  // namespace motor_registers

/// The joints in a block of the controller's registers (motor_registers, kCount of them):
/// positions and targets in radians, moving flags; throws avsa::Error for another count.
robot::JointState decodeJointRegisters(std::span<const std::uint16_t> registers);

struct ModbusMotorConfig {
  std::string tcp_host;  ///< TCP when set (e.g. 127.0.0.1) ...
  int tcp_port = 502;
  std::string rtu_device;  ///< ... else RTU on this serial device
  int rtu_baud = 115200;
  int slave = 1;
  int timeout_ms = 200;
  int watchdog_ms = 500;  ///< hold when no call reached the controller for this long; 0: off
  /// Joint limits (radians), models/sig.xml's ranges in robot::Joint order.
  std::array<double, robot::kJointCount> lower{-1.5708, -0.7854, -0.5236, -0.2618,
                                               -0.5236, -0.2618, -0.5236, -0.2618};
  std::array<double, robot::kJointCount> upper{1.5708, 0.7854, 0.3491, 0.2618,
                                               0.5236, 0.2618, 0.5236, 0.2618};
};

class ModbusMotors {
 public:
  /// Connects. Throws avsa::Error naming the device and libmodbus's reason.
  explicit ModbusMotors(ModbusMotorConfig config);
  ~ModbusMotors();
  ModbusMotors(const ModbusMotors&) = delete;
  ModbusMotors& operator=(const ModbusMotors&) = delete;

  /// New targets (radians) for the joints given, clamped to the joint limits. On a timeout, a
  /// malformed reply or a Modbus exception: commands hold, then throws avsa::Error.
  void setTargets(const std::array<std::optional<double>, robot::kJointCount>& rad);
  /// Positions, moving flags and faults of every joint (a fault is an error, after hold).
  [[nodiscard]] robot::JointState read();
  /// Every joint stops where it is. Best effort: returns false if the controller did not take it.
  bool hold();
  [[nodiscard]] int holdsSent() const { return holds_; }

 private:
  template <class F>
  void guarded(const char* what, F&& f);
  void kick();
  std::string where() const;

  ModbusMotorConfig c_;
  _modbus* ctx_ = nullptr;
  std::mutex m_;
  std::atomic<int> holds_{0};
  std::atomic<bool> stop_{false};
  std::atomic<std::chrono::steady_clock::rep> last_call_{0};
  std::atomic<bool> held_by_watchdog_{false};
  std::thread watchdog_;
};

/// A motor controller on loopback TCP, or on RTU over a pair of pseudo-terminals: joints move
/// toward their targets at their speed limits; it can be told to ignore requests (timeouts) or
/// to answer with an exception.
class ModbusMotorEmulator {
 public:
  enum class Mode { kNormal, kSilent, kException };
  enum class Transport { kTcp, kRtu };
  /// kTcp: listens on 127.0.0.1 at a free port. kRtu: serves slave 1 on one pseudo-terminal,
  /// bridged to another whose path rtuDevice() gives to the client.
  explicit ModbusMotorEmulator(Transport transport = Transport::kTcp);
  ~ModbusMotorEmulator();
  ModbusMotorEmulator(const ModbusMotorEmulator&) = delete;
  ModbusMotorEmulator& operator=(const ModbusMotorEmulator&) = delete;
  [[nodiscard]] int port() const { return port_; }
  [[nodiscard]] const std::string& rtuDevice() const { return client_device_; }
  /// The next `n` requests get `m` (then it is normal again).
  void failNext(int n, Mode m);
  [[nodiscard]] int holdsReceived() const { return holds_; }
  /// A joint's position now (radians).
  [[nodiscard]] double position(robot::Joint j);

 private:
  void run();
  void serve(const std::uint8_t* query, int n, _modbus_mapping_t* map);
  void bridge();
  void step();

  Transport transport_;
  int port_ = 0;
  std::array<int, 2> pty_masters_{-1, -1};  ///< RTU: the server's and the client's
  std::string client_device_;
  std::thread bridge_;
  _modbus* ctx_ = nullptr;
  int listen_socket_ = -1;
  std::atomic<bool> stop_{false};
  std::atomic<int> fail_n_{0};
  std::atomic<Mode> fail_mode_{Mode::kNormal};
  std::atomic<int> holds_{0};
  std::mutex m_;
  std::array<double, robot::kJointCount> pos_{};  ///< centidegrees
  std::array<std::uint16_t, motor_registers::kCount> regs_{};
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
  std::thread thread_;
};

}  // namespace avsa::drivers
