#include "avsa/drivers/video_cameras.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "../support/temp_dir.hpp"
#include "avsa/common/error.hpp"

namespace avsa::drivers {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

/// A video whose frame at time t shows a white bar at x = 10 + 100 t (so a frame's content
/// tells its time), `fps` frames per second for one second.
fs::path writeVideo(const std::string& name, double fps) {
  const fs::path p = avsa::test::processTempDir("avsa_video") / name;
  cv::VideoWriter w(p.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, {160, 120});
  EXPECT_TRUE(w.isOpened());
  for (int k = 0; k < static_cast<int>(fps); ++k) {
    cv::Mat img(120, 160, CV_8UC3, cv::Scalar(20, 20, 20));
    const int x = 10 + static_cast<int>(std::lround(100.0 * k / fps));
    cv::rectangle(img, {x, 0}, {x + 3, 119}, cv::Scalar(255, 255, 255), cv::FILLED);
    w.write(img);
  }
  return p;
}

/// The bar's x in an image.
int barX(const cv::Mat& rgb) {
  cv::Mat grey;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  cv::Mat row = grey.row(60);
  cv::Point at;
  cv::minMaxLoc(row, nullptr, nullptr, nullptr, &at);
  return at.x;
}

TEST(StereoCapture, PairsLeftAndRightByTimeFromVideoFiles) {
  // Left at 10 Hz, right at 20 Hz: every left frame has a right one at the same time; the
  // right frames in between are dropped.
  const auto left = writeVideo("left.avi", 10);
  const auto right = writeVideo("right.avi", 20);
  StereoCapture cap({"left", left.string(), 34.0}, {"right", right.string(), 34.0}, 0.01);
  int pairs = 0;
  while (auto f = cap.next()) {
    EXPECT_NEAR(f->t, 0.1 * pairs, 1e-6);
    EXPECT_NEAR(barX(f->left.rgb), barX(f->right.rgb), 1);  // the same instant in both
    EXPECT_NEAR(barX(f->left.rgb), 10 + 100.0 * f->t, 2);
    EXPECT_EQ(f->left.rgb.cols, 160);
    EXPECT_NEAR(f->left.intrinsics.fy, 60.0 / std::tan(17.0 * M_PI / 180.0), 1e-6);
    ++pairs;
  }
  EXPECT_EQ(pairs, 10);
  EXPECT_EQ(cap.dropped(), 9);  // the right's odd frames, except after the last left one
}

TEST(StereoCapture, NoPairWithinTheToleranceAndAMissingSourceAreErrors) {
  const auto left = writeVideo("l2.avi", 10);
  const auto right = writeVideo("r2.avi", 7);  // 1/7 s apart: rarely within 10 ms of a left one
  StereoCapture cap({"left", left.string(), 34.0}, {"right", right.string(), 34.0}, 0.001, 2);
  EXPECT_TRUE(cap.next().has_value());  // both at t = 0
  EXPECT_THAT([&] { (void)cap.next(); },
              ::testing::ThrowsMessage<Error>(HasSubstr("no left/right pair within")));
  EXPECT_THAT(
      [] {
        VideoCamera c({"left", "/nonexistent/video.avi", 34.0});
      },
      ::testing::ThrowsMessage<Error>(
          HasSubstr("'/nonexistent/video.avi': no such file or device")));
}

}  // namespace
}  // namespace avsa::drivers
