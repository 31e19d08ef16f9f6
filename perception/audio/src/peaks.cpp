// The peaks of Sect. 7: Eq. (14) to (16) with the corrections of docs/audition.md, above the
// spectral floor.
#include "peaks.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "hann_kernel.hpp"
#include "spectral_floor.hpp"

namespace avsa::audio {
namespace {

using C = std::complex<double>;
constexpr double kFs = robot::AudioBlock::kSampleRate;

/// Eq. (14) with the sign that moves toward the larger neighbour: the two-bin ratio of the
/// Hann window, delta = (2 y3 - y2) / (y2 + y3) bins.
double twoBinOffset(double y1, double y2, double y3) {
  if (y3 >= y1) return (2.0 * y3 - y2) / (y2 + y3);
  return -(2.0 * y1 - y2) / (y1 + y2);
}

/// |z| as sqrt(re^2 + im^2): spectra are far from overflow, so std::abs's scaled hypot (a
/// library call per magnitude) buys nothing here; within an ulp of it.
double magnitude(std::complex<double> z) {
  return std::sqrt(z.real() * z.real() + z.imag() * z.imag());
}

}  // namespace

InterpolatedPeak interpolatePeak(const std::vector<std::complex<float>>& s, int k, int n) {
  const auto at = [&](int j) {
    return C(s[static_cast<std::size_t>(j)].real(), s[static_cast<std::size_t>(j)].imag());
  };
  const C x1 = at(k - 1);
  const C x2 = at(k);
  const C x3 = at(k + 1);
  const HannKernel window(n);
  double k0 = k + twoBinOffset(magnitude(x1), magnitude(x2), magnitude(x3));
  if (k > 16) {
    // The mirror at -k0 is 2 k0 > 32 bins away, where the Hann window's leakage is below
    // -100 dB: the exponential alone fits; c = X(k) / W(k - k0) is Eq. (15) and (16) exactly.
    const C w = window(k - k0);
    const C c = x2 * std::conj(w) / std::norm(w);  // x2 / w without the Annex G library call
    return {k0, 2.0 * magnitude(c), std::arg(c)};
  }
  C c = 0.0;
  // The ratio assumes one complex exponential; a real tone has a mirror at -k0 whose leakage
  // biases low bins. Fit c e^{i...} + conj(c) (mirror) to the three bins, remove the mirror,
  // re-estimate; three rounds converge to well below 0.001 bins.
  for (int iter = 0; iter < 3; ++iter) {
    double ata[2][2] = {{0, 0}, {0, 0}};
    double atb[2] = {0, 0};
    std::array<C, 3> mirror;  // the mirror's kernel at the three bins, for the fit and clean()
    for (int j = k - 1; j <= k + 1; ++j) {
      const C w1 = window(j - k0);
      const C w2 = mirror[static_cast<std::size_t>(j - k + 1)] = window(j + k0);
      const C a_re = w1 + w2;                  // multiplies Re(c)
      const C a_im = C(0.0, 1.0) * (w1 - w2);  // multiplies Im(c)
      const C b = at(j);
      const double rows[2][3] = {{a_re.real(), a_im.real(), b.real()},
                                 {a_re.imag(), a_im.imag(), b.imag()}};
      for (const auto& r : rows) {
        ata[0][0] += r[0] * r[0];
        ata[0][1] += r[0] * r[1];
        ata[1][1] += r[1] * r[1];
        atb[0] += r[0] * r[2];
        atb[1] += r[1] * r[2];
      }
    }
    const double det = ata[0][0] * ata[1][1] - ata[0][1] * ata[0][1];
    if (std::abs(det) < 1e-30) break;
    c = C((atb[0] * ata[1][1] - atb[1] * ata[0][1]) / det,
          (ata[0][0] * atb[1] - ata[0][1] * atb[0]) / det);
    const auto clean = [&](int j) {
      return magnitude(at(j) - std::conj(c) * mirror[static_cast<std::size_t>(j - k + 1)]);
    };
    k0 = k + twoBinOffset(clean(k - 1), clean(k), clean(k + 1));
  }
  // Amplitude and phase of the fitted exponential: c = (A / 2) e^{i phi} for A cos(w n + phi).
  // This is Eq. (15) and (16) evaluated exactly (docs/audition.md).
  return {k0, 2.0 * magnitude(c), std::arg(c)};
}

std::vector<Peak> extractPeaks(const std::vector<std::complex<float>>& left_spectrum,
                               const std::vector<std::complex<float>>& right_spectrum,
                               const std::vector<double>& p, const std::vector<bool>& ignore,
                               const AuditionParameters& params, std::vector<float>* power_db) {
  const auto& s0 = left_spectrum;
  const auto& s1 = right_spectrum;
  const int nb = static_cast<int>(p.size());
  std::vector<Peak> peaks;
  const double bin_hz = kFs / params.fft_size;
  const int k_max = std::min(nb - 2, static_cast<int>(params.max_harmonic_hz / bin_hz) + 1);
  const auto floor = spectralFloor(p, k_max + 2);
  const double snr = std::pow(10.0, params.peak_snr_db / 10.0);
  const double norm = 4.0 / params.fft_size;  // |X| of a sinusoid of amplitude A is A N / 4
  if (power_db != nullptr) {
    std::vector<float>& power_db_out = *power_db;
    power_db_out.resize(static_cast<std::size_t>(nb));
    for (int k = 0; k < nb; ++k) {
      // 10 log10 x = 10 log10(2) log2 x, in single precision (the spectrogram's: 1e-5 dB at
      // -100 dB): log2f is the fast one of the library's logarithms.
      power_db_out[static_cast<std::size_t>(k)] =
          3.01029995663981f *
          std::log2(static_cast<float>(0.5 * p[static_cast<std::size_t>(k)] * norm * norm) +
                    1e-20f);
    }
  }
  for (int k = 2; k <= k_max; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    if (ignore[kk] || p[kk] <= snr * floor[kk] || p[kk] < p[kk - 1] || p[kk] <= p[kk + 1]) continue;
    const auto l = interpolatePeak(s0, k, params.fft_size);
    const auto r = interpolatePeak(s1, k, params.fft_size);
    Peak pk;
    const double wl = l.amplitude;
    const double wr = r.amplitude;
    pk.f_hz =
        (wl + wr > 0.0 ? (wl * l.bin + wr * r.bin) / (wl + wr) : static_cast<double>(k)) * bin_hz;
    pk.level_left = l.amplitude;
    pk.level_right = r.amplitude;
    pk.amplitude = 0.5 * (l.amplitude + r.amplitude);
    pk.phase_left = l.phase;
    pk.phase_right = r.phase;
    pk.bin = k;
    pk.bin_left = {s0[kk].real(), s0[kk].imag()};
    pk.bin_right = {s1[kk].real(), s1[kk].imag()};
    peaks.push_back(pk);
  }
  return peaks;
}

}  // namespace avsa::audio
