// The interaural model and the epipolar direction search of Sect. 7.3 on their own.
#include "direction_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "avsa/robot/sphere_head.hpp"

namespace avsa::audio {
namespace {

/// Harmonics of f0 from azimuth h with the model's own interaural delays: R = L e^{i w ITD}.
std::vector<Peak> harmonicsFrom(const DirectionModel& m, double f0, int count, double h) {
  std::vector<Peak> out;
  for (int n = 1; n <= count; ++n) {
    Peak p;
    p.f_hz = n * f0;
    p.amplitude = 0.1 / n;
    p.phase_left = 0.3 * n;
    p.phase_right = p.phase_left + 2.0 * M_PI * p.f_hz * m.itd(p.f_hz, h);
    out.push_back(p);
  }
  return out;
}

// Free field: Eq. (18), ITD = b sin(h) / c, level ratio 1.
TEST(DirectionModel, FreeFieldIsEquation18) {
  AuditionParameters p;
  p.head = HeadGeometry::kNone;
  const DirectionModel m(p);
  for (double h = -90.0; h <= 90.0; h += 15.0) {
    EXPECT_NEAR(m.itd(1000.0, h), p.mic_spacing * std::sin(h * M_PI / 180.0) / p.speed_of_sound,
                1e-15);
    EXPECT_EQ(m.ild(1000.0, h), 1.0);
  }
}

// The sphere: the table is the rigid sphere's phase delays (ear at incidence 90 - h on the
// left, 90 + h on the right) on its grid, and right of centre the right ear is louder.
TEST(DirectionModel, TheSphereTableIsTheSpheresPhaseDelays) {
  AuditionParameters p;
  const DirectionModel m(p);
  const robot::SphereHead head(p.head_radius, p.speed_of_sound);
  double worst = 0.0;
  for (const double f : {200.0, 1000.0, 3000.0}) {
    for (double h = -80.0; h <= 80.0; h += 20.0) {
      const std::vector<double> inc = {(90.0 + h) * M_PI / 180.0, (90.0 - h) * M_PI / 180.0};
      std::vector<double> delay(2);
      head.phaseDelays(f, inc, delay);
      worst = std::max(worst, std::abs(m.itd(f, h) - (delay[0] - delay[1])));
      if (h > 0.0) {
        EXPECT_GT(m.ild(f, h), 1.0);
      }
    }
  }
  std::printf("sphere ITD table against the series at its grid points: %.3g s\n", worst);
  EXPECT_LT(worst, 1e-9);
}

// The search finds the azimuth that produced the phases, wraps above b / 2 c included: the
// best of a 2-degree grid refined by a parabola, within a quarter of the grid step from -85 to
// 85 degrees, free field and sphere (the score is a sum of cosines, not a parabola).
TEST(DirectionModel, TheSearchRecoversTheAzimuthOfConsistentHarmonics) {
  for (const auto head : {HeadGeometry::kNone, HeadGeometry::kSphere}) {
    AuditionParameters p;
    p.head = head;
    const DirectionModel m(p);
    double worst = 0.0;
    for (double h = -85.0; h <= 85.0; h += 8.5) {
      const auto d = m.of(harmonicsFrom(m, 262.0, 12, h));
      ASSERT_TRUE(d.has_value());
      worst = std::max(worst, std::abs(d->h_alpha_deg - h));
      EXPECT_NEAR(d->theta_deg, 90.0 - d->h_alpha_deg, 1e-12);  // H_alpha = 90 - theta
      EXPECT_GT(d->confidence, 0.99);
    }
    std::printf("%s: worst %.4f deg\n", head == HeadGeometry::kNone ? "free field" : "sphere",
                worst);
    EXPECT_LT(worst, 0.5);
  }
}

}  // namespace
}  // namespace avsa::audio
