#include "avsa/vision/cell_model.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "../support/photograph.hpp"
#include "avsa/common/error.hpp"
#include "synthetic.hpp"

namespace avsa::vision {
namespace {

using testing::Shape;

TEST(GaborKernel, ZeroIntegralAndOneNormIndependentOfSigma) {
  const CellModelParameters p;
  double first = 0.0;
  for (int j = 0; j < p.scales; ++j) {
    for (int i = 0; i < p.orientations; ++i) {
      const GaborKernel k(p.sigma(j), i * M_PI / p.orientations, p.intensity_scale);
      EXPECT_LT(k.sum(), 1e-6 * k.oneNorm());
      if (first == 0.0) first = k.oneNorm();
      EXPECT_NEAR(k.oneNorm(), first, 0.01 * first);
    }
  }
}

/// A half-plane edge through `at` with direction phi (degrees, image coordinates).
cv::Mat edgeImage(double phi_deg, cv::Size size, int dark, int light) {
  const double a = phi_deg * M_PI / 180.0;
  const double big = 1000.0;
  const cv::Point2d c(size.width / 2.0, size.height / 2.0);
  const cv::Point2d d(std::cos(a), std::sin(a));
  const cv::Point2d n(-d.y, d.x);
  Shape half{{{c - big * d, c + big * d, c + big * d + big * n, c - big * d + big * n}}, {}};
  return testing::render(size, {half}, cv::Scalar(dark, dark, dark),
                         cv::Scalar(light, light, light));
}

TEST(ComplexCells, AnEdgeExcitesTheOrthogonalOrientationMost) {
  CellModel model;
  for (int k = 0; k < 4; ++k) {
    const double phi = 45.0 * k;
    const auto r = model.process(edgeImage(phi, {160, 160}, 60, 180), true);
    for (int j = 0; j < model.parameters().scales; ++j) {
      int best = 0;
      for (int i = 1; i < 4; ++i) {
        if (r.c_grey[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)].at<float>(80, 80) >
            r.c_grey[static_cast<std::size_t>(j)][static_cast<std::size_t>(best)].at<float>(80,
                                                                                            80)) {
          best = i;
        }
      }
      // theta is the Gabor's modulation direction: orthogonal to the edge.
      EXPECT_EQ(best, (k + 2) % 4) << "edge at " << phi << " deg, scale " << j;
    }
    // On the edge, C is 1.78 x the contrast (120 grey levels) by the intensity scale's design
    // (a right-angled corner of contrast 30 reaches T_E; docs/vision.md).
    EXPECT_NEAR(r.c_avg.at<float>(80, 80), 1.78 * 120.0, 0.05 * 1.78 * 120.0);
  }
}

TEST(ComplexCells, ResponseAlongAStraightEdgeIsFlat) {
  CellModel model;
  for (const double phi : {0.0, 30.0, 90.0}) {
    const auto r = model.process(edgeImage(phi, {200, 200}, 40, 200));
    const double a = phi * M_PI / 180.0;
    std::vector<float> along;
    for (double t = -60; t <= 60; t += 1.0) {
      // Sample the ridge: the maximum across the edge near each point along it.
      float best = 0.0f;
      for (double u = -2; u <= 2; u += 1) {
        const int x = static_cast<int>(std::lround(100 + t * std::cos(a) - u * std::sin(a)));
        const int y = static_cast<int>(std::lround(100 + t * std::sin(a) + u * std::cos(a)));
        best = std::max(best, r.c_avg.at<float>(y, x));
      }
      along.push_back(best);
    }
    const auto [lo, hi] = std::minmax_element(along.begin(), along.end());
    EXPECT_LT((*hi - *lo) / *hi, 0.05) << "edge at " << phi;
    EXPECT_TRUE(r.corners.empty()) << "edge at " << phi;
  }
}

struct Score {
  int missed = 0;
  int false_corners = 0;
  double worst = 0.0;
};

Score score(const std::vector<Corner>& found, const std::vector<cv::Point2d>& truth, double tol) {
  Score s;
  std::vector<bool> used(found.size(), false);
  for (const auto& t : truth) {
    double best = 1e9;
    std::size_t arg = 0;
    for (std::size_t i = 0; i < found.size(); ++i) {
      const double d = std::hypot(found[i].x - t.x, found[i].y - t.y);
      if (d < best) {
        best = d;
        arg = i;
      }
    }
    if (best <= tol) {
      used[arg] = true;
      s.worst = std::max(s.worst, best);
    } else {
      ++s.missed;
    }
  }
  for (std::size_t i = 0; i < found.size(); ++i) {
    // A second response next to a found corner counts as false too.
    if (!used[i]) ++s.false_corners;
  }
  return s;
}

TEST(EndStoppedCorners, PolygonsAtAnyRotationAndScaleOnGreyAndColourWithNoise) {
  CellModel model;
  const std::vector<std::pair<std::string, Shape>> shapes = {
      {"triangle", testing::triangle(80)},
      {"right triangle", testing::rightTriangle(70)},
      {"rectangle", testing::rectangle(80, 55)},
      {"L", testing::lShape(80)},
      {"P", testing::pShape(21, 180, 45, 20)}};  // the proportions of the paper's Fig. 3a
  struct Colours {
    cv::Scalar fg, bg;
  };
  const Colours colours[] = {{{30, 30, 30}, {190, 190, 190}}, {{200, 60, 40}, {60, 110, 190}}};
  int images = 0;
  unsigned seed = 1;
  for (const auto& [name, shape] : shapes) {
    for (const double scale : {0.5, 1.0, 2.0}) {
      for (double angle = 10; angle < 360; angle += 45) {
        for (const auto& c : colours) {
          const int side = static_cast<int>(std::ceil(200 * scale)) + 40;
          const Shape s =
              testing::transformed(shape, angle, scale, {side / 2.0 + 0.3, side / 2.0 - 0.2});
          cv::Mat img = testing::render({side, side}, {s}, c.fg, c.bg);
          testing::addNoise(img, 10.0, seed++);
          const auto r = model.process(img);
          const Score sc = score(r.corners, s.corners, 2.0);
          EXPECT_EQ(sc.missed, 0) << name << " scale " << scale << " angle " << angle;
          EXPECT_LE(sc.false_corners, 1) << name << " scale " << scale << " angle " << angle;
          ++images;
        }
      }
    }
  }
  EXPECT_EQ(images, 5 * 3 * 8 * 2);
}

/// A regular n-gon of circumradius r, rotated by a (radians).
Shape regularPolygon(int n, double r, double a) {
  std::vector<cv::Point2d> v;
  for (int k = 0; k < n; ++k)
    v.emplace_back(r * std::cos(a + 2 * M_PI * k / n), r * std::sin(a + 2 * M_PI * k / n));
  return testing::polygon(v);
}

// The end-stopped peak lies inside a corner (60 degrees: 1.05 px, 90: 0.52, 120: 0.03, along
// the bisector); Foerstner's estimate from the odd cells puts the point on the vertex.
TEST(EndStoppedCorners, OnePointPerCornerWithinAFifthOfAPixelOnRenderedPolygons) {
  CellModel model;
  std::mt19937 gen(2024);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const int n : {3, 4, 5, 6}) {
    double sum = 0.0;
    double worst = 0.0;
    int count = 0;
    for (int trial = 0; trial < 8; ++trial) {
      const Shape s =
          testing::transformed(regularPolygon(n, 30 + 30 * unit(gen), 0.0), 360 * unit(gen), 1.0,
                               {120 + 6 * unit(gen), 120 + 6 * unit(gen)});
      const auto r = model.process(testing::render({240, 240}, {s}, {40, 40, 40}, {200, 200, 200}));
      ASSERT_EQ(r.corners.size(), s.corners.size()) << n << "-gon, trial " << trial;
      for (const auto& t : s.corners) {
        double best = 1e9;
        for (const auto& c : r.corners) best = std::min(best, std::hypot(c.x - t.x, c.y - t.y));
        sum += best;
        worst = std::max(worst, best);
        ++count;
      }
    }
    std::printf("%d-gon corners (%.0f degrees): mean error %.3f px, worst %.3f px over %d\n", n,
                180.0 - 360.0 / n, sum / count, worst, count);
    EXPECT_LE(sum / count, 0.2) << n;
    EXPECT_LE(worst, 0.35) << n;
  }
}

// An X-junction's two to four end-stopped maxima (one inside each quadrant, about 1.3 px off)
// meet at its saddle and become one point; no two points closer than corner_separation.
TEST(EndStoppedCorners, OnePointPerChessboardSaddleWithinHalfAPixel) {
  CellModel model;
  for (const double angle : {0.0, 17.0, 33.0, 45.0, 71.0}) {
    const double a = angle * M_PI / 180.0;
    const double sq = 18.0 + angle / 6.0;
    const cv::Point2d o(160.3, 120.6);
    const cv::Point2d u(std::cos(a), std::sin(a));
    const cv::Point2d v(-std::sin(a), std::cos(a));
    std::vector<Shape> squares;
    for (int i = -3; i < 3; ++i) {
      for (int j = -3; j < 3; ++j) {
        if ((i + j) % 2 != 0) continue;
        std::vector<cv::Point2d> q;
        for (const auto& [di, dj] : {std::pair{0, 0}, {1, 0}, {1, 1}, {0, 1}})
          q.push_back(o + sq * ((i + di) * u + (j + dj) * v));
        squares.push_back({{q}, q});
      }
    }
    const auto r =
        model.process(testing::render({320, 240}, squares, {30, 30, 30}, {220, 220, 220}));
    double worst = 0.0;
    for (int i = -2; i <= 2; ++i) {
      for (int j = -2; j <= 2; ++j) {
        const cv::Point2d saddle = o + sq * (i * u + j * v);
        int near = 0;
        double best = 1e9;
        for (const auto& c : r.corners) {
          const double d = std::hypot(c.x - saddle.x, c.y - saddle.y);
          near += d < sq / 3 ? 1 : 0;
          best = std::min(best, d);
        }
        EXPECT_EQ(near, 1) << "saddle " << i << ", " << j << " at " << angle << " degrees";
        worst = std::max(worst, best);
      }
    }
    std::printf("chessboard at %.0f degrees: 25 saddles, worst error %.3f px, %zu points\n", angle,
                worst, r.corners.size());
    EXPECT_LE(worst, 0.5);
    for (std::size_t i = 0; i < r.corners.size(); ++i) {
      for (std::size_t k = i + 1; k < r.corners.size(); ++k) {
        EXPECT_GE(std::hypot(r.corners[i].x - r.corners[k].x, r.corners[i].y - r.corners[k].y),
                  model.parameters().corner_separation);
      }
    }
  }
}

// One model, a colour image and then a grey one of the same size: the grey one's result is a
// fresh model's (the colour channels' maps stay allocated but take no part).
TEST(CellModel, AGreyImageAfterAColourOneOfTheSameSizeIsAFreshModelsResult) {
  const Shape s = testing::transformed(testing::rectangle(60, 40), 20.0, 1.0, {80.3, 60.7});
  const cv::Mat colour = testing::render({160, 120}, {s}, {200, 60, 40}, {60, 110, 190});
  cv::Mat grey;
  cv::cvtColor(testing::render({160, 120}, {s}, {40, 40, 40}, {200, 200, 200}), grey,
               cv::COLOR_RGB2GRAY);
  CellModel reused;
  const auto first = reused.process(colour);
  ASSERT_EQ(first.corners.size(), 4u);
  const auto again = reused.process(grey);
  const auto fresh = CellModel().process(grey);
  ASSERT_EQ(again.corners.size(), fresh.corners.size());
  for (std::size_t i = 0; i < fresh.corners.size(); ++i) {
    EXPECT_EQ(again.corners[i].x, fresh.corners[i].x);
    EXPECT_EQ(again.corners[i].y, fresh.corners[i].y);
  }
  EXPECT_EQ(cv::norm(again.e_avg, fresh.e_avg, cv::NORM_INF), 0.0);
}

// The inverse transforms leave out the columns of each kernel's spectrum below spectral_floor
// (1e-4) of its peak. On a photograph C_avg moves by less than that fraction of its maximum
// at every pixel, E_avg (differences of C at shifted points) by less than 1e-3 of its own, and
// every corner stays within 0.01 px (two corners of nearly equal strength may swap places in the
// ranking: each is matched to the nearest of the other result).
TEST(CellModel, LeavingOutTheKernelSpectraBelowTheirFloorKeepsMapsAndCorners) {
  const cv::Mat photo = avsa::testing::photographRgb({320, 240});
  ASSERT_FALSE(photo.empty()) << avsa::testing::kPhotograph;
  CellModelParameters every_column;
  every_column.spectral_floor = 0.0;
  const auto floored = CellModel().process(photo);
  const auto full = CellModel(every_column).process(photo);
  double c_max = 0.0;
  double e_max = 0.0;
  cv::minMaxLoc(full.c_avg, nullptr, &c_max);
  cv::minMaxLoc(full.e_avg, nullptr, &e_max);
  const double dc = cv::norm(floored.c_avg, full.c_avg, cv::NORM_INF);
  const double de = cv::norm(floored.e_avg, full.e_avg, cv::NORM_INF);
  std::printf("photograph 320x240: C_avg moves %.2e of its maximum, E_avg %.2e; %zu corners\n",
              dc / c_max, de / e_max, full.corners.size());
  EXPECT_LT(dc, 1e-4 * c_max);
  EXPECT_LT(de, 1e-3 * e_max);
  ASSERT_GT(full.corners.size(), 50u);
  ASSERT_EQ(floored.corners.size(), full.corners.size());
  double worst = 0.0;
  for (const Corner& c : full.corners) {
    double nearest = 1e9;
    for (const Corner& f : floored.corners)
      nearest = std::min(nearest, std::hypot(f.x - c.x, f.y - c.y));
    worst = std::max(worst, nearest);
  }
  std::printf("corners within %.2e px\n", worst);
  EXPECT_LT(worst, 0.01);
}

// The worker count only says who computes which (channel, scale): one, two and three workers
// give the same maps and corners bit for bit (a photograph, 640x480: each worker takes several
// jobs of every scale). A negative count is refused.
TEST(CellModel, EveryWorkerCountGivesTheSameResult) {
  const cv::Mat photo = avsa::testing::photographRgb({640, 480});
  ASSERT_FALSE(photo.empty()) << avsa::testing::kPhotograph;
  const auto one = CellModel({}, 1).process(photo, true);
  ASSERT_GT(one.corners.size(), 100u);
  for (const int threads : {2, 3}) {
    const auto more = CellModel({}, threads).process(photo, true);
    EXPECT_EQ(cv::norm(one.c_avg, more.c_avg, cv::NORM_INF), 0.0) << threads;
    EXPECT_EQ(cv::norm(one.e_avg, more.e_avg, cv::NORM_INF), 0.0) << threads;
    for (std::size_t j = 0; j < one.e_per_scale.size(); ++j)
      EXPECT_EQ(cv::norm(one.e_per_scale[j], more.e_per_scale[j], cv::NORM_INF), 0.0) << j;
    ASSERT_EQ(one.corners.size(), more.corners.size()) << threads;
    for (std::size_t i = 0; i < one.corners.size(); ++i) {
      EXPECT_EQ(one.corners[i].x, more.corners[i].x);
      EXPECT_EQ(one.corners[i].y, more.corners[i].y);
    }
  }
  EXPECT_THROW(CellModel({}, -1), avsa::Error);
}

TEST(EndStoppedCorners, RoundedCornersAndLowContrastAreFoundTextureIsNot) {
  CellModel model;
  // A rounded square (corner radius 3 px), at two rotations.
  Shape rounded;
  std::vector<cv::Point2d> outline;
  const double half = 35.0;
  const double rad = 3.0;
  const cv::Point2d centres[] = {{half - rad, -half + rad},
                                 {half - rad, half - rad},
                                 {-half + rad, half - rad},
                                 {-half + rad, -half + rad}};
  for (int q = 0; q < 4; ++q) {
    for (int k = 0; k <= 8; ++k) {
      const double a = -M_PI / 2 + q * M_PI / 2 + k * (M_PI / 2) / 8;
      outline.push_back(centres[q] + rad * cv::Point2d(std::cos(a), std::sin(a)));
    }
  }
  rounded.contours = {outline};
  // Where the two straight sides would meet, pulled in by the rounding: (1 - 1/sqrt 2) r.
  const double pull = rad * (1.0 - 1.0 / std::sqrt(2.0));
  for (const auto& c :
       {cv::Point2d(1, -1), cv::Point2d(1, 1), cv::Point2d(-1, 1), cv::Point2d(-1, -1)}) {
    rounded.corners.push_back(c * (half - pull));
  }
  for (const double angle : {20.0, 65.0}) {
    const Shape s = testing::transformed(rounded, angle, 1.0, {80.4, 79.7});
    cv::Mat img =
        testing::render({160, 160}, {s}, cv::Scalar(40, 40, 40), cv::Scalar(180, 180, 180));
    const Score sc = score(model.process(img).corners, s.corners, 2.0);
    EXPECT_EQ(sc.missed, 0) << angle;
    EXPECT_EQ(sc.false_corners, 0) << angle;
  }
  // Sharp corners at 40 grey levels of contrast, with noise.
  for (const double angle : {5.0, 50.0}) {
    const Shape s = testing::transformed(testing::triangle(90), angle, 1.0, {80.4, 85.7});
    cv::Mat img =
        testing::render({160, 160}, {s}, cv::Scalar(120, 120, 120), cv::Scalar(160, 160, 160));
    testing::addNoise(img, 3.0, 11);
    const Score sc = score(model.process(img).corners, s.corners, 2.0);
    EXPECT_EQ(sc.missed, 0) << angle;
    EXPECT_EQ(sc.false_corners, 0) << angle;
  }

  // A fine checkerboard of period 3 px (full contrast) gives no corner above T_E.
  cv::Mat checker(160, 160, CV_8UC3);
  for (int y = 0; y < 160; ++y) {
    for (int x = 0; x < 160; ++x) {
      const unsigned char v = ((x / 3 + y / 3) % 2 == 0) ? 40 : 210;  // squares of 3 px
      checker.at<cv::Vec3b>(y, x) = cv::Vec3b(v, v, v);
    }
  }
  EXPECT_TRUE(model.process(checker).corners.empty());
}

TEST(EndStoppedCorners, ContrastBelowThirtyGreyLevelsIsNotACorner) {
  CellModel model;
  const Shape sq = testing::transformed(testing::rectangle(70, 70), 10.0, 1.0, {80, 80});
  const auto at = [&](int contrast) {
    return model
        .process(testing::render({160, 160}, {sq},
                                 cv::Scalar(150 - contrast, 150 - contrast, 150 - contrast),
                                 cv::Scalar(150, 150, 150)))
        .corners.size();
  };
  EXPECT_EQ(at(24), 0u);
  EXPECT_EQ(at(40), 4u);
}

TEST(ColourOpponency, AnIsoluminantSquareIsFoundOnlyThroughTheOpponentChannels) {
  // Red (160, 60, 100) on green (60, 160, 100): equal grey (R + G + B) / 3 = 106.7.
  const Shape sq = testing::transformed(testing::rectangle(70, 70), 15.0, 1.0, {80.2, 79.6});
  const cv::Mat img =
      testing::render({160, 160}, {sq}, cv::Scalar(160, 60, 100), cv::Scalar(60, 160, 100));
  CellModel colour;
  CellModelParameters grey_only;
  grey_only.colour = false;
  CellModel grey(grey_only);
  const Score with = score(colour.process(img).corners, sq.corners, 2.0);
  EXPECT_EQ(with.missed, 0);
  EXPECT_EQ(with.false_corners, 0);
  const auto without = grey.process(img).corners;
  EXPECT_TRUE(without.empty()) << without.size() << " corners from grey alone";
}

TEST(CellModel, BadParametersAndImagesGiveClearErrors) {
  CellModelParameters p;
  p.orientations = 3;
  EXPECT_THAT([&] { CellModel m(p); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("orientations")));
  CellModelParameters floor;
  floor.spectral_floor = -1e-5;
  EXPECT_THAT([&] { CellModel m(floor); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("spectral_floor")));
  CellModel m;
  EXPECT_THAT([&] { (void)m.process(cv::Mat(10, 10, CV_8UC3, cv::Scalar(0))); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("smaller than")));
  EXPECT_THAT([&] { (void)m.process(cv::Mat(100, 100, CV_32F, cv::Scalar(0))); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("8-bit")));
}

}  // namespace
}  // namespace avsa::vision
