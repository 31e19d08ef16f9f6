#include "avsa/sim/camera_model.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "avsa/common/error.hpp"

namespace avsa::sim {

bool CameraModel::active() const {
  return exposure != 1.0 || read_noise > 0.0 || shot_noise > 0.0 || exposure_time_s > 0.0;
}

std::optional<CameraModel::Problem> CameraModel::check() const {
  if (!(exposure > 0.0 && exposure <= 16.0))
    return Problem{"exposure", "a gain above 0, at most 16"};
  if (!(read_noise >= 0.0 && read_noise <= 64.0))
    return Problem{"read_noise", "0 to 64 grey levels"};
  if (!(shot_noise >= 0.0 && shot_noise <= 16.0))
    return Problem{"shot_noise", "0 to 16 grey levels"};
  if (!(exposure_time_s >= 0.0 && exposure_time_s <= 0.1))
    return Problem{"exposure_time_s", "0 to 0.1 s"};
  return std::nullopt;
}

void CameraModel::validate(const std::string& where) const {
  if (const auto p = check()) throw Error(where + "." + p->field + ": expected " + p->expected);
}

CameraSensor::CameraSensor(CameraModel model, std::uint64_t seed) : model_(model), rng_(seed) {
  model_.validate("camera");
}

void CameraSensor::apply(robot::CameraImage& image, double t) {
  const Eigen::Isometry3d pose = image.world_from_camera;
  if (model_.exposure_time_s > 0.0 && last_pose_ && t > last_t_) {
    // The rotation since the last frame, in the camera's optical frame, as an angular
    // velocity; over the exposure it moves the image centre by f omega_xy T (a rotation about
    // the optical axis and the camera's translation are left out: the gaze rotates, small
    // translations of a camera move distant points little).
    const Eigen::AngleAxisd delta(last_pose_->linear().transpose() * pose.linear());
    const Eigen::Vector3d omega = delta.axis() * delta.angle() / (t - last_t_);
    const double tt = model_.exposure_time_s;
    // Rotating about +y (optical frame: y down) moves image points along -x; about +x along +y.
    const double du = -image.intrinsics.fx * omega.y() * tt;
    const double dv = image.intrinsics.fy * omega.x() * tt;
    motionBlur(image.rgb, du, dv);
  }
  last_pose_ = pose;
  last_t_ = t;
  sensorNoise(image.rgb, model_, rng_);
}

void motionBlur(cv::Mat& rgb, double du, double dv) {
  const double length = std::hypot(du, dv);
  if (length < 0.5) return;  // under half a pixel: nothing to see
  const int r = static_cast<int>(std::ceil(0.5 * length)) + 1;
  cv::Mat k = cv::Mat::zeros(2 * r + 1, 2 * r + 1, CV_32F);
  // The segment from -d/2 to d/2, sampled finely and splatted bilinearly: its weights sum to
  // one and its centroid is the pixel itself.
  const int samples = std::max(8, static_cast<int>(std::ceil(8 * length)));
  for (int i = 0; i < samples; ++i) {
    const double s = (i + 0.5) / samples - 0.5;
    const double x = r + s * du;
    const double y = r + s * dv;
    const int x0 = static_cast<int>(std::floor(x));
    const int y0 = static_cast<int>(std::floor(y));
    const double fx = x - x0;
    const double fy = y - y0;
    k.at<float>(y0, x0) += static_cast<float>((1 - fx) * (1 - fy));
    k.at<float>(y0, x0 + 1) += static_cast<float>(fx * (1 - fy));
    k.at<float>(y0 + 1, x0) += static_cast<float>((1 - fx) * fy);
    k.at<float>(y0 + 1, x0 + 1) += static_cast<float>(fx * fy);
  }
  k /= cv::sum(k)[0];
  cv::filter2D(rgb, rgb, -1, k, {-1, -1}, 0.0, cv::BORDER_REPLICATE);
}

void sensorNoise(cv::Mat& rgb, const CameraModel& m, std::mt19937_64& rng) {
  if (m.exposure == 1.0 && m.read_noise <= 0.0 && m.shot_noise <= 0.0) return;
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int y = 0; y < rgb.rows; ++y) {
    auto* p = rgb.ptr<std::uint8_t>(y);
    for (int x = 0; x < rgb.cols * rgb.channels(); ++x) {
      const double level = m.exposure * p[x];
      const double sigma = std::sqrt(m.read_noise * m.read_noise + m.shot_noise * level);
      const double v = level + (sigma > 0.0 ? sigma * unit(rng) : 0.0);
      p[x] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
}

}  // namespace avsa::sim
