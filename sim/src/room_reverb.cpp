#include "room_reverb.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>

#include "avsa/common/error.hpp"
#include "avsa/common/fftw.hpp"
#include "avsa/robot/types.hpp"
#include "dsp.hpp"

namespace avsa::sim {
namespace {

constexpr double kFs = robot::AudioBlock::kSampleRate;
constexpr int kP = RoomReverb::kBlock;
constexpr int kF = 2 * kP;     // partition FFT size
constexpr int kBins = kP + 1;  // of a kF-point real FFT
constexpr int kSmear = 2048;   // room kept for the crossovers' zero-phase smear (43 ms)
constexpr int kFadeIn = 120;   // the tail's raised-cosine onset, 2.5 ms
constexpr double kMaxTailS = 4.0;
constexpr double kLn1e6 = 13.815510557964274;  // ln(10^6): 60 dB of energy
constexpr std::size_t kBands = kOctaveBandsHz.size();
using Kernel = dsp::KaiserSincKernel<32, 2048>;
using cf = std::complex<float>;

/// An FFTW-aligned array (plans made on one such array run on any other).
template <typename T>
class Aligned {
 public:
  Aligned() = default;
  explicit Aligned(std::size_t n) : p_(fftw::allocateFloat<T>(n)), n_(n) {}
  T* data() const { return p_.get(); }
  std::size_t size() const { return n_; }
  T& operator[](std::size_t i) const { return p_.get()[i]; }
  void zero() const { std::fill_n(p_.get(), n_, T{}); }

 private:
  fftw::FloatBuffer<T> p_;
  std::size_t n_ = 0;
};

fftwf_complex* fc(cf* p) {
  return reinterpret_cast<fftwf_complex*>(p);
}

/// A real FFT pair of size n on scratch arrays.
struct RealFft {
  int n = 0;
  Aligned<float> time;
  Aligned<cf> freq;
  fftw::FloatPlan fwd, inv;
  explicit RealFft(int size)
      : n(size),
        time(static_cast<std::size_t>(size)),
        freq(static_cast<std::size_t>(size / 2 + 1)) {
    const std::string what = "acoustics: room: an FFT of " + std::to_string(n);
    fwd = fftw::planFloat(what, [&] {
      return fftwf_plan_dft_r2c_1d(n, time.data(), fc(freq.data()), FFTW_ESTIMATE);
    });
    inv = fftw::planFloat(what, [&] {
      return fftwf_plan_dft_c2r_1d(n, fc(freq.data()), time.data(), FFTW_ESTIMATE);
    });
  }
  void forward(const float* in, cf* out) const {
    fftwf_execute_dft_r2c(fwd.get(), const_cast<float*>(in), fc(out));
  }
  void inverse(cf* in, float* out) const { fftwf_execute_dft_c2r(inv.get(), fc(in), out); }
  [[nodiscard]] std::size_t bins() const { return static_cast<std::size_t>(n / 2 + 1); }
};

int nextPow2(int n) {
  int p = 1;
  while (p < n) p *= 2;
  return p;
}

/// Complementary octave-band crossovers: W_b(f) = cos^2 of the log2 distance to band b's centre
/// (times pi / 2) between adjacent centres, flat outside the outer centres; sum_b W_b = 1.
std::vector<std::vector<float>> bandWeights(int fft_size) {
  const auto bins = static_cast<std::size_t>(fft_size / 2 + 1);
  std::vector<std::vector<float>> w(kBands, std::vector<float>(bins, 0.0f));
  for (std::size_t k = 0; k < bins; ++k) {
    const double f = static_cast<double>(k) * kFs / fft_size;
    if (f <= kOctaveBandsHz.front()) {
      w.front()[k] = 1.0f;
      continue;
    }
    if (f >= kOctaveBandsHz.back()) {
      w.back()[k] = 1.0f;
      continue;
    }
    const double x = std::log2(f / kOctaveBandsHz.front());
    const auto b = static_cast<std::size_t>(x);
    const double c = std::cos(0.5 * M_PI * (x - static_cast<double>(b)));
    w[b][k] = static_cast<float>(c * c);
    w[b + 1][k] = static_cast<float>(1.0 - c * c);
  }
  return w;
}

/// One response's octave bands (impulse trains or noise, one buffer per band) and their joining:
/// each band's spectrum weighted by its crossover, summed, transformed back.
struct BandFft {
  RealFft fft;
  std::vector<std::vector<float>> weights;
  std::array<Aligned<float>, kBands> bands;
  Aligned<cf> spectrum;
  explicit BandFft(int n) : fft(n), weights(bandWeights(n)), spectrum(fft.bins()) {
    for (auto& b : bands) b = Aligned<float>(static_cast<std::size_t>(n));
  }
  /// The joined response, scaled by fft.n (FFTW's inverse is unnormalised), in fft.time.
  const float* join() {
    spectrum.zero();
    for (std::size_t b = 0; b < kBands; ++b) {
      fft.forward(bands[b].data(), fft.freq.data());
      for (std::size_t k = 0; k < fft.bins(); ++k) spectrum[k] += weights[b][k] * fft.freq[k];
    }
    fft.inverse(spectrum.data(), fft.time.data());
    return fft.time.data();
  }
};

struct ImageSource {
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  OctaveBands wall{};  ///< product of the walls' pressure reflection coefficients
  int order = 0;
};

/// Allen & Berkley's images of orders lo..hi.
std::vector<ImageSource> imageSources(const RoomConfig& room, int lo, int hi) {
  std::array<OctaveBands, 6> beta{};
  for (std::size_t w = 0; w < 6; ++w)
    for (std::size_t b = 0; b < kBands; ++b) beta[w][b] = std::sqrt(1.0 - room.absorption[w][b]);
  std::vector<ImageSource> out;
  for (int px = 0; px < 2; ++px)
    for (int py = 0; py < 2; ++py)
      for (int pz = 0; pz < 2; ++pz)
        for (int qx = -hi; qx <= hi; ++qx)
          for (int qy = -hi; qy <= hi; ++qy)
            for (int qz = -hi; qz <= hi; ++qz) {
              const std::array<int, 3> p{px, py, pz};
              const std::array<int, 3> q{qx, qy, qz};
              std::array<int, 3> low{};
              std::array<int, 3> high{};
              int order = 0;
              for (std::size_t a = 0; a < 3; ++a) {
                // |q - p| reflections off the low wall, |q| off the high wall.
                low[a] = std::abs(q[a] - p[a]);
                high[a] = std::abs(q[a]);
                order += low[a] + high[a];
              }
              if (order < lo || order > hi || order == 0) continue;
              ImageSource im;
              im.order = order;
              im.wall.fill(1.0);
              for (std::size_t a = 0; a < 3; ++a) {
                for (std::size_t b = 0; b < kBands; ++b)
                  im.wall[b] *=
                      std::pow(beta[2 * a][b], low[a]) * std::pow(beta[2 * a + 1][b], high[a]);
                // The image: lo + 2 q len + (1 - 2 p)(x - lo).
                const auto ia = static_cast<Eigen::Index>(a);
                const double l0 = room.min_corner[ia];
                const double len = room.max_corner[ia] - l0;
                im.scale[ia] = 1 - 2 * p[a];
                im.offset[ia] = l0 + 2.0 * q[a] * len - im.scale[ia] * l0;
              }
              out.push_back(im);
            }
  return out;
}

/// out[i] = sum_t hr[t] x[i + t] for t < taps: a short FIR, multiversioned with its dot product
/// inlined.
AVSA_TARGET_CLONES
void firRun(const float* hr, int taps, const float* x, std::size_t len, float* out) {
  for (std::size_t i = 0; i < len; ++i) out[i] = taps > 0 ? dsp::dot(hr, x + i, taps) : 0.0f;
}

}  // namespace

struct RoomReverb::Impl {
  RoomConfig room;
  double c = 340.0;
  const robot::SphereHead* head = nullptr;
  std::vector<ImageSource> images;
  OctaveBands air_np_per_m{};           // air absorption in nepers of pressure per metre
  std::vector<OctaveBands> head_gain;   // |H(f_b, theta)| per degree 0..180
  std::vector<OctaveBands> head_delay;  // its phase delay at f_b, seconds, per degree
  double head_lead = 0.0;               // samples: the most any band arrives before the head centre
  Kernel kernel{0.9, 8.0};

  int tail_start = 0;    // samples: the image sources stop, the tail starts
  int early_parts = 0;   // partitions 0..early_parts-1 follow the image sources
  int parts = 0;         // all partitions
  OctaveBands rt60_s{};  // the tail's decay per band (0: no tail in that band)
  std::array<std::array<std::vector<float>, kBands>, 2>
      tail_early;  // tail in [tail_start, early end)

  RealFft part_fft{kF};
  /// The band shaping's transforms by size (a response as long as the farthest image needs).
  std::map<int, std::unique_ptr<BandFft>> band_ffts;
  struct Arrival {
    OctaveBands at;  // samples, per band
    OctaveBands gains;
  };
  std::array<std::vector<Arrival>, 2> arrivals;
  int active = 1, active_old = 1;  // partitions 0..active-1 of the image sources are non-zero

  // Partition spectra [side][j] (scaled by 1 / kF), the previous early ones for a cross-fade,
  // and the response's first block for the direct convolution.
  std::array<std::vector<Aligned<cf>>, 2> h;
  std::array<std::vector<Aligned<cf>>, 2> h_old;
  std::array<std::vector<float>, 2> h0, h0_old;  // reversed: h0[kP - 1 - m] is tap m
  std::array<int, 2> h0_from{kP, kP}, h0_old_from{kP, kP};

  std::vector<Aligned<cf>> fdl;  // input spectra, slot k mod parts
  Aligned<float> in;             // x[(k - 2) P, (k + 1) P)
  std::array<std::vector<float>, 2> out;
  Aligned<cf> acc, acc_tail;
  Aligned<float> y, y_old;
  std::int64_t block = -1;
  std::size_t filled = 0;
  bool fading = false;
  bool built = false;
  ReverbGeometry last;

  Impl(const AcousticConfig& cfg, const robot::SphereHead* sphere, std::uint64_t stream,
       const ReverbGeometry& g)
      : room(cfg.room),
        c(cfg.speed_of_sound),
        head(sphere),
        images(imageSources(cfg.room, 1, cfg.room.max_order)),
        in(3 * kP),
        acc(kBins),
        acc_tail(kBins),
        y(kF),
        y_old(kF) {
    for (std::size_t b = 0; b < kBands; ++b) {
      if (room.air.enabled)
        air_np_per_m[b] = airAbsorptionDbPerM(kOctaveBandsHz[b], room.air) * std::log(10.0) / 20.0;
    }
    if (head != nullptr) {
      head_gain.resize(181);
      head_delay.resize(181);
      for (int d = 0; d <= 180; ++d) {
        for (std::size_t b = 0; b < kBands; ++b) {
          const auto i = static_cast<std::size_t>(d);
          head_gain[i][b] = std::abs(head->response(kOctaveBandsHz[b], d * M_PI / 180.0));
          head_delay[i][b] = head->phaseDelay(kOctaveBandsHz[b], d * M_PI / 180.0);
          head_lead = std::max(head_lead, -head_delay[i][b] * kFs);
        }
      }
    }
    // The image sources are complete up to the first arrival of an image of a higher order:
    // with a tail, it takes over there. Without one, every image up to max_order is kept, and
    // the response has room for the longest one wherever the source and the receivers move in
    // the room (a distance changes by at most twice the diagonal).
    double first = std::numeric_limits<double>::infinity();
    for (const auto& im : imageSources(room, room.max_order + 1, room.max_order + 2)) {
      for (const auto& r : g.receivers)
        first = std::min(first, (im.offset + im.scale.cwiseProduct(g.source) - r).norm());
    }
    tail_start = std::max(kP, static_cast<int>(first / c * kFs));
    int reach = tail_start;
    if (!room.late_tail) {
      double longest = 0.0;
      for (const auto& im : images) {
        for (const auto& r : g.receivers)
          longest = std::max(longest, (im.offset + im.scale.cwiseProduct(g.source) - r).norm());
      }
      const double diagonal = (room.max_corner - room.min_corner).norm();
      reach = static_cast<int>((longest + 2.0 * diagonal) / c * kFs + head_lead);
    }
    early_parts = (reach + Kernel::kTaps / 2) / kP + 2;
    const int early_len = early_parts * kP;
    fitTail(g);
    int tail_end = early_len;
    if (room.late_tail) {
      double longest = 0.0;
      for (double t : rt60_s) longest = std::max(longest, t);
      tail_end = std::max(early_len,
                          static_cast<int>(std::min(tail_start / kFs + longest, kMaxTailS) * kFs));
    }
    parts = (tail_end + kP - 1) / kP;
    for (int side = 0; side < 2; ++side) {
      auto& hs = h[static_cast<std::size_t>(side)];
      auto& ho = h_old[static_cast<std::size_t>(side)];
      for (int j = 0; j < parts; ++j) hs.emplace_back(kBins);
      for (int j = 0; j < early_parts; ++j) ho.emplace_back(kBins);
      h0[static_cast<std::size_t>(side)].assign(kP, 0.0f);
      h0_old[static_cast<std::size_t>(side)].assign(kP, 0.0f);
      out[static_cast<std::size_t>(side)].assign(kP, 0.0f);
    }
    for (int j = 0; j < parts; ++j) fdl.emplace_back(kBins);
    if (room.late_tail) buildTail(cfg, stream, g, tail_end);
  }

  /// The spectrum of one partition, resp[0, kP) x scale, for the overlap-save sum (which also
  /// takes the inverse transform's 1 / kF).
  void partition(const float* resp, float scale, cf* out) const {
    float* t = part_fft.time.data();
    std::fill_n(t, kF, 0.0f);
    for (int i = 0; i < kP; ++i) t[i] = resp[i] * scale / kF;
    part_fft.forward(t, out);
  }

  /// Band gains of one image at distance r, with the head's shadow at incidence `deg` (whole
  /// degrees) on the receiver's ear when there is a head and deg >= 0.
  OctaveBands imageGains(const ImageSource& im, double r, int deg) const {
    OctaveBands g{};
    const double* hg = nullptr;
    if (head != nullptr && deg >= 0) hg = head_gain[static_cast<std::size_t>(deg)].data();
    for (std::size_t b = 0; b < kBands; ++b) {
      g[b] = im.wall[b] / r;
      if (air_np_per_m[b] > 0.0) g[b] *= std::exp(-air_np_per_m[b] * r);
      if (hg != nullptr) g[b] *= hg[b];
    }
    return g;
  }

  /// Multiplies an image's band gains by the source's pattern: the sound reaches rx from the
  /// image along rx - image; mirrored back by the image's reflections (scale) it is the
  /// direction the sound left the source in.
  static void radiate(OctaveBands& gains, const ImageSource& im, const ReverbGeometry& g,
                      const Eigen::Vector3d& rx) {
    if (g.directivity.pattern == Directivity::Pattern::kOmni) return;
    const Eigen::Vector3d to_rx = rx - (im.offset + im.scale.cwiseProduct(g.source));
    const Eigen::Vector3d emitted = im.scale.cwiseProduct(to_rx).normalized();
    const double cos_theta = emitted.dot(g.directivity.facing_world);
    for (std::size_t b = 0; b < kBands; ++b) gains[b] *= g.directivity.gain(b, cos_theta);
  }

  /// The tail's decay and level per band. The decay: Arau-Puchades' reverberation time
  /// (docs/acoustics.md, "Late tail": Eyring's for equal surfaces, and what measured rooms
  /// with the absorption on some surfaces follow; the images' own mean loss, Millington and
  /// Sette's decay, was 2-3x shorter there). The level: the energy per second of the images
  /// arriving in the last quarter of the time before the tail start, carried to it along
  /// that decay;
  /// without images there (low orders), diffuse theory's level.
  std::array<double, kBands> slope{};  // ln energy per second
  std::array<double, kBands> level{};  // energy per second at tail_start (unit source)
  void fitTail(const ReverbGeometry& g) {
    const double t1 = tail_start / kFs;
    const double t_level = 0.75 * t1;
    OctaveBands late{};
    for (const auto& im : images) {
      const double r = (im.offset + im.scale.cwiseProduct(g.source) - g.receivers[0]).norm();
      const double t = r / c;
      if (t < t_level || t >= t1) continue;
      // The diffuse field at the head, with the source's pattern over the directions its late
      // images left it in (their mean: the pattern's power average).
      OctaveBands radiated = imageGains(im, r, -1);
      radiate(radiated, im, g, g.receivers[0]);
      for (std::size_t b = 0; b < kBands; ++b) late[b] += radiated[b] * radiated[b];
    }
    for (std::size_t b = 0; b < kBands; ++b) {
      const double rt = arauPuchadesRt60(room, b, c);
      slope[b] = std::isfinite(rt) && rt > 0.0 ? -kLn1e6 / rt : 0.0;
      if (late[b] > 0.0) {
        level[b] = late[b] / (t1 - t_level) * std::exp(slope[b] * (t1 - 0.5 * (t_level + t1)));
      } else if (std::isfinite(slope[b])) {
        // Diffuse theory: images of density 1 / V arrive at 4 pi c^3 t^2 / V per second, each
        // with energy exp(slope t) / (c t)^2.
        // A directive source radiates its pattern's mean power, (1 - a)^2 + a^2 / 3, there.
        const double a = g.directivity.alpha()[b];
        level[b] = 4.0 * M_PI * c / room.volume() * std::exp(slope[b] * t1) *
                   ((1.0 - a) * (1.0 - a) + a * a / 3.0);
      }
      if (!(slope[b] < -1e-9)) level[b] = 0.0;  // nothing absorbs: no decay to continue
      rt60_s[b] = level[b] > 0.0 ? -kLn1e6 / slope[b] : 0.0;
    }
  }

  void buildTail(const AcousticConfig& cfg, std::uint64_t stream, const ReverbGeometry& g,
                 int tail_end) {
    const int early_len = early_parts * kP;
    const int t_begin = std::max(0, early_len - kSmear);  // the buffer's first sample
    BandFft bf(nextPow2(tail_end - t_begin + 2 * kSmear));
    // Diffuse-field coherence between the ears, sin(k d) / (k d) at the band centres.
    // (With the sphere head both receivers are its centre and the ears a diameter apart.)
    const double d =
        head != nullptr ? 2.0 * head->radius() : (g.receivers[0] - g.receivers[1]).norm();
    dsp::Rng left_rng(cfg.seed, stream);
    dsp::Rng right_rng(cfg.seed, stream + 1);
    const auto len = static_cast<std::size_t>(tail_end - tail_start);
    std::vector<float> nl(len), nr(len);
    for (std::size_t i = 0; i < len; ++i) {
      nl[i] = static_cast<float>(left_rng.gaussian());
      nr[i] = static_cast<float>(right_rng.gaussian());
    }
    for (int side = 0; side < 2; ++side) {
      for (std::size_t b = 0; b < kBands; ++b) {
        const double kd = 2.0 * M_PI * kOctaveBandsHz[b] / c * d;
        const double gamma = std::sin(kd) / kd;
        const double other = std::sqrt(std::max(0.0, 1.0 - gamma * gamma));
        auto& early = tail_early[static_cast<std::size_t>(side)][b];
        early.assign(static_cast<std::size_t>(std::max(0, early_len - tail_start)), 0.0f);
        bf.bands[b].zero();
        for (std::size_t i = 0; i < len; ++i) {
          const double t = static_cast<double>(i) / kFs;
          const double fade =
              i < kFadeIn ? 0.5 - 0.5 * std::cos(M_PI * static_cast<double>(i) / kFadeIn) : 1.0;
          const double a = std::sqrt(level[b] / kFs) * std::exp(0.5 * slope[b] * t) * fade;
          const double noise = side == 0 ? nl[i] : gamma * nl[i] + other * nr[i];
          const auto v = static_cast<float>(a * noise);
          const auto at = static_cast<std::size_t>(tail_start) + i;
          if (at < static_cast<std::size_t>(early_len))
            early[at - static_cast<std::size_t>(tail_start)] = v;
          bf.bands[b][at - static_cast<std::size_t>(t_begin)] = v;
        }
      }
      // The buffer holds 2 kSmear beyond tail_end: every partition lies inside it.
      const float* resp = bf.join();
      const float scale = 1.0f / static_cast<float>(bf.fft.n);
      for (int j = early_parts; j < parts; ++j)
        partition(resp + (j * kP - t_begin), scale,
                  h[static_cast<std::size_t>(side)][static_cast<std::size_t>(j)].data());
    }
  }

  /// The image sources' part of the response (partitions 0..early_parts-1) for geometry g.
  void buildEarly(const ReverbGeometry& g) {
    const int cutoff = room.late_tail ? tail_start : early_parts * kP - Kernel::kTaps;
    double last_at = 0.0;
    for (std::size_t s = 0; s < 2; ++s) {
      arrivals[s].clear();
      const Eigen::Vector3d& rx = g.receivers[s];
      for (const auto& im : images) {
        const Eigen::Vector3d v = im.offset + im.scale.cwiseProduct(g.source) - rx;
        const double r = v.norm();
        Arrival a{};
        a.at.fill(r / c * kFs);
        if (!(a.at[0] < cutoff + head_lead)) continue;
        int deg = -1;
        if (head != nullptr) {
          // Each band at the sphere's phase delay for its centre: the crossovers join them.
          const double cos_theta = std::clamp(v.dot(g.ears[s]) / r, -1.0, 1.0);
          deg = static_cast<int>(std::lround(std::acos(cos_theta) * 180.0 / M_PI));
          for (std::size_t b = 0; b < kBands; ++b)
            a.at[b] += head_delay[static_cast<std::size_t>(deg)][b] * kFs;
        }
        if (!(a.at[0] < cutoff)) continue;
        a.gains = imageGains(im, r, deg);
        radiate(a.gains, im, g, rx);
        for (double at : a.at) last_at = std::max(last_at, at);
        arrivals[s].push_back(a);
      }
    }
    // Partitions up to the last arrival, its sinc and a block of the crossovers' smear.
    const int need =
        room.late_tail ? early_parts
                       : std::min(early_parts, static_cast<int>(last_at + Kernel::kTaps) / kP + 2);
    const int len = need * kP;
    auto& slot = band_ffts[nextPow2(len + kSmear)];
    if (!slot) slot = std::make_unique<BandFft>(nextPow2(len + kSmear));
    BandFft& bf = *slot;
    const auto n = static_cast<std::size_t>(bf.fft.n);
    for (std::size_t s = 0; s < 2; ++s) {
      for (auto& b : bf.bands) b.zero();
      for (const Arrival& a : arrivals[s]) {
        for (std::size_t b = 0; b < kBands; ++b) {
          const double whole = std::floor(a.at[b]);
          const float* taps = kernel.taps(a.at[b] - whole);
          const auto base = static_cast<long>(whole) - Kernel::kTaps / 2 + 1;
          const long j0 = std::max(0L, -base);
          const long j1 = std::min<long>(Kernel::kTaps, static_cast<long>(n) - base);
          const auto g = static_cast<float>(a.gains[b]);
          float* dst = bf.bands[b].data() + base;
          for (long j = j0; j < j1; ++j) dst[j] += g * taps[j];
        }
      }
      for (std::size_t b = 0; b < kBands; ++b) {
        const auto& early = tail_early[s][b];
        for (std::size_t i = 0; i < early.size(); ++i)
          bf.bands[b][static_cast<std::size_t>(tail_start) + i] += early[i];
      }
      const float* resp = bf.join();
      const float scale = 1.0f / static_cast<float>(n);
      // The first block is convolved directly; the crossovers' smear far below the response's
      // peak (-100 dB) is left out of it, which keeps that convolution short.
      float peak = 0.0f;
      for (int i = 0; i < len; ++i) peak = std::max(peak, std::abs(resp[i]));
      auto& first = h0[s];
      h0_from[s] = kP;
      for (int i = 0; i < kP; ++i) {
        first[static_cast<std::size_t>(kP - 1 - i)] = resp[i] * scale;
        if (h0_from[s] == kP && std::abs(resp[i]) > 1e-5f * peak) h0_from[s] = i;
      }
      for (int j = 1; j < std::max(need, active); ++j) {
        cf* hj = h[s][static_cast<std::size_t>(j)].data();
        if (j >= need) {
          std::fill_n(hj, kBins, cf{});
          continue;
        }
        partition(resp + j * kP, scale, hj);
      }
    }
    active = need;
  }

  double moved(const ReverbGeometry& g) const {
    double m = (g.source - last.source).norm();
    for (std::size_t s = 0; s < 2; ++s) {
      m = std::max(m, (g.receivers[s] - last.receivers[s]).norm());
      if (head != nullptr) m = std::max(m, head->radius() * (g.ears[s] - last.ears[s]).norm());
    }
    return m;
  }

  /// sum_j H_j X_{k-j} over partitions j0..j1-1 into a.
  void accumulate(const std::vector<Aligned<cf>>& hs, int j0, int j1, cf* a) const {
    for (int j = j0; j < j1; ++j) {
      const std::int64_t slot = ((block - j) % parts + parts) % parts;
      const cf* x = fdl[static_cast<std::size_t>(slot)].data();
      const cf* hj = hs[static_cast<std::size_t>(j)].data();
      for (int k = 0; k < kBins; ++k) {
        // The product by hand: operator* calls out of line for C99's NaN recovery.
        a[k] += cf(hj[k].real() * x[k].real() - hj[k].imag() * x[k].imag(),
                   hj[k].real() * x[k].imag() + hj[k].imag() * x[k].real());
      }
    }
  }

  void begin(std::int64_t k, const ReverbGeometry& g) {
    if (k != block + 1) throw Error("acoustics: room: blocks out of order (a bug)");
    block = k;
    filled = 0;
    if (k > 0) {
      std::memmove(in.data(), in.data() + kP, sizeof(float) * 2 * kP);
      std::fill_n(in.data() + 2 * kP, kP, 0.0f);
      part_fft.forward(in.data(), fdl[static_cast<std::size_t>((k - 1) % parts)].data());
    }
    fading = false;
    if (!built || moved(g) >= room.update_distance_m) {
      if (built) {
        active_old = active;
        for (std::size_t s = 0; s < 2; ++s) {
          for (int j = 1; j < active; ++j)
            std::copy_n(h[s][static_cast<std::size_t>(j)].data(), kBins,
                        h_old[s][static_cast<std::size_t>(j)].data());
          h0_old[s] = h0[s];
          h0_old_from[s] = h0_from[s];
        }
        fading = true;
      }
      buildEarly(g);
      last = g;
      built = true;
    }
    for (std::size_t s = 0; s < 2; ++s) {
      acc_tail.zero();
      accumulate(h[s], early_parts, parts, acc_tail.data());
      std::copy_n(acc_tail.data(), kBins, acc.data());
      accumulate(h[s], 1, active, acc.data());
      part_fft.inverse(acc.data(), y.data());
      auto& o = out[s];
      if (fading) {
        accumulate(h_old[s], 1, active_old, acc_tail.data());
        part_fft.inverse(acc_tail.data(), y_old.data());
        for (int i = 0; i < kP; ++i) {
          const float w = (static_cast<float>(i) + 0.5f) / kP;
          o[static_cast<std::size_t>(i)] = (1.0f - w) * y_old[kP + i] + w * y[kP + i];
        }
      } else {
        std::copy_n(y.data() + kP, kP, o.data());
      }
    }
  }

  void pushSamples(const float* x, std::size_t len) {
    if (filled + len > kP) throw Error("acoustics: room: a range crosses a block (a bug)");
    std::copy_n(x, len, in.data() + 2 * kP + filled);
    // Taps m >= from of the reversed first block against x[n - kP + 1 .. n - from].
    const float* x0 = in.data() + 2 * kP + filled - (kP - 1);
    std::array<float, kP> fresh{};
    std::array<float, kP> old{};
    for (std::size_t s = 0; s < 2; ++s) {
      firRun(h0[s].data(), kP - h0_from[s], x0, len, fresh.data());
      float* o = out[s].data() + filled;
      if (fading) {
        firRun(h0_old[s].data(), kP - h0_old_from[s], x0, len, old.data());
        for (std::size_t i = 0; i < len; ++i) {
          const float w = (static_cast<float>(filled + i) + 0.5f) / kP;
          o[i] += (1.0f - w) * old[i] + w * fresh[i];
        }
      } else {
        for (std::size_t i = 0; i < len; ++i) o[i] += fresh[i];
      }
    }
    filled += len;
  }
};

RoomReverb::RoomReverb(const AcousticConfig& cfg, const robot::SphereHead* head,
                       std::uint64_t stream, const ReverbGeometry& initial)
    : impl_(std::make_unique<Impl>(cfg, head, stream, initial)) {}
RoomReverb::~RoomReverb() = default;
RoomReverb::RoomReverb(RoomReverb&&) noexcept = default;
RoomReverb& RoomReverb::operator=(RoomReverb&&) noexcept = default;

void RoomReverb::beginBlock(std::int64_t k, const ReverbGeometry& g) {
  impl_->begin(k, g);
}
void RoomReverb::push(const float* x, std::size_t len) {
  impl_->pushSamples(x, len);
}
const float* RoomReverb::output(int side) const {
  return impl_->out[static_cast<std::size_t>(side)].data();
}

}  // namespace avsa::sim
