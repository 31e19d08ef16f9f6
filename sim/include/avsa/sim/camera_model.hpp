#pragma once
// A camera sensor applied to the renderer's images (docs/rendering.md, "Camera model"): motion
// blur over the exposure while the camera rotates, exposure gain with clipping, photon (shot)
// and read noise, seeded. Rendering already integrates over each pixel (multisampling).
#include <cstdint>
#include <optional>
#include <random>
#include <string>

#include <Eigen/Geometry>

#include "avsa/robot/types.hpp"

namespace avsa::sim {

struct CameraModel {
  double exposure = 1.0;         ///< gain on the rendered intensities (1: as rendered); 255 clips
  double read_noise = 0.0;       ///< read noise, standard deviation in grey levels
  double shot_noise = 0.0;       ///< photon noise: variance = shot_noise x level (grey levels)
  double exposure_time_s = 0.0;  ///< the exposure over which rotation blurs the image (0: none)

  /// Whether the model changes an image at all.
  [[nodiscard]] bool active() const;
  struct Problem {
    std::string field;     ///< exposure, read_noise, shot_noise or exposure_time_s
    std::string expected;  ///< the range
  };
  /// The first field out of range, if any.
  [[nodiscard]] std::optional<Problem> check() const;
  /// Throws avsa::Error naming `where`.field and the range expected.
  void validate(const std::string& where) const;
};

/// One camera's sensor: the model plus its noise source and the last pose it saw (for the
/// rotation during the exposure).
class CameraSensor {
 public:
  CameraSensor(CameraModel model, std::uint64_t seed);
  /// Applies the model to `image` captured at time t (s).
  void apply(robot::CameraImage& image, double t);

 private:
  CameraModel model_;
  std::mt19937_64 rng_;
  std::optional<Eigen::Isometry3d> last_pose_;
  double last_t_ = 0.0;
};

/// Blurs `rgb` (CV_8UC3) along the image displacement (du, dv) px, a line kernel centred on
/// each pixel: what a rotation moving the image by that much during the exposure does.
void motionBlur(cv::Mat& rgb, double du, double dv);

/// Exposure gain, shot and read noise, rounding and clipping, in place on CV_8UC3.
void sensorNoise(cv::Mat& rgb, const CameraModel& model, std::mt19937_64& rng);

}  // namespace avsa::sim
