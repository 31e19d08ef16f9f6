// The FIR realisation of the rigid-sphere head against the exact series solution, and the
// series solution against its known limits.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "avsa/common/error.hpp"
#include "avsa/robot/sphere_head.hpp"
#include "head_filters.hpp"

namespace avsa::sim {
namespace {

constexpr double kA = 0.09;
constexpr double kC = 340.0;

TEST(SphereHead, LowFrequencyLimitsAreTheKnownOnes) {
  const robot::SphereHead head(kA, kC);
  for (double az = 0; az <= 90; az += 15) {
    const double a = az * M_PI / 180.0;
    // Kuhn's low-frequency ITD of a sphere: 3 (a / c) sin(azimuth).
    EXPECT_NEAR(head.interauralPhaseDelay(30.0, a), 3.0 * kA / kC * std::sin(a), 2e-6);
  }
  // The sphere's ILD at 90 degrees (docs/acoustics.md): about 0.3 dB at 262 Hz and 2 dB at 525 Hz.
  EXPECT_NEAR(head.interauralLevelDifferenceDb(262.0, M_PI / 2), 0.3, 0.1);
  EXPECT_NEAR(head.interauralLevelDifferenceDb(525.0, M_PI / 2), 2.0, 0.2);
  // Pressure doubling on the lit pole at high frequency: +6 dB.
  EXPECT_NEAR(20.0 * std::log10(std::abs(head.response(16000.0, 0.0))), 6.0, 0.3);
  EXPECT_NEAR(std::abs(head.response(0.0, 1.0)), 1.0, 1e-12);
}

TEST(SphereHead, BatchedPhaseDelaysAreTheSingleOnesAndGiveKuhnsLowFrequencyItd) {
  const robot::SphereHead head(kA, kC);
  std::vector<double> incidence(181);
  for (std::size_t i = 0; i < incidence.size(); ++i) incidence[i] = i * M_PI / 180.0;
  std::vector<double> delay(incidence.size());
  double worst = 0.0;
  for (const double f : {0.0, 30.0, 262.0, 2100.0, 8000.0}) {
    head.phaseDelays(f, incidence, delay);
    for (std::size_t i = 0; i < incidence.size(); ++i)
      worst = std::max(worst, std::abs(delay[i] - head.phaseDelay(f, incidence[i])));
  }
  std::printf("batched phase delays: worst difference %.3g s\n", worst);
  EXPECT_LT(worst, 1e-15);
  // The left ear at incidence 90 + az, the right at 90 - az: Kuhn's 3 (a / c) sin(az).
  head.phaseDelays(30.0, incidence, delay);
  for (int az = 0; az <= 90; az += 15) {
    const double itd =
        delay[static_cast<std::size_t>(90 + az)] - delay[static_cast<std::size_t>(90 - az)];
    EXPECT_NEAR(itd, 3.0 * kA / kC * std::sin(az * M_PI / 180.0), 2e-6) << az;
  }
  std::vector<double> too_short(3);
  EXPECT_THROW(head.phaseDelays(262.0, incidence, too_short), Error);
}

TEST(SphereHead, APointSourceTendsToThePlaneWaveFarAwayAndToPotentialFlowAtLowFrequency) {
  const robot::SphereHead head(kA, kC);
  // Far away the point source's response is the plane wave's (the series differ: h_m(mu rho)
  // against its asymptote).
  double worst_far = 0.0;
  for (const double f : {100.0, 1000.0, 6000.0}) {
    for (double deg = 0; deg <= 180; deg += 30) {
      const double t = deg * M_PI / 180.0;
      worst_far =
          std::max(worst_far, std::abs(head.response(f, t, 500.0) / head.response(f, t) - 1.0));
    }
  }
  EXPECT_LT(worst_far, 2e-3);
  // At low frequency the air is incompressible: the potential of a point source outside a
  // rigid sphere, over the free field at the centre, is sum_m (2m + 1) / (m + 1) rho^-m
  // P_m(cos theta) on the surface (the Neumann problem of Laplace's equation, solved here
  // term by term with Legendre's recurrence, independently of the Hankel series).
  double worst_static = 0.0;
  for (const double range : {0.15, 0.3, 1.0}) {
    for (double deg = 0; deg <= 180; deg += 30) {
      const double x = std::cos(deg * M_PI / 180.0);
      double p0 = 1.0, p1 = x, sum = 1.0, r = 1.0;
      for (int m = 1; m < 200; ++m) {
        r *= kA / range;
        sum += (2.0 * m + 1.0) / (m + 1.0) * r * p1;
        const double p2 = ((2.0 * m + 1.0) * x * p1 - m * p0) / (m + 1.0);
        p0 = p1;
        p1 = p2;
      }
      const auto h = head.response(10.0, deg * M_PI / 180.0, range);
      worst_static = std::max(worst_static, std::abs(std::abs(h) / sum - 1.0));
    }
  }
  std::printf(
      "point-source sphere: %.2g from the plane wave at 500 m, %.2g from potential flow "
      "at 10 Hz (0.15 to 1 m)\n",
      worst_far, worst_static);
  EXPECT_LT(worst_static, 2e-3);
  // Near the head the lit ear hears more than the plane wave gives: at 0.3 m and 500 Hz, the
  // ILD at 90 degrees exceeds the plane wave's by several dB (Duda and Martens, Fig. 5).
  const double near_ild = 20.0 * std::log10(std::abs(head.response(500.0, 0.0, 0.3)) /
                                            std::abs(head.response(500.0, M_PI, 0.3)));
  const double far_ild =
      20.0 * std::log10(std::abs(head.response(500.0, 0.0)) / std::abs(head.response(500.0, M_PI)));
  std::printf("ILD at 500 Hz, 90 deg: %.2f dB at 0.3 m, %.2f dB for a plane wave\n", near_ild,
              far_ild);
  EXPECT_GT(near_ild - far_ild, 3.0);
  EXPECT_THROW((void)head.response(500.0, 0.0, kA * 0.5), Error);
}

TEST(HeadFilterBank, FirMatchesTheExactSphereAtTheBandsOfInterest) {
  const robot::SphereHead head(kA, kC);
  const HeadFilterBank bank(head, 48000.0);
  const double inf = std::numeric_limits<double>::infinity();
  for (const double f : {262.0, 525.0, 1050.0, 2100.0}) {
    double worst_itd_us = 0.0;
    double worst_ild_db = 0.0;
    for (double az = -90; az <= 90; az += 5) {
      const double a = az * M_PI / 180.0;
      const auto hr = bank.response(f, M_PI / 2 - a, inf);
      const auto hl = bank.response(f, M_PI / 2 + a, inf);
      const double omega = 2.0 * M_PI * f;
      const double exact_itd = head.interauralPhaseDelay(f, a);
      const double fir_itd =
          exact_itd + std::remainder(std::arg(hr / hl) - omega * exact_itd, 2 * M_PI) / omega;
      EXPECT_NEAR(fir_itd * 1e6, exact_itd * 1e6, 0.5) << f << " Hz, " << az << " deg";
      const double fir_ild = 20.0 * std::log10(std::abs(hr) / std::abs(hl));
      EXPECT_NEAR(fir_ild, head.interauralLevelDifferenceDb(f, a), 0.05)
          << f << " Hz, " << az << " deg";
      worst_itd_us = std::max(worst_itd_us, std::abs(fir_itd - exact_itd) * 1e6);
      worst_ild_db =
          std::max(worst_ild_db, std::abs(fir_ild - head.interauralLevelDifferenceDb(f, a)));
    }
    std::printf("head FIR at %.0f Hz: ITD within %.2f us, ILD within %.4f dB of the sphere\n", f,
                worst_itd_us, worst_ild_db);
  }
}

TEST(HeadFilterBank, FirMatchesThePointSourceSphereBetweenItsRanges) {
  // Ranges between the bank's tables, where it interpolates in 1 / range.
  const robot::SphereHead head(kA, kC);
  const HeadFilterBank bank(head, 48000.0);
  double worst_itd_us = 0.0;
  double worst_ild_db = 0.0;
  for (const double range : {0.28, 0.46, 0.8, 2.0}) {
    for (const double f : {262.0, 525.0, 1050.0, 2100.0}) {
      for (double az = -90; az <= 90; az += 15) {
        const double a = az * M_PI / 180.0;
        const auto hr = bank.response(f, M_PI / 2 - a, range);
        const auto hl = bank.response(f, M_PI / 2 + a, range);
        const auto er = head.response(f, M_PI / 2 - a, range);
        const auto el = head.response(f, M_PI / 2 + a, range);
        const double itd_err =
            std::remainder(std::arg((hr / hl) / (er / el)), 2 * M_PI) / (2.0 * M_PI * f);
        const double ild_err = 20.0 * std::log10(std::abs(hr / hl) / std::abs(er / el));
        worst_itd_us = std::max(worst_itd_us, std::abs(itd_err) * 1e6);
        worst_ild_db = std::max(worst_ild_db, std::abs(ild_err));
      }
    }
  }
  std::printf("head FIR between its ranges (0.28 to 2 m): ITD within %.2f us, ILD within %.3f dB\n",
              worst_itd_us, worst_ild_db);
  EXPECT_LT(worst_itd_us, 2.0);
  EXPECT_LT(worst_ild_db, 0.2);
}

}  // namespace
}  // namespace avsa::sim
