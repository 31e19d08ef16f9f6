#include "avsa/robot/session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include "avsa/robot/image_file.hpp"

#include "avsa/common/atomic_file.hpp"
#include "avsa/common/error.hpp"
#include "avsa/robot/wav.hpp"

namespace avsa::robot {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// A whole number of a JSON field (a float, or one beyond the type's range, is an error: the
/// conversion of 1.7e51 to int is undefined).
template <typename Int>
Int wholeNumber(const json& j, const char* key) {
  const json& v = j.at(key);
  if (!v.is_number_integer() ||
      (v.is_number_unsigned()
           ? v.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<Int>::max())
           : (v.get<std::int64_t>() < std::numeric_limits<Int>::min() ||
              v.get<std::int64_t>() > std::numeric_limits<Int>::max())))
    throw json::type_error::create(302, std::string(key) + ": expected a whole number in range",
                                   &v);
  return static_cast<Int>(v.is_number_unsigned() ? static_cast<std::int64_t>(v.get<std::uint64_t>())
                                                 : v.get<std::int64_t>());
}

constexpr int kFormat = 1;

json stateJson(const JointState& q) {
  json j = {{"t", q.t}, {"zoom_left", q.zoom_left}, {"zoom_right", q.zoom_right}};
  j["position"] = q.position;
  j["velocity"] = q.velocity;
  j["target"] = q.target;
  j["moving"] = q.moving;
  return j;
}

JointState stateFrom(const json& j) {
  JointState q;
  q.t = j.at("t").get<double>();
  q.position = j.at("position").get<std::array<double, kJointCount>>();
  q.velocity = j.at("velocity").get<std::array<double, kJointCount>>();
  q.target = j.at("target").get<std::array<double, kJointCount>>();
  q.moving = j.at("moving").get<std::array<bool, kJointCount>>();
  q.zoom_left = j.at("zoom_left").get<double>();
  q.zoom_right = j.at("zoom_right").get<double>();
  return q;
}

json cameraJson(const CameraImage& c) {
  const auto& k = c.intrinsics;
  json j = {{"camera", c.camera}, {"width", k.width}, {"height", k.height}, {"fx", k.fx},
            {"fy", k.fy},         {"cx", k.cx},       {"cy", k.cy},         {"zoom", c.zoom}};
  const Eigen::Matrix4d m = c.world_from_camera.matrix();
  std::vector<double> rows;
  for (int r = 0; r < 3; ++r) {
    for (int col = 0; col < 4; ++col) rows.push_back(m(r, col));
  }
  j["world_from_camera_3x4"] = rows;
  return j;
}

CameraImage cameraFrom(const json& j) {
  CameraImage c;
  c.camera = j.at("camera").get<std::string>();
  c.intrinsics = {wholeNumber<int>(j, "width"), wholeNumber<int>(j, "height"),
                  j.at("fx").get<double>(),     j.at("fy").get<double>(),
                  j.at("cx").get<double>(),     j.at("cy").get<double>()};
  c.zoom = j.at("zoom").get<double>();
  const auto rows = j.at("world_from_camera_3x4").get<std::vector<double>>();
  if (rows.size() != 12) throw Error("world_from_camera_3x4: expected 12 numbers");
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int col = 0; col < 4; ++col) m(r, col) = rows[static_cast<std::size_t>(4 * r + col)];
  }
  c.world_from_camera.matrix() = m;
  return c;
}

std::string framePath(std::uint64_t seq, const std::string& camera) {
  char b[64];
  std::snprintf(b, sizeof(b), "frames/%06llu_%s.png", static_cast<unsigned long long>(seq),
                camera.c_str());
  return b;
}

void writePng(const fs::path& path, const cv::Mat& rgb) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", bgr, png)) throw Error(path.string() + ": PNG encoding failed");
  writeFileAtomically(path, png);
}

/// A sample index or count of a recording: a whole number from 0 to 2^40 (about 260 days at
/// 48 kHz), so that sums of them cannot overflow.
std::int64_t sampleIndex(const json& j, const fs::path& file, const std::string& field) {
  constexpr std::int64_t kMax = std::int64_t{1} << 40;
  if (!j.is_number_integer() || j.get<std::int64_t>() < 0 || j.get<std::int64_t>() > kMax ||
      (j.is_number_unsigned() && j.get<std::uint64_t>() > static_cast<std::uint64_t>(kMax)))
    throw Error(file.string() + ": " + field + ": expected a whole number of samples, 0 to 2^40");
  return j.get<std::int64_t>();
}

}  // namespace

RecordingRobot::RecordingRobot(RobotIO& inner, fs::path dir, const Eigen::Vector3d& origin,
                               std::string backend)
    : inner_(inner), dir_(std::move(dir)), origin_(origin), backend_(std::move(backend)) {
  if (fs::exists(dir_) && !fs::is_empty(dir_))
    throw Error(dir_.string() + ": the recording folder exists and is not empty");
  fs::create_directories(dir_ / "frames");
  frames_.open(dir_ / "frames.jsonl");
  joints_.open(dir_ / "joints.jsonl");
  commands_.open(dir_ / "commands.jsonl");
  blocks_.open(dir_ / "audio_blocks.jsonl");
  if (!frames_ || !joints_ || !commands_ || !blocks_)
    throw Error(dir_.string() + ": cannot write the recording");
  joints_ << stateJson(inner_.jointState()).dump() << '\n';
}

RecordingRobot::~RecordingRobot() {
  try {
    close();
  } catch (const std::exception&) {  // a destructor must not throw; close() reports otherwise
  }
}

StereoFrame RecordingRobot::captureStereo() {
  StereoFrame f = inner_.captureStereo();
  writePng(dir_ / framePath(frame_count_, "left"), f.left.rgb);
  writePng(dir_ / framePath(frame_count_, "right"), f.right.rgb);
  frames_ << json({{"t", f.t},
                   {"sequence", f.sequence},
                   {"index", frame_count_},
                   {"left", cameraJson(f.left)},
                   {"right", cameraJson(f.right)}})
                 .dump()
          << '\n';
  ++frame_count_;
  return f;
}

void RecordingRobot::command(const GazeCommand& c) {
  json j = {{"t", inner_.now()}};
  const auto put = [&](const char* k, const std::optional<double>& v) {
    if (v) j[k] = *v;
  };
  put("body_yaw", c.body_yaw);
  put("neck_pan", c.neck_pan);
  put("neck_tilt", c.neck_tilt);
  put("neck_roll", c.neck_roll);
  put("camera_pan", c.camera_pan);
  put("camera_tilt", c.camera_tilt);
  put("zoom", c.zoom);
  commands_ << j.dump() << '\n';
  inner_.command(c);
}

JointState RecordingRobot::jointState() const {
  return inner_.jointState();
}

void RecordingRobot::advance(double seconds) {
  inner_.advance(seconds);
  joints_ << stateJson(inner_.jointState()).dump() << '\n';
}

AudioBlock RecordingRobot::readAudio() {
  AudioBlock b = inner_.readAudio();
  if (audio_.frames() == 0) audio_.first_sample = b.first_sample;
  if (b.first_sample != audio_.first_sample + static_cast<std::int64_t>(audio_.frames()))
    throw Error("recording: audio blocks are not contiguous");
  for (int c = 0; c < AudioBlock::kChannels; ++c) {
    auto& dst = audio_.channels[static_cast<std::size_t>(c)];
    const auto& src = b.channels[static_cast<std::size_t>(c)];
    dst.insert(dst.end(), src.begin(), src.end());
  }
  audio_.clipped = audio_.clipped || b.clipped;
  // The block boundaries, so that a replay hands out the same blocks.
  blocks_ << json({{"t", inner_.now()}, {"first_sample", b.first_sample}, {"frames", b.frames()}})
                 .dump()
          << '\n';
  return b;
}

void RecordingRobot::close() {
  if (closed_) return;
  closed_ = true;
  frames_.close();
  joints_.close();
  commands_.close();
  blocks_.close();
  writeAudioWavAtomically(dir_ / "audio.wav", audio_);
  const json s = {{"format", kFormat},
                  {"backend", backend_},
                  {"report_origin_world_m", {origin_.x(), origin_.y(), origin_.z()}},
                  {"frames", frame_count_},
                  {"audio_first_sample", audio_.first_sample},
                  {"audio_frames", audio_.frames()},
                  {"duration_s", inner_.now()}};
  writeFileAtomically(dir_ / "session.json", s.dump(2) + "\n");
}

namespace {

/// The lines of a JSON-lines file, one at a time (blank lines skipped).
class JsonLines {
 public:
  explicit JsonLines(fs::path file) : file_(std::move(file)), in_(file_) {
    if (!in_) throw Error(file_.string() + ": cannot read (not a recorded session?)");
  }
  std::optional<json> next() {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      try {
        return json::parse(line);
      } catch (const json::exception& e) {
        throw Error(file_.string() + ":" + std::to_string(line_) + ": not JSON (" + e.what() + ")");
      }
    }
    return std::nullopt;
  }
  [[nodiscard]] const fs::path& file() const { return file_; }
  [[nodiscard]] int line() const { return line_; }

 private:
  fs::path file_;
  std::ifstream in_;
  int line_ = 0;
};

struct FrameMeta {
  Timestamp t = 0.0;
  std::uint64_t sequence = 0;
  CameraImage left;
  CameraImage right;
};

FrameMeta frameFrom(const json& j, const JsonLines& src, std::size_t index) {
  try {
    FrameMeta m;
    m.t = j.at("t").get<double>();
    m.sequence = static_cast<std::uint64_t>(wholeNumber<std::int64_t>(j, "sequence"));
    m.left = cameraFrom(j.at("left"));
    m.right = cameraFrom(j.at("right"));
    return m;
  } catch (const json::exception& e) {
    throw Error(src.file().string() + ":" + std::to_string(src.line()) + ": frame " +
                std::to_string(index) + ": " + e.what());
  }
}

JointState jointFrom(const json& j, const JsonLines& src, std::size_t index) {
  try {
    return stateFrom(j);
  } catch (const json::exception& e) {
    throw Error(src.file().string() + ":" + std::to_string(src.line()) + ": state " +
                std::to_string(index) + ": " + e.what());
  }
}

std::pair<std::int64_t, std::int64_t> blockFrom(const json& j, const JsonLines& src,
                                                std::size_t index) {
  const std::string b = "block " + std::to_string(index) + ": ";
  try {
    return {sampleIndex(j.at("first_sample"), src.file(), b + "first_sample"),
            sampleIndex(j.at("frames"), src.file(), b + "frames")};
  } catch (const json::exception& e) {
    throw Error(src.file().string() + ":" + std::to_string(src.line()) + ": " + b + e.what());
  }
}

}  // namespace

struct ReplayRobot::Streams {
  explicit Streams(const fs::path& dir)
      : frames(dir / "frames.jsonl"),
        joints(dir / "joints.jsonl"),
        blocks(dir / "audio_blocks.jsonl"),
        audio(dir / "audio.wav") {}
  JsonLines frames;
  JsonLines joints;
  JsonLines blocks;
  AudioWavStream audio;
  std::deque<JointState> window;  ///< front: the last state at or before now; then later ones
  std::size_t joints_read = 0;
  std::size_t blocks_read = 0;
  bool joints_done = false;
  bool readJoint() {
    if (joints_done) return false;
    const auto j = joints.next();
    if (!j) {
      joints_done = true;
      return false;
    }
    window.push_back(jointFrom(*j, joints, joints_read++));
    return true;
  }
};

ReplayRobot::~ReplayRobot() = default;

ReplayRobot::ReplayRobot(const fs::path& dir) : dir_(dir) {
  const fs::path sf = dir / "session.json";
  std::ifstream in(sf);
  if (!in) throw Error(sf.string() + ": cannot read (not a recorded session: avsa run --record)");
  json s;
  try {
    s = json::parse(in);
    if (!s.is_object()) throw Error(sf.string() + ": expected a JSON object (a session header)");
    if (wholeNumber<int>(s, "format") != kFormat)
      throw Error(sf.string() + ": format: expected " + std::to_string(kFormat));
    const auto o = s.at("report_origin_world_m").get<std::vector<double>>();
    if (o.size() != 3) throw Error(sf.string() + ": report_origin_world_m: expected 3 numbers");
    origin_ = {o[0], o[1], o[2]};
    duration_ = s.at("duration_s").get<double>();
    audio_first_sample_ =
        sampleIndex(s.value("audio_first_sample", json(0)), sf, "audio_first_sample");
  } catch (const json::exception& e) {
    throw Error(sf.string() + ": " + e.what());
  }
  // Every line is checked now, in one pass that keeps nothing, so that a damaged session is an
  // error before the replay starts; the replay then reads the files again as it goes.
  {
    Streams check(dir);
    for (std::size_t k = 0; const auto j = check.frames.next(); ++k)
      (void)frameFrom(*j, check.frames, k);
    std::optional<double> first_t;
    double prev = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; const auto j = check.joints.next(); ++k) {
      const auto q = jointFrom(*j, check.joints, k);
      if (!(q.t >= prev))
        throw Error(check.joints.file().string() + ":" + std::to_string(check.joints.line()) +
                    ": state " + std::to_string(k) + ": t: expected times in ascending order");
      prev = q.t;
      if (!first_t) first_t = q.t;
    }
    if (!first_t) throw Error(check.joints.file().string() + ": no joint states");
    last_joint_t_ = prev;
    for (std::size_t k = 0; const auto j = check.blocks.next(); ++k) {
      const auto [first, frames] = blockFrom(*j, check.blocks, k);
      const auto from = first - audio_first_sample_;
      if (from < 0 || from + frames > check.audio.frames())
        throw Error(check.blocks.file().string() + ":" + std::to_string(check.blocks.line()) +
                    ": block " + std::to_string(k) + ": expected samples within audio.wav");
    }
  }
  streams_ = std::make_unique<Streams>(dir);
  next_sample_ = audio_first_sample_;
  streams_->readJoint();
  t_ = streams_->window.front().t;
  settleJoints();
}

void ReplayRobot::settleJoints() {
  auto& w = streams_->window;
  // Enough states to see past now, then drop those that a later one at or before now replaces.
  while (w.back().t <= t_ + 1e-9 && streams_->readJoint()) {
  }
  while (w.size() >= 2 && w[1].t <= t_ + 1e-9) w.pop_front();
}

bool ReplayRobot::finished() const {
  return t_ >= last_joint_t_ - 1e-9;
}

void ReplayRobot::advance(double seconds) {
  // The recorded clock after this advance (the live run's exact times, not a re-summed one).
  const auto& w = streams_->window;
  if (w.size() < 2)
    throw Error(dir_.string() + ": the recording ends at " + std::to_string(last_joint_t_) + " s");
  const double next = w[1].t;
  if (std::abs(next - (t_ + seconds)) > 1e-6)
    throw Error(dir_.string() + ": replay advanced by " + std::to_string(seconds) +
                " s, but the recording's next step ends at " + std::to_string(next) + " s");
  t_ = next;
  settleJoints();
}

JointState ReplayRobot::jointState() const {
  return streams_->window.front();  // the last state at or before now (the first is at the start)
}

StereoFrame ReplayRobot::captureStereo() {
  const auto j = streams_->frames.next();
  if (!j) throw Error(dir_.string() + ": no more recorded frames");
  const auto m = frameFrom(*j, streams_->frames, next_frame_);
  if (std::abs(m.t - t_) > 1e-3)
    throw Error(dir_.string() + ": the next recorded frame is at " + std::to_string(m.t) +
                " s, the replay asks at " + std::to_string(t_) + " s");
  StereoFrame f;
  f.t = m.t;
  f.sequence = m.sequence;
  f.left = m.left;
  f.right = m.right;
  for (auto* c : {&f.left, &f.right}) {
    const fs::path p = dir_ / framePath(next_frame_, c->camera);
    c->rgb = readRgbImage(p);
  }
  ++next_frame_;
  return f;
}

AudioBlock ReplayRobot::readAudio() {
  // The live run's next block, sample for sample.
  const auto j = streams_->blocks.next();
  if (!j) throw Error(dir_.string() + ": no more recorded audio");
  const auto [first, frames] = blockFrom(*j, streams_->blocks, streams_->blocks_read++);
  if (first != next_sample_)
    throw Error(dir_.string() + ": audio_blocks.jsonl does not match audio.wav");
  AudioBlock b;
  streams_->audio.read(first - audio_first_sample_, frames, b);
  b.first_sample = first;
  next_sample_ = first + frames;
  return b;
}

}  // namespace avsa::robot
