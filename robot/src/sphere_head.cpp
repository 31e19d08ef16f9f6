#include "avsa/robot/sphere_head.hpp"

#include <cmath>
#include <vector>

#include "avsa/robot/error.hpp"

namespace avsa::robot {

SphereHead::SphereHead(double radius_m, double speed_of_sound_m_s)
    : a_(radius_m), c_(speed_of_sound_m_s) {
  if (!(radius_m > 0.0) || !(speed_of_sound_m_s > 0.0)) {
    throw Error("sphere head: expected a positive radius and speed of sound");
  }
}

std::complex<double> SphereHead::response(double f_hz, double incidence_rad) const {
  using C = std::complex<double>;
  const double mu = 2.0 * M_PI * std::abs(f_hz) * a_ / c_;  // ka
  if (mu < 1e-9) return {1.0, 0.0};
  // Physics convention exp(-i omega t): outgoing spherical Hankel functions h_m = j_m + i y_m,
  // total surface pressure p = (i / mu^2) sum_m (2m + 1) (-i)^m P_m(cos theta) / h_m'(mu)
  // (Wronskian j y' - j' y = 1 / mu^2). The series converges once m exceeds mu by a margin.
  const int terms = static_cast<int>(mu) + 30;
  const C eix = std::exp(C(0.0, mu));
  C h_prev = C(0.0, -1.0) * eix / mu;       // h_0
  C h_cur = -eix * C(mu, 1.0) / (mu * mu);  // h_1
  const double x = std::cos(incidence_rad);
  double p_prev = 1.0;  // P_0
  double p_cur = x;     // P_1
  C sum = 0.0;
  C minus_i_pow = 1.0;  // (-i)^m
  for (int m = 0; m < terms; ++m) {
    // h_m' from h_{m-1} and h_m: h_0' = -h_1, h_m' = h_{m-1} - (m + 1) h_m / mu.
    C h_m;
    C dh;
    double p_m;
    if (m == 0) {
      h_m = h_prev;
      dh = -h_cur;
      p_m = p_prev;
    } else {
      h_m = h_cur;
      dh = h_prev - static_cast<double>(m + 1) * h_cur / mu;
      p_m = p_cur;
      // advance h and P to m + 1
      const C h_next = static_cast<double>(2 * m + 1) / mu * h_cur - h_prev;
      h_prev = h_cur;
      h_cur = h_next;
      const double p_next = ((2.0 * m + 1.0) * x * p_cur - m * p_prev) / (m + 1.0);
      p_prev = p_cur;
      p_cur = p_next;
    }
    (void)h_m;
    sum += static_cast<double>(2 * m + 1) * minus_i_pow * p_m / dh;
    minus_i_pow *= C(0.0, -1.0);
  }
  const C p = C(0.0, 1.0) / (mu * mu) * sum;
  // DSP convention exp(+i omega t) is the complex conjugate.
  return std::conj(p);
}

double SphereHead::phaseDelay(double f_hz, double incidence_rad) const {
  // The phase wraps above a few hundred Hz; Woodworth's delay is within a fraction of a period
  // of the true one at every frequency, so unwrap relative to it.
  const double omega = 2.0 * M_PI * f_hz;
  const double ww = woodworthDelay(incidence_rad);
  const std::complex<double> residual =
      response(f_hz, incidence_rad) * std::exp(std::complex<double>(0.0, omega * ww));
  return ww - std::arg(residual) / omega;
}

double SphereHead::interauralPhaseDelay(double f_hz, double azimuth_rad) const {
  // The right ear's normal points at azimuth +90 degrees: incidence = 90 deg - azimuth; the
  // left ear's at -90 degrees: incidence = 90 deg + azimuth.
  return phaseDelay(f_hz, M_PI / 2 + azimuth_rad) - phaseDelay(f_hz, M_PI / 2 - azimuth_rad);
}

double SphereHead::interauralLevelDifferenceDb(double f_hz, double azimuth_rad) const {
  return 20.0 * std::log10(std::abs(response(f_hz, M_PI / 2 - azimuth_rad)) /
                           std::abs(response(f_hz, M_PI / 2 + azimuth_rad)));
}

double SphereHead::woodworthDelay(double theta) const {
  return theta <= M_PI / 2 ? -(a_ / c_) * std::cos(theta) : (a_ / c_) * (theta - M_PI / 2);
}

}  // namespace avsa::robot
