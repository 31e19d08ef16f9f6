// White-box test of the direction search's cosine.
#include "fast_cosine.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace avsa::audio {
namespace {

TEST(FastCosine, MatchesStdCosWithin2e8OverManyTurns) {
  // The direction search's arguments: IPDs in [-2 pi, 2 pi] minus omega * ITD, up to a few
  // hundred radians; the claim holds to 1e6.
  double worst = 0.0;
  for (int i = -2'000'000; i <= 2'000'000; ++i) {
    const double x = i * 2.5e-4 * (1.0 + 1e-7 * i);  // -500..500 rad, dense and irregular
    worst = std::max(worst, std::abs(fastCosine(x) - std::cos(x)));
  }
  for (const double x : {1e3, 1e4 + 0.3, 1e5 - 0.7, 9.9e5 + 0.1}) {
    EXPECT_NEAR(fastCosine(x), std::cos(x), 2e-8) << x;
  }
  std::printf("fastCosine: worst error %.2e over -500..500 rad\n", worst);
  EXPECT_LT(worst, 2e-8);
  EXPECT_EQ(fastCosine(0.0), 1.0);
  EXPECT_NEAR(fastCosine(M_PI), -1.0, 1e-15);
}

TEST(FastCosine, CosineAndSineTogetherMatchTheLibraryWithin2e8) {
  double worst_c = 0.0;
  double worst_s = 0.0;
  for (int i = -2'000'000; i <= 2'000'000; ++i) {
    const double x = i * 2.5e-4 * (1.0 + 1e-7 * i);
    double c = 0.0;
    double s = 0.0;
    fastCosineAndSine(x, c, s);
    worst_c = std::max(worst_c, std::abs(c - std::cos(x)));
    worst_s = std::max(worst_s, std::abs(s - std::sin(x)));
  }
  std::printf("fastCosineAndSine: worst errors %.2e (cos), %.2e (sin) over -500..500 rad\n",
              worst_c, worst_s);
  EXPECT_LT(worst_c, 2e-8);
  EXPECT_LT(worst_s, 2e-8);
  double c = 0.0;
  double s = 0.0;
  fastCosineAndSine(0.5 * M_PI, c, s);
  EXPECT_NEAR(c, 0.0, 2e-8);
  EXPECT_NEAR(s, 1.0, 2e-8);
}

}  // namespace
}  // namespace avsa::audio
