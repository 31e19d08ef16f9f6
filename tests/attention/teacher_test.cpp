// The teacher by shape (docs/attention.md): a question about a seen polygon gets the answer of the
// closest shape within the tolerances, whatever corner the polygon starts at, its orientation or
// a reflection; another shape of the same corner count gets another answer.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "avsa/attention/teacher.hpp"

namespace avsa::attention {
namespace {

/// A polygon turned by `deg`, scaled and moved, as the image (y down) would show it.
std::vector<cv::Point2d> seen(std::vector<cv::Point2d> p, double deg, double scale,
                              std::size_t start) {
  const double a = deg * M_PI / 180.0;
  std::vector<cv::Point2d> out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& q = p[(i + start) % p.size()];
    out.emplace_back(320 + scale * (q.x * std::cos(a) - q.y * std::sin(a)),
                     240 - scale * (q.x * std::sin(a) + q.y * std::cos(a)));
  }
  return out;
}

Question shapeQuestion(const std::vector<cv::Point2d>& polygon) {
  return {Question::Kind::kShape,
          1.0,
          "an unknown shape",
          0.0,
          static_cast<int>(polygon.size()),
          cv::Mat(),
          polygon};
}

const std::vector<cv::Point2d> kSquare = {{-5, -5}, {5, -5}, {5, 5}, {-5, 5}};
const std::vector<cv::Point2d> kWide = {{-10, -5}, {10, -5}, {10, 5}, {-10, 5}};
const std::vector<cv::Point2d> kKite = {{0, -8}, {5, 0}, {0, 4}, {-5, 0}};

TEST(ScriptedTeacher, TwoQuadrilateralsOfTheSameCornerCountGetTheirOwnNames) {
  ScriptedTeacher teacher({{Question::Kind::kShape, 0.0, 4, "square", kSquare},
                           {Question::Kind::kShape, 0.0, 4, "wide", kWide},
                           {Question::Kind::kShape, 0.0, 4, "kite", kKite},
                           {Question::Kind::kShape, 0.0, 3, "any triangle", {}}});
  // Turned, scaled, starting at another corner.
  EXPECT_EQ(teacher.ask(shapeQuestion(seen(kSquare, 30, 8, 2))), "square");
  EXPECT_EQ(teacher.ask(shapeQuestion(seen(kWide, -75, 3, 1))), "wide");
  EXPECT_EQ(teacher.ask(shapeQuestion(seen(kKite, 170, 12, 3))), "kite");
  // A reflection (the polygon the other way round) is the same shape.
  auto mirrored = seen(kKite, 10, 5, 0);
  for (auto& p : mirrored) p.x = 640 - p.x;
  EXPECT_EQ(teacher.ask(shapeQuestion(mirrored)), "kite");
  // Foreshortened by a turn of 35 degrees about the vertical (width x cos 35 = 0.82): the
  // square's sides differ by 1.22x, within the 1.6 of the tolerance, nearer the square than the
  // 2:1 rectangle.
  auto turned = seen(kSquare, 0, 8, 0);
  for (auto& p : turned) p.x = 320 + (p.x - 320) * std::cos(35 * M_PI / 180.0);
  EXPECT_EQ(teacher.ask(shapeQuestion(turned)), "square");
  // A 4:1 strip fits none of them (its sides are 1.6x the 2:1 rectangle's shares and more):
  // the teacher declines; a triangle falls back to the answer by corner count.
  EXPECT_EQ(teacher.ask(shapeQuestion(seen({{-20, -5}, {20, -5}, {20, 5}, {-20, 5}}, 0, 4, 0))),
            std::nullopt);
  EXPECT_EQ(teacher.ask(shapeQuestion(seen({{0, 5}, {5, -4}, {-5, -4}}, 0, 4, 0))), "any triangle");
  EXPECT_EQ(teacher.questionsAsked(), 7);
}

TEST(ShapeFit, AnglesAndSideSharesAgainstTheirTolerances) {
  const auto f = fitShape(seen(kWide, 0, 1, 0), kSquare);
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->max_angle_diff_deg, 0.0, 1e-9);
  // Sides 20, 10, 20, 10 of 60 against 10 of 40 each: shares 1/3 and 1/6 against 1/4.
  EXPECT_NEAR(f->max_side_ratio, 1.5, 1e-9);
  EXPECT_FALSE(fitShape(kSquare, {{0, 0}, {1, 0}, {0, 1}}));
}

}  // namespace
}  // namespace avsa::attention
