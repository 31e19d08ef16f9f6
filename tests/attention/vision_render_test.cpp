// Interest points on rendered images with exact ground truth: a photograph textured on a plane,
// seen from two robot poses (tests/support/textured_plane.hpp), so that the homography between
// the views is known exactly.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "../support/baseline_detectors.hpp"
#include "../support/temp_dir.hpp"
#include "../support/textured_plane.hpp"
#include "avsa/vision/evaluation.hpp"

namespace avsa::vision {
namespace {

namespace fs = std::filesystem;

// Repeatability at 1.5 px (points more than 10 px inside both views) under four viewpoint
// changes (body yaw and neck tilt), every detector at equal point counts: its n strongest in
// each view, n our count above T_E in the first view (ours ranked by E_avg^all among the maxima
// above T_E / 4, as Harris's by its response among all). Pooled over the four (matched pairs
// over common points: a view where a detector has 9 common points weighs as 9), ours at least
// Harris's.
TEST(CornersOnRenders, RepeatabilityUnderViewpointChangesAtLeastHarrissAtEqualCounts) {
  ASSERT_TRUE(fs::exists(testing::kPhotograph)) << "tools/setup.sh installs python-matplotlib-data";
  const fs::path dir = test::processTempDir("avsa_plane");
  const auto scene = testing::writeTexturedPlaneScene(dir, testing::kPhotograph);
  CellModel model;
  CellModelParameters ranked_params;
  ranked_params.corner_threshold = model.parameters().corner_threshold / 4;
  CellModel ranked(ranked_params);
  Repeatability ours_all;
  Repeatability harris_all;
  const auto pool = [](Repeatability& all, const Repeatability& r) {
    all.matched += r.matched;
    all.in_a += std::min(r.in_a, r.in_b);
  };
  for (const auto& [yaw, tilt] : {std::pair{10.0, 0.0}, {15.0, 8.0}, {20.0, 5.0}, {-12.0, -6.0}}) {
    const auto v = testing::renderTexturedPlane(scene, 640, 480, yaw, tilt);
    const Eigen::Matrix3d h = planeHomography(v.a, v.b, v.plane_point, v.plane_normal);
    const cv::Size size(640, 480);
    const int n = static_cast<int>(model.process(v.a.rgb).corners.size());
    const auto rate = [&](auto detect) {
      return repeatability(detect(v.a.rgb, n), detect(v.b.rgb, n), h, size, size, 1.5, 10.0);
    };
    const auto ours =
        rate([&](const cv::Mat& img, int k) { return testing::cellModelPoints(ranked, img, k); });
    const auto harris = rate(testing::harrisPoints);
    const auto gftt = rate(testing::shiTomasiPoints);
    const auto fast = rate(testing::fastPoints);
    std::printf(
        "yaw %.0f tilt %.0f deg, %d points: repeatability ours %.3f (%d of %d), Harris "
        "%.3f (%d of %d), Shi-Tomasi %.3f, FAST %.3f\n",
        yaw, tilt, n, ours.value, ours.matched, std::min(ours.in_a, ours.in_b), harris.value,
        harris.matched, std::min(harris.in_a, harris.in_b), gftt.value, fast.value);
    EXPECT_GT(n, 100);
    EXPECT_GT(ours.value, 0.8) << "yaw " << yaw << " tilt " << tilt;
    pool(ours_all, ours);
    pool(harris_all, harris);
  }
  const double ours_pooled = static_cast<double>(ours_all.matched) / ours_all.in_a;
  const double harris_pooled = static_cast<double>(harris_all.matched) / harris_all.in_a;
  std::printf("pooled repeatability: ours %.3f (%d of %d), Harris %.3f (%d of %d)\n", ours_pooled,
              ours_all.matched, ours_all.in_a, harris_pooled, harris_all.matched, harris_all.in_a);
  EXPECT_GE(ours_pooled, harris_pooled);
}

}  // namespace
}  // namespace avsa::vision
