#include "avsa/drivers/modbus_motors.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <modbus/modbus.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>

#include "avsa/common/error.hpp"

namespace avsa::drivers {
namespace {

namespace reg = motor_registers;
using robot::Joint;

constexpr double kCentidegPerRad = 18000.0 / M_PI;

std::int16_t toCentideg(double rad) {
  return static_cast<std::int16_t>(
      std::lround(std::clamp(rad * kCentidegPerRad, -32767.0, 32767.0)));
}

double fromCentideg(std::uint16_t v) {
  return static_cast<std::int16_t>(v) / kCentidegPerRad;
}

std::string faultText(int code) {
  switch (code) {
    case 1:
      return "over-current";
    case 2:
      return "over-temperature";
    case 3:
      return "stall";
    default:
      return "fault " + std::to_string(code);
  }
}

int freeLoopbackPort() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof(a);
  if (s < 0 || ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0 ||
      ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    if (s >= 0) ::close(s);
    throw Error("Modbus emulator: no free loopback port");
  }
  ::close(s);
  return ntohs(a.sin_port);
}

}  // namespace

ModbusMotors::ModbusMotors(ModbusMotorConfig config) : c_(std::move(config)) {
  ctx_ = c_.tcp_host.empty() ? modbus_new_rtu(c_.rtu_device.c_str(), c_.rtu_baud, 'N', 8, 1)
                             : modbus_new_tcp(c_.tcp_host.c_str(), c_.tcp_port);
  if (ctx_ == nullptr)
    throw Error(where() + ": cannot create the Modbus context: " + modbus_strerror(errno));
  modbus_set_slave(ctx_, c_.slave);
  modbus_set_response_timeout(ctx_, static_cast<std::uint32_t>(c_.timeout_ms / 1000),
                              static_cast<std::uint32_t>((c_.timeout_ms % 1000) * 1000));
  if (modbus_connect(ctx_) != 0) {
    const std::string e = modbus_strerror(errno);
    modbus_free(ctx_);
    ctx_ = nullptr;
    throw Error(where() + ": cannot connect to the motor controller: " + e);
  }
  kick();
  if (c_.watchdog_ms > 0) {
    watchdog_ = std::thread([this] {
      while (!stop_) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        const auto last = std::chrono::steady_clock::time_point(
            std::chrono::steady_clock::duration(last_call_.load()));
        if (!held_by_watchdog_ &&
            std::chrono::steady_clock::now() - last > std::chrono::milliseconds(c_.watchdog_ms)) {
          std::lock_guard<std::mutex> lock(m_);
          hold();  // the loop stalled: stop every joint where it is
          held_by_watchdog_ = true;
        }
      }
    });
  }
}

ModbusMotors::~ModbusMotors() {
  stop_ = true;
  if (watchdog_.joinable()) watchdog_.join();
  if (ctx_ != nullptr) {
    modbus_close(ctx_);
    modbus_free(ctx_);
  }
}

std::string ModbusMotors::where() const {
  return c_.tcp_host.empty() ? c_.rtu_device
                             : "modbus-tcp://" + c_.tcp_host + ":" + std::to_string(c_.tcp_port);
}

void ModbusMotors::kick() {
  last_call_ = std::chrono::steady_clock::now().time_since_epoch().count();
  held_by_watchdog_ = false;
}

template <class F>
void ModbusMotors::guarded(const char* what, F&& f) {
  std::lock_guard<std::mutex> lock(m_);
  kick();
  if (f() >= 0) return;
  const std::string e = modbus_strerror(errno);
  hold();  // a safe stop before the error goes up
  throw Error(where() + ": " + what + ": " + e + " (motors commanded to hold)");
}

void ModbusMotors::setTargets(const std::array<std::optional<double>, robot::kJointCount>& rad) {
  for (int j = 0; j < robot::kJointCount; ++j) {
    const auto& t = rad[static_cast<std::size_t>(j)];
    if (!t) continue;
    const double v = std::clamp(*t, c_.lower[static_cast<std::size_t>(j)],
                                c_.upper[static_cast<std::size_t>(j)]);
    guarded("writing a target", [&] {
      return modbus_write_register(ctx_, j * reg::kStride + reg::kTarget,
                                   static_cast<std::uint16_t>(toCentideg(v)));
    });
  }
}

robot::JointState decodeJointRegisters(std::span<const std::uint16_t> r) {
  if (r.size() != static_cast<std::size_t>(reg::kCount))
    throw Error("motor controller: " + std::to_string(r.size()) + " registers; expected " +
                std::to_string(reg::kCount));
  robot::JointState q;
  for (int j = 0; j < robot::kJointCount; ++j) {
    const auto b = static_cast<std::size_t>(j * reg::kStride);
    q.position[static_cast<std::size_t>(j)] = fromCentideg(r[b + reg::kPosition]);
    q.target[static_cast<std::size_t>(j)] = fromCentideg(r[b + reg::kTarget]);
    q.moving[static_cast<std::size_t>(j)] = r[b + reg::kMoving] != 0;
  }
  return q;
}

robot::JointState ModbusMotors::read() {
  std::array<std::uint16_t, reg::kCount> r{};
  guarded("reading the joints",
          [&] { return modbus_read_registers(ctx_, 0, reg::kCount, r.data()); });
  for (int j = 0; j < robot::kJointCount; ++j) {
    const auto b = static_cast<std::size_t>(j * reg::kStride);
    if (r[b + reg::kFault] != 0) {
      std::lock_guard<std::mutex> lock(m_);
      hold();
      throw Error(where() + ": joint " +
                  std::string(robot::kJointNames[static_cast<std::size_t>(j)]) + " reports " +
                  faultText(r[b + reg::kFault]) + " (motors commanded to hold)");
    }
  }
  robot::JointState q = decodeJointRegisters(r);
  q.t = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  return q;
}

bool ModbusMotors::hold() {
  bool ok = true;
  for (int j = 0; j < robot::kJointCount; ++j)
    ok = modbus_write_register(ctx_, j * reg::kStride + reg::kHold, 1) >= 0 && ok;
  if (ok) ++holds_;
  return ok;
}

// --- the emulator ---

namespace {

/// A pseudo-terminal in raw mode: its master fd and its slave's path.
std::pair<int, std::string> rawPty() {
  const int m = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (m < 0 || ::grantpt(m) != 0 || ::unlockpt(m) != 0)
    throw Error("Modbus emulator: cannot create a pseudo-terminal");
  termios t{};
  ::tcgetattr(m, &t);
  ::cfmakeraw(&t);
  ::tcsetattr(m, TCSANOW, &t);
  return {m, ::ptsname(m)};
}

}  // namespace

ModbusMotorEmulator::ModbusMotorEmulator(Transport transport) : transport_(transport) {
  if (transport_ == Transport::kTcp) {
    port_ = freeLoopbackPort();
    ctx_ = modbus_new_tcp("127.0.0.1", port_);
    if (ctx_ == nullptr) throw Error("Modbus emulator: cannot create the context");
    listen_socket_ = modbus_tcp_listen(ctx_, 1);
    if (listen_socket_ < 0) {
      modbus_free(ctx_);
      throw Error("Modbus emulator: cannot listen on port " + std::to_string(port_));
    }
  } else {
    const auto [server_master, server_slave] = rawPty();
    const auto [client_master, client_slave] = rawPty();
    pty_masters_ = {server_master, client_master};
    client_device_ = client_slave;
    ctx_ = modbus_new_rtu(server_slave.c_str(), 115200, 'N', 8, 1);
    if (ctx_ == nullptr || modbus_set_slave(ctx_, 1) != 0 || modbus_connect(ctx_) != 0)
      throw Error("Modbus emulator: cannot serve RTU on " + server_slave);
    modbus_set_indication_timeout(ctx_, 0, 50000);  // wake up to notice the end
    bridge_ = std::thread([this] { bridge(); });
  }
  for (int j = 0; j < robot::kJointCount; ++j)
    regs_[static_cast<std::size_t>(j * motor_registers::kStride + motor_registers::kSpeedLimit)] =
        6000;
  thread_ = std::thread([this] { run(); });
}

void ModbusMotorEmulator::bridge() {
  // The wire between the two pseudo-terminals.
  std::uint8_t buf[256];
  while (!stop_) {
    pollfd fds[2] = {{pty_masters_[0], POLLIN, 0}, {pty_masters_[1], POLLIN, 0}};
    if (::poll(fds, 2, 20) <= 0) continue;
    for (int i = 0; i < 2; ++i) {
      if ((fds[i].revents & POLLIN) == 0) continue;
      const auto n = ::read(pty_masters_[static_cast<std::size_t>(i)], buf, sizeof(buf));
      if (n > 0 && ::write(pty_masters_[static_cast<std::size_t>(1 - i)], buf,
                           static_cast<std::size_t>(n)) < 0) {
        // The other side is closed: the bytes are lost, as on a cut line.
      }
    }
  }
}

ModbusMotorEmulator::~ModbusMotorEmulator() {
  stop_ = true;
  if (transport_ == Transport::kTcp) {
    ::shutdown(listen_socket_, SHUT_RDWR);
    const int s = modbus_get_socket(ctx_);
    if (s >= 0) ::shutdown(s, SHUT_RDWR);
  }
  if (thread_.joinable()) thread_.join();
  if (bridge_.joinable()) bridge_.join();
  if (listen_socket_ >= 0) ::close(listen_socket_);
  modbus_close(ctx_);
  modbus_free(ctx_);
  for (int m : pty_masters_) {
    if (m >= 0) ::close(m);
  }
}

void ModbusMotorEmulator::failNext(int n, Mode m) {
  fail_mode_ = m;
  fail_n_ = n;
}

double ModbusMotorEmulator::position(Joint j) {
  std::lock_guard<std::mutex> lock(m_);
  step();
  return pos_[static_cast<std::size_t>(robot::index(j))] / kCentidegPerRad;
}

void ModbusMotorEmulator::step() {
  const auto now = std::chrono::steady_clock::now();
  const double dt = std::chrono::duration<double>(now - last_).count();
  last_ = now;
  for (int j = 0; j < robot::kJointCount; ++j) {
    const auto b = static_cast<std::size_t>(j * motor_registers::kStride);
    if (regs_[b + motor_registers::kHold] != 0) {
      regs_[b + motor_registers::kTarget] = static_cast<std::uint16_t>(
          static_cast<std::int16_t>(std::lround(pos_[static_cast<std::size_t>(j)])));
      regs_[b + motor_registers::kHold] = 0;
    }
    const double target = static_cast<std::int16_t>(regs_[b + motor_registers::kTarget]);
    auto& p = pos_[static_cast<std::size_t>(j)];
    const double step = regs_[b + motor_registers::kSpeedLimit] * dt;
    p += std::clamp(target - p, -step, step);
    regs_[b + motor_registers::kPosition] =
        static_cast<std::uint16_t>(static_cast<std::int16_t>(std::lround(p)));
    regs_[b + motor_registers::kMoving] = std::abs(target - p) > 0.5 ? 1 : 0;
  }
}

void ModbusMotorEmulator::serve(const std::uint8_t* query, int n, modbus_mapping_t* map) {
  if (fail_n_ > 0) {
    --fail_n_;
    if (fail_mode_ == Mode::kException)
      modbus_reply_exception(ctx_, query, MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS);
    return;  // kSilent: no answer
  }
  std::lock_guard<std::mutex> lock(m_);
  step();
  std::copy(regs_.begin(), regs_.end(), map->tab_registers);
  modbus_reply(ctx_, query, n, map);
  for (int j = 0; j < robot::kJointCount; ++j) {
    const auto b = static_cast<std::size_t>(j * motor_registers::kStride);
    // Writable: target, speed limit, hold; the rest is the controller's.
    regs_[b + motor_registers::kTarget] = map->tab_registers[b + motor_registers::kTarget];
    regs_[b + motor_registers::kSpeedLimit] = map->tab_registers[b + motor_registers::kSpeedLimit];
    if (map->tab_registers[b + motor_registers::kHold] != 0) {
      regs_[b + motor_registers::kHold] = 1;
      if (j == 0) ++holds_;
    }
  }
  step();
}

void ModbusMotorEmulator::run() {
  modbus_mapping_t* map = modbus_mapping_new(0, 0, motor_registers::kCount, 0);
  std::uint8_t query[MODBUS_TCP_MAX_ADU_LENGTH];
  if (transport_ == Transport::kRtu) {
    while (!stop_) {
      const int n = modbus_receive(ctx_, query);
      if (n > 0) serve(query, n, map);
    }
  } else {
    while (!stop_) {
      int listen = listen_socket_;
      if (modbus_tcp_accept(ctx_, &listen) < 0) break;
      while (!stop_) {
        const int n = modbus_receive(ctx_, query);
        if (n < 0) break;  // the client went away
        if (n > 0) serve(query, n, map);
      }
      const int s = modbus_get_socket(ctx_);
      if (s >= 0) ::close(s);
      modbus_set_socket(ctx_, -1);
    }
  }
  modbus_mapping_free(map);
}

}  // namespace avsa::drivers
