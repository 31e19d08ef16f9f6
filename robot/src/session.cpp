#include "avsa/robot/session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include "avsa/robot/image_file.hpp"

#include "avsa/robot/atomic_file.hpp"
#include "avsa/robot/error.hpp"
#include "avsa/robot/wav.hpp"

namespace avsa::robot {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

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
  c.intrinsics = {j.at("width").get<int>(), j.at("height").get<int>(), j.at("fx").get<double>(),
                  j.at("fy").get<double>(), j.at("cx").get<double>(),  j.at("cy").get<double>()};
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

std::vector<json> readLines(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(file.string() + ": cannot read (not a recorded session?)");
  std::vector<json> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    try {
      out.push_back(json::parse(line));
    } catch (const json::exception& e) {
      throw Error(file.string() + ":" + std::to_string(n) + ": not JSON (" + e.what() + ")");
    }
  }
  return out;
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

ReplayRobot::ReplayRobot(const fs::path& dir) : dir_(dir) {
  const fs::path sf = dir / "session.json";
  std::ifstream in(sf);
  if (!in) throw Error(sf.string() + ": cannot read (not a recorded session: avsa run --record)");
  json s;
  std::int64_t audio_first = 0;
  try {
    s = json::parse(in);
    if (!s.is_object()) throw Error(sf.string() + ": expected a JSON object (a session header)");
    if (s.at("format").get<int>() != kFormat)
      throw Error(sf.string() + ": format: expected " + std::to_string(kFormat));
    const auto o = s.at("report_origin_world_m").get<std::vector<double>>();
    if (o.size() != 3) throw Error(sf.string() + ": report_origin_world_m: expected 3 numbers");
    origin_ = {o[0], o[1], o[2]};
    duration_ = s.at("duration_s").get<double>();
    audio_first = sampleIndex(s.value("audio_first_sample", json(0)), sf, "audio_first_sample");
  } catch (const json::exception& e) {
    throw Error(sf.string() + ": " + e.what());
  }
  for (const auto& j : readLines(dir / "frames.jsonl")) {
    try {
      FrameMeta m;
      m.t = j.at("t").get<double>();
      m.sequence = j.at("sequence").get<std::uint64_t>();
      m.left = cameraFrom(j.at("left"));
      m.right = cameraFrom(j.at("right"));
      frames_.push_back(m);
    } catch (const json::exception& e) {
      throw Error((dir / "frames.jsonl").string() + ": frame " + std::to_string(frames_.size()) +
                  ": " + e.what());
    }
  }
  for (const auto& j : readLines(dir / "joints.jsonl")) {
    try {
      joints_.push_back(stateFrom(j));
    } catch (const json::exception& e) {
      throw Error((dir / "joints.jsonl").string() + ": state " + std::to_string(joints_.size()) +
                  ": " + e.what());
    }
  }
  if (joints_.empty()) throw Error((dir / "joints.jsonl").string() + ": no joint states");
  for (const auto& j : readLines(dir / "audio_blocks.jsonl")) {
    try {
      const fs::path bf = dir / "audio_blocks.jsonl";
      const std::string b = "block " + std::to_string(blocks_.size()) + ": ";
      blocks_.emplace_back(sampleIndex(j.at("first_sample"), bf, b + "first_sample"),
                           sampleIndex(j.at("frames"), bf, b + "frames"));
    } catch (const json::exception& e) {
      throw Error((dir / "audio_blocks.jsonl").string() + ": block " +
                  std::to_string(blocks_.size()) + ": " + e.what());
    }
  }
  audio_ = readAudioWav(dir / "audio.wav");
  audio_.first_sample = audio_first;
  next_sample_ = audio_.first_sample;
  t_ = joints_.front().t;
}

bool ReplayRobot::finished() const {
  return t_ >= joints_.back().t - 1e-9;
}

void ReplayRobot::advance(double seconds) {
  // The recorded clock after this advance (the live run's exact times, not a re-summed one).
  const auto it = std::upper_bound(joints_.begin(), joints_.end(), t_ + 1e-9,
                                   [](double t, const JointState& q) { return t < q.t; });
  if (it == joints_.end())
    throw Error(dir_.string() + ": the recording ends at " + std::to_string(joints_.back().t) +
                " s");
  if (std::abs(it->t - (t_ + seconds)) > 1e-6)
    throw Error(dir_.string() + ": replay advanced by " + std::to_string(seconds) +
                " s, but the recording's next step ends at " + std::to_string(it->t) + " s");
  t_ = it->t;
}

JointState ReplayRobot::jointState() const {
  const auto it = std::upper_bound(joints_.begin(), joints_.end(), t_ + 1e-9,
                                   [](double t, const JointState& q) { return t < q.t; });
  return *std::prev(it);  // the last state at or before now (the first is at the start)
}

StereoFrame ReplayRobot::captureStereo() {
  if (next_frame_ >= frames_.size()) throw Error(dir_.string() + ": no more recorded frames");
  const auto& m = frames_[next_frame_];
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
  if (next_block_ >= blocks_.size()) throw Error(dir_.string() + ": no more recorded audio");
  const auto [first, frames] = blocks_[next_block_++];
  const auto from = first - audio_.first_sample;
  if (first != next_sample_ || from < 0 ||
      from + frames > static_cast<std::int64_t>(audio_.frames()))
    throw Error(dir_.string() + ": audio_blocks.jsonl does not match audio.wav");
  AudioBlock b;
  b.first_sample = first;
  for (int c = 0; c < AudioBlock::kChannels; ++c) {
    const auto& src = audio_.channels[static_cast<std::size_t>(c)];
    b.channels[static_cast<std::size_t>(c)].assign(
        src.begin() + static_cast<std::ptrdiff_t>(from),
        src.begin() + static_cast<std::ptrdiff_t>(from + frames));
  }
  next_sample_ = first + frames;
  return b;
}

}  // namespace avsa::robot
