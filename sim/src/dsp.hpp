#pragma once
// Small signal-processing building blocks of the acoustic simulator (private to avsa_sim).
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "avsa/common/simd.hpp"

namespace avsa::sim::dsp {

/// Tables of the ziggurat method for the standard normal (Marsaglia & Tsang 2000), 256 layers
/// of equal area kV under f(x) = exp(-x^2 / 2), x >= 0: layer i spans heights f(x[i])..f(x[i+1])
/// and width x[i]; layer 0 is the base strip, a rectangle of width kR plus the tail beyond it
/// (x[0] = kV / f(kR) is its equal-area width).
struct NormalZiggurat {
  static constexpr int kLayers = 256;
  static constexpr double kR = 3.6541528853610088;  ///< where the tail starts
  static constexpr double kV = 0.00492867323399;    ///< area of each layer
  std::array<double, kLayers + 1> x{};
  std::array<double, kLayers + 1> f{};

  NormalZiggurat() {
    x[0] = kV / std::exp(-0.5 * kR * kR);
    x[1] = kR;
    for (int i = 1; i < kLayers - 1; ++i) {  // f(x[i+1]) = f(x[i]) + kV / x[i]
      const auto k = static_cast<std::size_t>(i);
      x[k + 1] = std::sqrt(-2.0 * std::log(kV / x[k] + std::exp(-0.5 * x[k] * x[k])));
    }
    x[kLayers] = 0.0;
    for (std::size_t i = 0; i <= kLayers; ++i) f[i] = std::exp(-0.5 * x[i] * x[i]);
  }
  /// The tables, computed once (immutable).
  static const NormalZiggurat& tables() {
    static const NormalZiggurat z;
    return z;
  }
};

/// xoshiro256++ (Blackman and Vigna 2019): a 256-bit state, four words of arithmetic per draw,
/// several times cheaper than mt19937_64 and of equal statistical quality for simulation. Its
/// state is seeded from one 64-bit value through the SplitMix64 sequence, as the authors advise.
class Xoshiro256pp {
 public:
  explicit Xoshiro256pp(std::uint64_t seed) {
    for (auto& w : s_) {
      seed += 0x9e3779b97f4a7c15ULL;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      w = z ^ (z >> 31);
    }
  }
  /// A generator in the given state (known-answer tests).
  static Xoshiro256pp fromState(const std::array<std::uint64_t, 4>& state) {
    Xoshiro256pp g(0);
    g.s_ = state;
    return g;
  }
  std::uint64_t operator()() {
    const std::uint64_t out = rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return out;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::array<std::uint64_t, 4> s_{};
};

/// Seeded random numbers whose sequence is fixed by our own generator and transforms, so that a
/// seed gives the same samples with any standard library.
class Rng {
 public:
  Rng() : Rng(0, 0) {}
  Rng(std::uint64_t seed, std::uint64_t stream)
      : gen_(mix(seed ^ mix(stream + 0x632be59bd9b4e019ULL))), zig_(&NormalZiggurat::tables()) {}
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }
  /// Standard normal by the ziggurat method: one 64-bit draw, a multiply and a compare in 99 %
  /// of the calls (the bits for the layer and for the value are disjoint).
  double gaussian() {
    const NormalZiggurat& z = *zig_;
    for (;;) {
      const std::uint64_t bits = gen_();
      const auto i = static_cast<std::size_t>(bits & 0xffU);
      // The top 53 bits as a signed uniform in [-1, 1).
      const double u = static_cast<double>(static_cast<std::int64_t>(bits) >> 11) * 0x1.0p-52;
      const double v = u * z.x[i];
      if (std::abs(v) < z.x[i + 1]) return v;
      if (i == 0) return u < 0.0 ? -tail() : tail();
      if (z.f[i] + uniform() * (z.f[i + 1] - z.f[i]) < std::exp(-0.5 * v * v)) return v;
    }
  }

 private:
  /// |x| beyond kR (Marsaglia 1964).
  double tail() {
    constexpr double r = NormalZiggurat::kR;
    double t = 0.0;
    double y = 0.0;
    do {
      t = -std::log(1.0 - uniform()) / r;
      y = -std::log(1.0 - uniform());
    } while (2.0 * y < t * t);
    return r + t;
  }
  static std::uint64_t mix(std::uint64_t z) {  // SplitMix64 finaliser
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  Xoshiro256pp gen_;
  const NormalZiggurat* zig_;
};

/// Direct-form-I biquad in double precision.
class Biquad {
 public:
  Biquad() = default;
  Biquad(double b0, double b1, double b2, double a1, double a2)
      : b0_(b0), b1_(b1), b2_(b2), a1_(a1), a2_(a2) {}
  /// RBJ band-pass with 0 dB peak gain.
  static Biquad bandPass(double f0_hz, double q, double fs) {
    const double w = 2.0 * M_PI * f0_hz / fs;
    const double alpha = std::sin(w) / (2.0 * q);
    const double a0 = 1.0 + alpha;
    return {alpha / a0, 0.0, -alpha / a0, -2.0 * std::cos(w) / a0, (1.0 - alpha) / a0};
  }
  /// First-order low-pass g / (1 + s / wc) by the bilinear transform, pre-warped at fc.
  static Biquad firstOrderLowPass(double gain, double fc_hz, double fs) {
    const double k = std::tan(M_PI * fc_hz / fs);
    const double a0 = k + 1.0;
    return {gain * k / a0, gain * k / a0, 0.0, (k - 1.0) / a0, 0.0};
  }
  double operator()(double x) {
    const double y = b0_ * x + b1_ * x1_ + b2_ * x2_ - a1_ * y1_ - a2_ * y2_;
    x2_ = x1_;
    x1_ = x;
    y2_ = y1_;
    y1_ = y;
    return y;
  }
  /// Sum of the squared impulse response: the power gain for white noise.
  [[nodiscard]] double whiteNoisePowerGain() const {
    Biquad copy(b0_, b1_, b2_, a1_, a2_);
    double sum = 0.0;
    for (int n = 0; n < 1 << 16; ++n) {
      const double h = copy(n == 0 ? 1.0 : 0.0);
      sum += h * h;
    }
    return sum;
  }

 private:
  double b0_ = 1.0, b1_ = 0.0, b2_ = 0.0, a1_ = 0.0, a2_ = 0.0;
  double x1_ = 0.0, x2_ = 0.0, y1_ = 0.0, y2_ = 0.0;
};

/// Pink (1/f) noise from white noise: Paul Kellet's refined filter (within 0.05 dB of -3 dB per
/// octave from 9 Hz to Nyquist at 44.1 kHz), normalised to unit RMS.
class PinkFilter {
 public:
  PinkFilter() {
    PinkFilter probe(0);
    double sum = 0.0;
    for (int n = 0; n < 1 << 18; ++n) {
      const double h = probe.raw(n == 0 ? 1.0 : 0.0);
      sum += h * h;
    }
    scale_ = 1.0 / std::sqrt(sum);
  }
  double operator()(double white) { return scale_ * raw(white); }

 private:
  explicit PinkFilter(int /*no normalisation*/) {}
  double raw(double w) {
    b_[0] = 0.99886 * b_[0] + w * 0.0555179;
    b_[1] = 0.99332 * b_[1] + w * 0.0750759;
    b_[2] = 0.96900 * b_[2] + w * 0.1538520;
    b_[3] = 0.86650 * b_[3] + w * 0.3104856;
    b_[4] = 0.55000 * b_[4] + w * 0.5329522;
    b_[5] = -0.7616 * b_[5] - w * 0.0168980;
    const double out = b_[0] + b_[1] + b_[2] + b_[3] + b_[4] + b_[5] + b_[6] + w * 0.5362;
    b_[6] = w * 0.115926;
    return out;
  }
  std::array<double, 7> b_{};
  double scale_ = 1.0;
};

/// Band-limited fractional delay: a Kaiser-windowed sinc of Taps taps (cut-off `cutoff` x
/// Nyquist, Kaiser `beta`), tabulated at Phases fractional offsets, each phase normalised to unit
/// DC gain. Reading at position p uses samples floor(p) - Taps/2 + 1 .. floor(p) + Taps/2.
template <int Taps, int Phases>
class KaiserSincKernel {
 public:
  static constexpr int kTaps = Taps;
  static constexpr int kPhases = Phases;

  explicit KaiserSincKernel(double cutoff = 0.9, double beta = 7.0)
      : table_(static_cast<std::size_t>((kPhases + 1) * kTaps)) {
    const double half = kTaps / 2.0;
    for (int ph = 0; ph <= kPhases; ++ph) {
      const double frac = static_cast<double>(ph) / kPhases;
      double sum = 0.0;
      float* taps = &table_[static_cast<std::size_t>(ph * kTaps)];
      for (int j = 0; j < kTaps; ++j) {
        const double x = (j - kTaps / 2 + 1) - frac;  // tap position relative to p
        const double arg = M_PI * cutoff * x;
        const double sinc = std::abs(x) < 1e-12 ? 1.0 : std::sin(arg) / arg;
        const double r = x / half;
        const double w = std::abs(r) >= 1.0
                             ? 0.0
                             : std::cyl_bessel_i(0.0, beta * std::sqrt(1.0 - r * r)) /
                                   std::cyl_bessel_i(0.0, beta);
        taps[j] = static_cast<float>(sinc * w);
        sum += sinc * w;
      }
      for (int j = 0; j < kTaps; ++j) taps[j] = static_cast<float>(taps[j] / sum);
    }
  }
  /// Taps for fractional offset frac in [0, 1).
  [[nodiscard]] const float* taps(double frac) const {
    const int ph = static_cast<int>(frac * kPhases + 0.5);
    return &table_[static_cast<std::size_t>(ph * kTaps)];
  }

 private:
  std::vector<float> table_;
};

/// The direct paths' reader: 16 taps, cut-off 0.9 x Nyquist, beta 7.
using FractionalDelayKernel = KaiserSincKernel<16, 1024>;

/// Sum of a[j] * b[j] for j < n with eight independent partial sums (one eight-lane vector where
/// the compiler has vector extensions: with a constant n the autovectoriser would rather unroll
/// into scalars). The association of the sums is fixed by the code, so SSE and AVX builds give
/// the same bits (no FMA contraction: -ffp-contract is off for x86 targets without FMA).
/// Inline, so that a multiversioned loop that calls it pays no call per dot product.
inline float dot(const float* a, const float* b, int n) {
  int j = 0;
#if defined(__GNUC__)
  using Lanes = float __attribute__((vector_size(32)));
  Lanes s = {};
  for (; j + 8 <= n; j += 8) {
    Lanes x;
    Lanes y;
    std::memcpy(&x, a + j, sizeof x);
    std::memcpy(&y, b + j, sizeof y);
    s += x * y;
  }
#else
  float s[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (; j + 8 <= n; j += 8) {
    for (int k = 0; k < 8; ++k) s[k] += a[j + k] * b[j + k];
  }
#endif
  float tail = 0.0f;
  for (; j < n; ++j) tail += a[j] * b[j];
  return ((s[0] + s[4]) + (s[1] + s[5])) + ((s[2] + s[6]) + (s[3] + s[7])) + tail;
}

}  // namespace avsa::sim::dsp
