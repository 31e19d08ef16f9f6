#include "avsa/drivers/video_cameras.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "avsa/common/error.hpp"
#include "avsa/robot/frames.hpp"
#include "clock.hpp"

namespace avsa::drivers {
VideoCamera::VideoCamera(VideoCameraConfig config) : c_(std::move(config)) {
  if (c_.source.empty()) throw Error("camera " + c_.name + ": no source configured");
  const bool index =
      !c_.source.empty() && c_.source.find_first_not_of("0123456789") == std::string::npos;
  // A path (not an index, not a URL such as rtsp://) must exist: said plainly, before OpenCV
  // probes every capture backend for it.
  if (!index && c_.source.find("://") == std::string::npos && !std::filesystem::exists(c_.source))
    throw Error("camera " + c_.name + ": '" + c_.source + "': no such file or device");
  is_file_ = !index && std::filesystem::is_regular_file(c_.source);
  const bool opened = index ? cap_.open(std::stoi(c_.source)) : cap_.open(c_.source);
  if (!opened || !cap_.isOpened())
    throw Error("camera " + c_.name + ": OpenCV cannot open '" + c_.source + "'");
  if (c_.width > 0) cap_.set(cv::CAP_PROP_FRAME_WIDTH, c_.width);
  if (c_.height > 0) cap_.set(cv::CAP_PROP_FRAME_HEIGHT, c_.height);
  t0_ = steadySeconds();
}

std::optional<robot::CameraImage> VideoCamera::grab(double* t) {
  cv::Mat bgr;
  if (!cap_.read(bgr) || bgr.empty()) return std::nullopt;
  // A file's position after the read is the end of this frame: the frame's own time is one
  // frame earlier.
  if (is_file_) {
    const double fps = cap_.get(cv::CAP_PROP_FPS);
    const double frame = cap_.get(cv::CAP_PROP_POS_FRAMES) - 1.0;
    *t = fps > 0 ? frame / fps : cap_.get(cv::CAP_PROP_POS_MSEC) / 1000.0;
  } else {
    *t = steadySeconds() - t0_;
  }
  robot::CameraImage img;
  img.camera = c_.name;
  cv::cvtColor(bgr, img.rgb, cv::COLOR_BGR2RGB);
  img.intrinsics = robot::CameraIntrinsics::fromVerticalFov(robot::degToRad(c_.fovy_deg),
                                                            img.rgb.cols, img.rgb.rows);
  return img;
}

StereoCapture::StereoCapture(VideoCameraConfig left, VideoCameraConfig right, double tol,
                             int max_drops)
    : left_(std::move(left)), right_(std::move(right)), tol_(tol), max_drops_(max_drops) {}

std::optional<robot::StereoFrame> StereoCapture::next() {
  double tl = 0.0;
  double tr = 0.0;
  auto l = left_.grab(&tl);
  auto r = right_.grab(&tr);
  for (int drops = 0; l && r && std::abs(tl - tr) > tol_; ++drops) {
    if (drops >= max_drops_)
      throw Error("stereo capture: no left/right pair within " + std::to_string(tol_ * 1000) +
                  " ms after dropping " + std::to_string(max_drops_) + " frames (left at " +
                  std::to_string(tl) + " s, right at " + std::to_string(tr) + " s)");
    ++dropped_;
    if (tl < tr) {
      l = left_.grab(&tl);
    } else {
      r = right_.grab(&tr);
    }
  }
  if (!l || !r) return std::nullopt;
  robot::StereoFrame f;
  f.t = 0.5 * (tl + tr);
  f.sequence = sequence_++;
  f.left = std::move(*l);
  f.right = std::move(*r);
  return f;
}

}  // namespace avsa::drivers
