// The camera sensor model (docs/rendering.md, "Camera model"): noise statistics against the
// model's own formula, exposure and clipping, determinism by seed, motion blur of an edge by
// its length, and the SimRobot applying it only while the cameras rotate.
#include "avsa/sim/camera_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "avsa/common/error.hpp"
#include "avsa/sim/sim_robot.hpp"

namespace avsa::sim {
namespace {

const char* kScene = AVSA_MODELS_DIR "/flute_violin.xml";

TEST(CameraModel, NoiseHasTheModelsMeanAndVarianceExposureScalesAndClips) {
  for (const auto& [level, exposure] : {std::pair{100, 1.0}, {100, 0.8}, {40, 1.5}}) {
    CameraModel m;
    m.exposure = exposure;
    m.read_noise = 3.0;
    m.shot_noise = 0.5;
    cv::Mat img(200, 200, CV_8UC3, cv::Scalar::all(level));
    std::mt19937_64 rng(5);
    sensorNoise(img, m, rng);
    cv::Scalar mean;
    cv::Scalar sd;
    cv::meanStdDev(img.reshape(1), mean, sd);
    const double want_mean = exposure * level;
    const double want_sd = std::sqrt(9.0 + 0.5 * want_mean);  // read^2 + shot x level
    std::printf("level %d x %.1f: mean %.2f (model %.1f), sd %.3f (model %.3f)\n", level, exposure,
                mean[0], want_mean, sd[0], want_sd);
    EXPECT_NEAR(mean[0], want_mean, 0.1);
    EXPECT_NEAR(sd[0], want_sd, 0.03 * want_sd);
  }
  CameraModel bright;
  bright.exposure = 1.5;
  cv::Mat img(10, 10, CV_8UC3, cv::Scalar::all(200));
  std::mt19937_64 rng(1);
  sensorNoise(img, bright, rng);
  EXPECT_EQ(cv::countNonZero(img.reshape(1) != 255), 0);  // 300 clips at 255
}

TEST(CameraModel, TheSameSeedGivesTheSameNoiseAnotherSeedOther) {
  CameraModel m;
  m.read_noise = 2.0;
  const cv::Mat flat(50, 50, CV_8UC3, cv::Scalar::all(128));
  const auto noisy = [&](std::uint64_t seed) {
    cv::Mat img = flat.clone();
    std::mt19937_64 rng(seed);
    sensorNoise(img, m, rng);
    return img;
  };
  EXPECT_EQ(cv::norm(noisy(3), noisy(3), cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(noisy(3), noisy(4), cv::NORM_L1), 0.0);
}

/// Columns over which a horizontal profile of row y rises from 10 % to 90 % of the step.
double riseWidth(const cv::Mat& rgb, int y) {
  int first = -1;
  int last = -1;
  for (int x = 0; x < rgb.cols; ++x) {
    const double v = (rgb.at<cv::Vec3b>(y, x)[0] - 50.0) / 150.0;
    if (first < 0 && v > 0.1) first = x;
    if (v < 0.9) last = x;
  }
  return last - first + 1;
}

// A box of length L turns a step into a ramp L wide: 10 to 90 % over 0.8 L; centred on the
// edge; blurring along y leaves a vertical edge as it was.
TEST(CameraModel, MotionBlurSpreadsAnEdgeOverItsLengthAlongTheMotionOnly) {
  cv::Mat step(40, 120, CV_8UC3, cv::Scalar::all(50));
  step(cv::Rect(60, 0, 60, 40)).setTo(cv::Scalar::all(200));
  for (const double length : {5.0, 10.0, 20.0}) {
    cv::Mat img = step.clone();
    motionBlur(img, length, 0.0);
    const double width = riseWidth(img, 20);
    std::printf("blur %.0f px: 10-90 %% rise over %.0f px (0.8 L = %.0f)\n", length, width,
                0.8 * length);
    EXPECT_NEAR(width, 0.8 * length, 1.5);
    // The 50 % point stays on the edge (between columns 59 and 60).
    EXPECT_NEAR(img.at<cv::Vec3b>(20, 59)[0] + img.at<cv::Vec3b>(20, 60)[0], 250.0, 12.0);
  }
  cv::Mat img = step.clone();
  motionBlur(img, 0.0, 10.0);
  EXPECT_EQ(cv::norm(img(cv::Rect(0, 10, 120, 20)), step(cv::Rect(0, 10, 120, 20)), cv::NORM_INF),
            0.0);
}

// Blur needs rotation during the exposure: at rest the frames are the renderer's; while the
// body turns they are blurred (the image of the scene moves some f omega T pixels).
TEST(CameraModel, TheSimRobotBlursWhileTheCamerasRotateOnly) {
  SimRobotConfig plain;
  plain.image_width = 320;
  plain.image_height = 240;
  SimRobotConfig blurred = plain;
  blurred.camera.exposure_time_s = 0.03;
  SimRobot a(kScene, plain);
  SimRobot b(kScene, blurred);
  const auto still_a = a.captureStereo();
  const auto still_b = b.captureStereo();
  a.advance(0.1);
  b.advance(0.1);
  const auto still_a2 = a.captureStereo();
  const auto still_b2 = b.captureStereo();
  EXPECT_EQ(cv::norm(still_a.left.rgb, still_b.left.rgb, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(still_a2.left.rgb, still_b2.left.rgb, cv::NORM_INF), 0.0);
  robot::GazeCommand turn;
  turn.body_yaw = 40.0 * M_PI / 180.0;
  a.command(turn);
  b.command(turn);
  double most = 0.0;
  for (int i = 0; i < 10; ++i) {
    a.advance(0.05);
    b.advance(0.05);
    const auto fa = a.captureStereo();
    const auto fb = b.captureStereo();
    most = std::max(most, cv::norm(fa.left.rgb, fb.left.rgb, cv::NORM_L1) / fa.left.rgb.total());
  }
  std::printf("while turning: mean absolute difference up to %.2f grey levels per pixel\n", most);
  EXPECT_GT(most, 0.5);
  EXPECT_THROW(SimRobot(kScene,
                        [] {
                          SimRobotConfig c;
                          c.camera.read_noise = -1.0;
                          return c;
                        }()),
               Error);
}

}  // namespace
}  // namespace avsa::sim
