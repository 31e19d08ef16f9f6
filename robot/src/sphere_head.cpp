#include "avsa/robot/sphere_head.hpp"

#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "avsa/common/error.hpp"

namespace avsa::robot {

SphereHead::SphereHead(double radius_m, double speed_of_sound_m_s)
    : a_(radius_m), c_(speed_of_sound_m_s) {
  if (!(radius_m > 0.0) || !(speed_of_sound_m_s > 0.0)) {
    throw Error("sphere head: expected a positive radius and speed of sound");
  }
}

namespace {

using C = std::complex<double>;

/// Outgoing spherical Hankel functions h_m(x) = j_m + i y_m, m = 0, 1, ..., by the upward
/// recurrence h_{m+1} = (2m + 1) / x h_m - h_{m-1} (stable: y_m dominates as m grows), with the
/// derivative h_m' = h_{m-1} - (m + 1) h_m / x (h_0' = -h_1). They grow like (2m - 1)!! / x^(m+1):
/// the pair is rescaled by 2^-512 whenever it exceeds 2^512, and `exponent` counts the scaling,
/// so that ratios of two such sequences stay finite where the values themselves would not.
class HankelSequence {
 public:
  explicit HankelSequence(double x)
      : x_(x),
        prev_(C(0.0, -1.0) * std::exp(C(0.0, x)) / x),
        cur_(-std::exp(C(0.0, x)) * C(x, 1.0) / (x * x)) {}
  /// h_m and h_m' for the current m (times 2^-exponent).
  [[nodiscard]] C value() const { return m_ == 0 ? prev_ : cur_; }
  [[nodiscard]] C derivative() const {
    return m_ == 0 ? -cur_ : prev_ - static_cast<double>(m_ + 1) * cur_ / x_;
  }
  [[nodiscard]] int exponent() const { return exponent_; }
  void next() {
    if (m_ > 0) {
      const C h_next = static_cast<double>(2 * m_ + 1) / x_ * cur_ - prev_;
      prev_ = cur_;
      cur_ = h_next;
    }
    ++m_;
    if (std::abs(cur_.imag()) > 0x1p512 || std::abs(cur_.real()) > 0x1p512) {
      prev_ *= 0x1p-512;
      cur_ *= 0x1p-512;
      exponent_ += 512;
    }
  }

 private:
  double x_;
  C prev_, cur_;  // h_{m-1}, h_m (m = 0: prev_ is h_0 and cur_ h_1)
  int m_ = 0;
  int exponent_ = 0;
};

}  // namespace

std::vector<std::complex<double>> SphereHead::seriesCoefficients(double mu, double rho) {
  // Physics convention exp(-i omega t), outgoing h_m = j_m + i y_m. A point source at r = rho a
  // on the axis: the total surface pressure over the free-field pressure at the centre is
  // H = -(rho / mu) e^{-i mu rho} sum_m (2m + 1) P_m(cos theta) h_m(mu rho) / h_m'(mu) (Duda and
  // Martens 1998, from the incident expansion and the rigid boundary, with the Wronskian
  // j y' - j' y = 1 / mu^2); as rho -> infinity it becomes the plane wave's
  // (i / mu^2) sum_m (2m + 1) (-i)^m P_m(cos theta) / h_m'(mu). The terms fall off once m
  // exceeds mu rho, by 1 / rho per term for a near source.
  const bool plane = !std::isfinite(rho);
  const int terms = plane ? static_cast<int>(mu) + 30
                          : std::min(800, static_cast<int>(mu * rho) + 30 +
                                              static_cast<int>(std::ceil(36.0 / std::log(rho))));
  std::vector<C> coef(static_cast<std::size_t>(terms));
  HankelSequence surface(mu);
  std::optional<HankelSequence> source;
  if (!plane) source.emplace(mu * rho);
  C minus_i_pow = 1.0;  // (-i)^m
  const C plane_scale = C(0.0, 1.0) / (mu * mu);
  const C point_scale = -(rho / mu) * std::exp(C(0.0, -mu * rho));
  for (int m = 0; m < terms; ++m) {
    const C dh = surface.derivative();
    const auto weight = static_cast<double>(2 * m + 1);
    // 1 / dh as conj(dh) / |dh|^2: the same value without the C Annex G division routine.
    if (plane) {
      coef[static_cast<std::size_t>(m)] =
          plane_scale * weight * minus_i_pow * std::conj(dh) / std::norm(dh);
      if (surface.exponent() != 0)
        coef[static_cast<std::size_t>(m)] *= std::ldexp(1.0, -surface.exponent());
    } else {
      const double scale = std::ldexp(1.0, source->exponent() - surface.exponent());
      coef[static_cast<std::size_t>(m)] =
          point_scale * weight * source->value() * std::conj(dh) / std::norm(dh) * scale;
      source->next();
    }
    surface.next();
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
  return response(f_hz, incidence_rad, std::numeric_limits<double>::infinity());
}

std::complex<double> SphereHead::response(double f_hz, double incidence_rad, double range_m) const {
  std::complex<double> h;
  responses(f_hz, std::span(&incidence_rad, 1), std::span(&h, 1), range_m);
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
  responses(f_hz, incidences_rad, out, std::numeric_limits<double>::infinity());
}

void SphereHead::responses(double f_hz, std::span<const double> incidences_rad,
                           std::span<std::complex<double>> out, double range_m) const {
  if (out.size() != incidences_rad.size()) {
    throw Error("sphere head: responses needs one output per incidence");
  }
  if (!(range_m > a_)) throw Error("sphere head: expected a source outside the sphere");
  const double mu = ka(f_hz);
  const double rho = range_m / a_;
  std::vector<std::complex<double>> coef;
  if (mu >= 1e-9) {
    coef = seriesCoefficients(mu, rho);
  } else {
    // The static limit: the potential flow of a point source outside a rigid sphere, over the
    // free field at the centre, sum_m (2m + 1) / (m + 1) rho^-m P_m(cos theta) (1 for a plane
    // wave), to 1e-17.
    coef.push_back(1.0);
    for (double r = 1.0 / rho; r > 1e-17 && coef.size() < 400; r /= rho) {
      const auto m = static_cast<double>(coef.size());
      coef.emplace_back((2.0 * m + 1.0) / (m + 1.0) * r);
    }
  }
  std::vector<std::complex<double>> h(out.size(), 1.0);
  sums(coef, incidences_rad, h);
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
