// The FIR realisation of the rigid-sphere head against the exact series solution, and the
// series solution against its known limits.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "avsa/robot/error.hpp"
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
  // DESIGN.md section 5: ILD at 90 degrees about 0.3 dB at 262 Hz and 2 dB at 525 Hz.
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

TEST(HeadFilterBank, FirMatchesTheExactSphereAtTheBandsOfInterest) {
  const robot::SphereHead head(kA, kC);
  const HeadFilterBank bank(head, 48000.0);
  for (const double f : {262.0, 525.0, 1050.0, 2100.0}) {
    double worst_itd_us = 0.0;
    double worst_ild_db = 0.0;
    for (double az = -90; az <= 90; az += 5) {
      const double a = az * M_PI / 180.0;
      const auto hr = bank.response(f, M_PI / 2 - a);
      const auto hl = bank.response(f, M_PI / 2 + a);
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

}  // namespace
}  // namespace avsa::sim
