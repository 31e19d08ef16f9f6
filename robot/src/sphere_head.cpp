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

std::vector<std::complex<double>> SphereHead::seriesCoefficients(double mu) {
  using C = std::complex<double>;
  // Physics convention exp(-i omega t): outgoing spherical Hankel functions h_m = j_m + i y_m,
  // total surface pressure p = (i / mu^2) sum_m (2m + 1) (-i)^m P_m(cos theta) / h_m'(mu)
  // (Wronskian j y' - j' y = 1 / mu^2). The series converges once m exceeds mu by a margin.
  // Coefficient m here is (i / mu^2) (2m + 1) (-i)^m / h_m'(mu): it does not depend on theta.
  const int terms = static_cast<int>(mu) + 30;
  std::vector<C> coef(static_cast<std::size_t>(terms));
  const C eix = std::exp(C(0.0, mu));
  C h_prev = C(0.0, -1.0) * eix / mu;       // h_0
  C h_cur = -eix * C(mu, 1.0) / (mu * mu);  // h_1
  C minus_i_pow = 1.0;                      // (-i)^m
  const C scale = C(0.0, 1.0) / (mu * mu);
  for (int m = 0; m < terms; ++m) {
    // h_m' from h_{m-1} and h_m: h_0' = -h_1, h_m' = h_{m-1} - (m + 1) h_m / mu.
    C dh;
    if (m == 0) {
      dh = -h_cur;
    } else {
      dh = h_prev - static_cast<double>(m + 1) * h_cur / mu;
      const C h_next = static_cast<double>(2 * m + 1) / mu * h_cur - h_prev;  // h_{m+1}
      h_prev = h_cur;
      h_cur = h_next;
    }
    // 1 / dh as conj(dh) / |dh|^2: the same value without the C Annex G division routine.
    coef[static_cast<std::size_t>(m)] =
        scale * static_cast<double>(2 * m + 1) * minus_i_pow * std::conj(dh) / std::norm(dh);
    minus_i_pow *= C(0.0, -1.0);
  }
  return coef;
}

void SphereHead::sums(const std::vector<std::complex<double>>& coef,
                      std::span<const double> incidences_rad, std::span<std::complex<double>> out) {
  // All angles advance together through the series (m outer): the recurrences of different
  // angles are independent, so the inner loops vectorise instead of waiting on one division
  // chain per angle.
  const std::size_t n = incidences_rad.size();
  std::vector<double> x(n), p_prev(n, 1.0), p_cur(n), re(n, coef[0].real()), im(n, coef[0].imag());
  for (std::size_t i = 0; i < n; ++i) x[i] = std::cos(incidences_rad[i]);
  p_cur = x;  // P_1; P_0 = 1
  for (std::size_t m = 1; m < coef.size(); ++m) {
    const double cr = coef[m].real();
    const double ci = coef[m].imag();
    const auto md = static_cast<double>(m);
    for (std::size_t i = 0; i < n; ++i) {
      re[i] += cr * p_cur[i];
      im[i] += ci * p_cur[i];
      const double p_next = ((2.0 * md + 1.0) * x[i] * p_cur[i] - md * p_prev[i]) / (md + 1.0);
      p_prev[i] = p_cur[i];
      p_cur[i] = p_next;
    }
  }
  // DSP convention exp(+i omega t) is the complex conjugate.
  for (std::size_t i = 0; i < n; ++i) out[i] = {re[i], -im[i]};
}

double SphereHead::ka(double f_hz) const {
  return 2.0 * M_PI * std::abs(f_hz) * a_ / c_;
}

std::complex<double> SphereHead::response(double f_hz, double incidence_rad) const {
  const double mu = ka(f_hz);
  if (mu < 1e-9) return {1.0, 0.0};
  std::complex<double> h;
  sums(seriesCoefficients(mu), std::span(&incidence_rad, 1), std::span(&h, 1));
  return h;
}

void SphereHead::phaseDelays(double f_hz, std::span<const double> incidences_rad,
                             std::span<double> out) const {
  if (out.size() != incidences_rad.size()) {
    throw Error("sphere head: phaseDelays needs one output per incidence");
  }
  std::vector<std::complex<double>> h(out.size());
  responses(f_hz, incidences_rad, h);
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = unwrappedDelay(f_hz, incidences_rad[i], h[i]);
}

void SphereHead::responses(double f_hz, std::span<const double> incidences_rad,
                           std::span<std::complex<double>> out) const {
  if (out.size() != incidences_rad.size()) {
    throw Error("sphere head: responses needs one output per incidence");
  }
  const double mu = ka(f_hz);
  std::vector<std::complex<double>> h(out.size(), 1.0);
  if (mu >= 1e-9) sums(seriesCoefficients(mu), incidences_rad, h);
  std::copy(h.begin(), h.end(), out.begin());
}

double SphereHead::unwrappedDelay(double f_hz, double incidence_rad, std::complex<double> h) const {
  // The phase wraps above a few hundred Hz; Woodworth's delay is within a fraction of a period
  // of the true one at every frequency, so unwrap relative to it.
  const double omega = 2.0 * M_PI * f_hz;
  const double ww = woodworthDelay(incidence_rad);
  const std::complex<double> residual = h * std::exp(std::complex<double>(0.0, omega * ww));
  return ww - std::arg(residual) / omega;
}

double SphereHead::phaseDelay(double f_hz, double incidence_rad) const {
  return unwrappedDelay(f_hz, incidence_rad, response(f_hz, incidence_rad));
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
