#pragma once
// The Hann window's spectrum at fractional bin offsets, for the peak interpolation (Eq. 14-16).
#include <cmath>
#include <complex>

namespace avsa::audio {

/// Dirichlet kernel sum_{n<N} exp(-i 2 pi x n / N).
inline std::complex<double> dirichlet(double x, int n) {
  const double r = x - std::round(x / n) * n;
  if (std::abs(r) < 1e-9) return {static_cast<double>(n), 0.0};
  return std::exp(std::complex<double>(0.0, -M_PI * x * (n - 1) / n)) *
         (std::sin(M_PI * x) / std::sin(M_PI * x / n));
}

/// DFT of the periodic Hann window of n points at (fractional) bin offset x:
/// 0.5 D(x) - 0.25 D(x - 1) - 0.25 D(x + 1). With a = pi x / n and phi = pi x - a the three
/// Dirichlet kernels share their trigonometry: D(x -+ 1) = e^{-i phi} e^{-+i pi / n}
/// sin(pi x) / sin(a -+ pi / n), so two sincos (of a and phi; sin(pi x) = sin(phi + a) from
/// them) replace three complex exponentials and six sines (sin and cos of pi / n are the
/// object's, computed once). Where a denominator vanishes (x or x -+ 1 a multiple of n) each
/// term takes its limit through dirichlet().
class HannKernel {
 public:
  explicit HannKernel(int n) : n_(n), sd_(std::sin(M_PI / n)), cd_(std::cos(M_PI / n)) {}

  std::complex<double> operator()(double x) const {
    const int n = n_;
    const double sd = sd_;
    const double cd = cd_;
    const double a = M_PI * x / n;
    const double sa = std::sin(a);
    const double ca = std::cos(a);
    const double s_minus = sa * cd - ca * sd;  // sin(a - pi / n)
    const double s_plus = sa * cd + ca * sd;   // sin(a + pi / n)
    constexpr double kSingular = 1e-9;
    if (std::abs(sa) < kSingular || std::abs(s_minus) < kSingular || std::abs(s_plus) < kSingular)
      return 0.5 * dirichlet(x, n) - 0.25 * dirichlet(x - 1.0, n) - 0.25 * dirichlet(x + 1.0, n);
    const double phi = M_PI * x - a;
    // The bracket: 0.5 / sin a - 0.25 e^{-i pi / n} / sin(a - pi / n) - 0.25 e^{i pi / n} /
    // sin(a + pi / n).
    const double re = 0.5 / sa - 0.25 * cd / s_minus - 0.25 * cd / s_plus;
    const double im = 0.25 * sd / s_minus - 0.25 * sd / s_plus;
    const double cp = std::cos(phi);
    const double sp = std::sin(phi);
    const double spx = sp * ca + cp * sa;  // sin(pi x) = sin(phi + a)
    // e^{-i phi} sin(pi x) (re + i im)
    return {spx * (cp * re + sp * im), spx * (cp * im - sp * re)};
  }

 private:
  int n_;
  double sd_;
  double cd_;
};

/// HannKernel(n)(x).
inline std::complex<double> hannKernel(double x, int n) {
  return HannKernel(n)(x);
}

}  // namespace avsa::audio
