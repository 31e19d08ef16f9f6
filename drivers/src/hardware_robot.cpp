#include "avsa/drivers/hardware_robot.hpp"

#include <cmath>
#include <thread>

#include "avsa/common/error.hpp"
#include "avsa/common/yaml_reader.hpp"
#include "avsa/robot/frames.hpp"

namespace avsa::drivers {
namespace {

using robot::Joint;

/// The optical frame (x right, y down, z forward) of a camera at `side` (+1 left, -1 right)
/// of the cyclopean frame (x forward, y left, z up).
Eigen::Isometry3d opticalFrame(const Eigen::Isometry3d& cyclops, double side, double baseline) {
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(0, -1, 0);
  r.col(1) = Eigen::Vector3d(0, 0, -1);
  r.col(2) = Eigen::Vector3d(1, 0, 0);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(0, side * baseline / 2, 0);
  t.linear() = r;
  return cyclops * t;
}

}  // namespace

HardwareConfig HardwareConfig::load(const std::filesystem::path& file) {
  const auto root = yaml::load(file, "backend config file");
  const yaml::Reader r(file);
  r.onlyKeys(root, "config", {"cameras", "ptz", "microphones", "motors"});
  HardwareConfig c;
  const auto need = [&](const YAML::Node& n, const std::string& field) {
    if (!n || !n.IsMap()) r.fail(n ? n : root, field, "a mapping");
    return n;
  };
  const auto number = [&](const YAML::Node& n, const std::string& f) { return r.number(n, f); };
  const auto cams = need(root["cameras"], "cameras");
  r.onlyKeys(cams, "cameras", {"left", "right", "pairing_tolerance_s", "fovy_deg"});
  for (const auto& [name, cfg] : {std::pair{"left", &c.left}, std::pair{"right", &c.right}}) {
    cfg->source = r.text(cams[name], std::string("cameras.") + name);
    if (cams["fovy_deg"]) cfg->fovy_deg = number(cams["fovy_deg"], "cameras.fovy_deg");
  }
  if (cams["pairing_tolerance_s"])
    c.pairing_tolerance_s = number(cams["pairing_tolerance_s"], "cameras.pairing_tolerance_s");
  const auto ptz = need(root["ptz"], "ptz");
  r.onlyKeys(ptz, "ptz", {"left", "right", "address", "timeout_ms"});
  c.ptz_left.port = r.text(ptz["left"], "ptz.left");
  c.ptz_right.port = r.text(ptz["right"], "ptz.right");
  if (ptz["timeout_ms"]) {
    c.ptz_left.reply_timeout_ms = c.ptz_right.reply_timeout_ms =
        static_cast<int>(number(ptz["timeout_ms"], "ptz.timeout_ms"));
  }
  const auto mic = need(root["microphones"], "microphones");
  r.onlyKeys(mic, "microphones", {"pcm", "config_text", "channel_map", "format"});
  c.microphones.pcm = r.text(mic["pcm"], "microphones.pcm");
  if (mic["config_text"])
    c.microphones.config_text = r.text(mic["config_text"], "microphones.config_text");
  if (const auto m = mic["channel_map"]) {
    if (!m.IsSequence() || m.size() != 4)
      r.fail(m, "microphones.channel_map", "four device channels [extL, extR, intL, intR]");
    for (std::size_t i = 0; i < 4; ++i)
      c.microphones.channel_map[i] = static_cast<int>(number(m[i], "microphones.channel_map"));
  }
  if (mic["format"]) {
    const auto f = r.text(mic["format"], "microphones.format");
    if (f != "S16" && f != "S32") r.fail(mic["format"], "microphones.format", "S16 or S32");
    c.microphones.format =
        f == "S16" ? AlsaMicrophoneConfig::Format::kS16 : AlsaMicrophoneConfig::Format::kS32;
  }
  const auto mot = need(root["motors"], "motors");
  r.onlyKeys(
      mot, "motors",
      {"tcp_host", "tcp_port", "rtu_device", "rtu_baud", "slave", "timeout_ms", "watchdog_ms"});
  if (mot["tcp_host"]) c.motors.tcp_host = r.text(mot["tcp_host"], "motors.tcp_host");
  if (mot["tcp_port"])
    c.motors.tcp_port = static_cast<int>(number(mot["tcp_port"], "motors.tcp_port"));
  if (mot["rtu_device"]) c.motors.rtu_device = r.text(mot["rtu_device"], "motors.rtu_device");
  if (mot["rtu_baud"])
    c.motors.rtu_baud = static_cast<int>(number(mot["rtu_baud"], "motors.rtu_baud"));
  if (mot["slave"]) c.motors.slave = static_cast<int>(number(mot["slave"], "motors.slave"));
  if (mot["timeout_ms"])
    c.motors.timeout_ms = static_cast<int>(number(mot["timeout_ms"], "motors.timeout_ms"));
  if (mot["watchdog_ms"])
    c.motors.watchdog_ms = static_cast<int>(number(mot["watchdog_ms"], "motors.watchdog_ms"));
  if (c.motors.tcp_host.empty() == c.motors.rtu_device.empty())
    r.fail(mot, "motors", "one of tcp_host or rtu_device");
  return c;
}

HardwareRobot::HardwareRobot(HardwareConfig config) : c_(std::move(config)) {
  // Motors first: if anything else is missing they are held on the way out.
  motors_ = std::make_unique<ModbusMotors>(c_.motors);
  try {
    cameras_ = std::make_unique<StereoCapture>(c_.left, c_.right, c_.pairing_tolerance_s);
    ptz_left_ = std::make_unique<ViscaCamera>(c_.ptz_left);
    ptz_right_ = std::make_unique<ViscaCamera>(c_.ptz_right);
    mics_ = std::make_unique<AlsaMicrophones>(c_.microphones);
    state_ = readState();
  } catch (...) {
    motors_->hold();
    throw;
  }
}

HardwareRobot::~HardwareRobot() {
  if (motors_) motors_->hold();  // a safe stop when the session ends, however it ends
}

robot::Timestamp HardwareRobot::now() const {
  // The session clock is the one advance() runs on: it never runs ahead of the wall clock
  // (advance sleeps until the wall clock reaches it) and never depends on how late this
  // process was scheduled, so an audio block holds the samples of its interval at any load.
  return clock_;
}

void HardwareRobot::advance(double seconds) {
  clock_ += seconds;
  std::this_thread::sleep_until(start_ +
                                std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                    std::chrono::duration<double>(clock_)));
  state_ = safely([&] { return readState(); });
}

robot::JointState HardwareRobot::jointState() const {
  return state_;
}

robot::JointState HardwareRobot::readState() const {
  auto q = motors_->read();
  q.t = now();
  const auto [pan, tilt] = ptz_left_->panTiltPosition();
  // VISCA pan is positive to the right; the joints (REP-103) turn positive to the left.
  for (Joint j : {Joint::kCamLeftPan, Joint::kCamRightPan})
    q.position[robot::index(j)] = -robot::degToRad(pan);
  for (Joint j : {Joint::kCamLeftTilt, Joint::kCamRightTilt})
    q.position[robot::index(j)] = -robot::degToRad(tilt);
  q.zoom_left = q.zoom_right = zoom_;
  return q;
}

template <class F>
auto HardwareRobot::safely(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (...) {
    motors_->hold();  // any device failing: a safe stop before the error goes up
    throw;
  }
}

void HardwareRobot::command(const robot::GazeCommand& command) {
  safely([&] { commandNow(command); });
}

void HardwareRobot::commandNow(const robot::GazeCommand& c) {
  std::array<std::optional<double>, robot::kJointCount> t{};
  t[robot::index(Joint::kBodyYaw)] = c.body_yaw;
  t[robot::index(Joint::kNeckPan)] = c.neck_pan;
  t[robot::index(Joint::kNeckTilt)] = c.neck_tilt;
  t[robot::index(Joint::kNeckRoll)] = c.neck_roll;
  motors_->setTargets(t);
  if (c.camera_pan || c.camera_tilt) {
    const auto q = jointState();
    const double pan = -robot::radToDeg(c.camera_pan.value_or(q[Joint::kCamLeftPan]));
    const double tilt = -robot::radToDeg(c.camera_tilt.value_or(q[Joint::kCamLeftTilt]));
    ptz_left_->panTilt(pan, tilt);
    ptz_right_->panTilt(pan, tilt);
  }
  if (c.zoom) {
    ptz_left_->zoom(*c.zoom);
    ptz_right_->zoom(*c.zoom);
    zoom_ = *c.zoom;
  }
}

robot::StereoFrame HardwareRobot::captureStereo() {
  return safely([&] { return captureNow(); });
}

robot::StereoFrame HardwareRobot::captureNow() {
  auto f = cameras_->next();
  if (!f)
    throw Error("cameras: the sources " + c_.left.source + " and " + c_.right.source +
                " have ended");
  const auto q = jointState();
  const auto cyc = kinematics_.cyclops(q);
  f->t = now();
  f->left.world_from_camera = opticalFrame(cyc, +1.0, c_.baseline_m);
  f->right.world_from_camera = opticalFrame(cyc, -1.0, c_.baseline_m);
  for (auto* img : {&f->left, &f->right}) {
    img->zoom = zoom_;
    const double fovy = 2.0 * std::atan(std::tan(robot::degToRad(c_.left.fovy_deg) / 2.0) / zoom_);
    img->intrinsics = robot::CameraIntrinsics::fromVerticalFov(fovy, img->rgb.cols, img->rgb.rows);
  }
  return *f;
}

robot::AudioBlock HardwareRobot::readAudio() {
  return safely([&] { return readAudioNow(); });
}

robot::AudioBlock HardwareRobot::readAudioNow() {
  // Every sample up to now on the session's clock (RobotIO's contract), in whole periods.
  robot::AudioBlock out;
  out.first_sample = mics_->nextSample();
  const auto due = static_cast<std::int64_t>(std::floor(now() * robot::AudioBlock::kSampleRate));
  while (mics_->nextSample() + mics_->periodFrames() <= due) {
    const auto b = mics_->read();
    if (out.frames() == 0) out.first_sample = b.first_sample;
    for (int c = 0; c < robot::AudioBlock::kChannels; ++c) {
      auto& dst = out.channels[static_cast<std::size_t>(c)];
      const auto& src = b.channels[static_cast<std::size_t>(c)];
      dst.insert(dst.end(), src.begin(), src.end());
    }
    out.clipped = out.clipped || b.clipped;
  }
  return out;
}

}  // namespace avsa::drivers
