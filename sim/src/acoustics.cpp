#include "avsa/sim/acoustics.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>

#include "avsa/common/error.hpp"
#include "avsa/robot/sphere_head.hpp"
#include "avsa/robot/wav.hpp"
#include "dsp.hpp"
#include "head_filters.hpp"
#include "motor_noise.hpp"
#include "room_reverb.hpp"
#include "source_signal.hpp"

namespace avsa::sim {
namespace {

using robot::AudioBlock;
using robot::kJointCount;

constexpr double kFs = AudioBlock::kSampleRate;
constexpr int kControl = 48;             // samples per control point: 1 ms
constexpr std::int64_t kRing = 1 << 15;  // source history: 0.68 s, 232 m of path
constexpr std::int64_t kRingMask = kRing - 1;
constexpr int kSincTaps = dsp::FractionalDelayKernel::kTaps;
constexpr int kFirTaps = HeadFilterBank::kTaps;
constexpr double kMotorReferenceM = 0.1;
constexpr double kMinMotorDistanceM = 0.02;
const char* const kMicSites[4] = {"mic_ext_left", "mic_ext_right", "mic_int_left", "mic_int_right"};

/// A linear-phase FIR y = h * x whose response is a(f): band values at their centres, joined
/// by cos^2 crossovers in log frequency (the room's band shaping), 2 delay + 1 taps. Returned
/// reversed, for dsp::dot. The direct path of a source whose pattern changes with frequency
/// uses one (kDirectivityDelay: its pattern's bands are wide apart in level), so does the
/// air's absorption on it (kAirDelay: a smooth response, near 0 where the bands are narrow).
constexpr int kDirectivityDelay = 383;
constexpr int kDirectivityTaps = 2 * kDirectivityDelay + 1;
constexpr int kAirDelay = 48;
std::vector<float> bandFir(const OctaveBands& a, int delay) {
  const int taps = 2 * delay + 1;
  const auto response = [&](double f) {
    if (f <= kOctaveBandsHz.front()) return a.front();
    if (f >= kOctaveBandsHz.back()) return a.back();
    std::size_t b = 0;
    while (f >= kOctaveBandsHz[b + 1]) ++b;
    const double w = std::cos(0.5 * M_PI * std::log2(f / kOctaveBandsHz[b]));
    return w * w * a[b] + (1.0 - w * w) * a[b + 1];
  };
  // A frequency-sampled design on a 4096-point grid, Blackman-windowed.
  constexpr int kGrid = 4096;
  std::vector<double> grid(kGrid / 2 + 1);
  for (int k = 0; k <= kGrid / 2; ++k)
    grid[static_cast<std::size_t>(k)] = response(k * kFs / kGrid);
  std::vector<float> h(static_cast<std::size_t>(taps));
  for (int n = 0; n < taps; ++n) {
    const int m = n - delay;
    double v = grid[0];
    for (int k = 1; k < kGrid / 2; ++k)
      v += 2.0 * grid[static_cast<std::size_t>(k)] * std::cos(2.0 * M_PI * k * m / kGrid);
    v += grid[kGrid / 2] * std::cos(M_PI * m);
    v /= kGrid;
    const double x = 2.0 * M_PI * n / (taps - 1);
    const double window = 0.42 - 0.5 * std::cos(x) + 0.08 * std::cos(2.0 * x);
    h[static_cast<std::size_t>(taps - 1 - n)] = static_cast<float>(v * window);
  }
  return h;
}

/// Linear interpolation helper for the control grid.
double lerp(double a, double b, double w) {
  return a + w * (b - a);
}

/// One propagation path's state for accumulatePath().
struct PathRun {
  const float* ring;  // the source's doubled history ring
  const dsp::FractionalDelayKernel* kernel;
  double delay0, delay1;  // samples, at the segment's two control points
  double gain0, gain1;
  const float* fir;  // reversed head FIR, or null for a path without one
  float* hist;       // doubled ring of the FIR input
  int hist_pos;
  // A pattern that changes with frequency: the ring of the source's a(f)-filtered signal
  // and its gains, -gain (1 - cos theta) (null: none).
  const float* ring_a;
  double a_gain0, a_gain1;
  // Air absorption on the path: the ring of the source's alpha(f)-filtered signal (nepers per
  // metre) and its gains, -gain x range (null: lossless air).
  const float* ring_air;
  double air_gain0, air_gain1;
};

/// Adds one path's sound over [n0, n0 + len) to out: fractional delay and gain interpolated
/// linearly over the control segment (sample i is at i_seg + i of it), then the head FIR.
/// Multiversioned with its dot products inlined: the innermost loop of the propagator.
AVSA_TARGET_CLONES
void accumulatePath(PathRun& p, std::int64_t i_seg, std::int64_t n0, std::size_t len, double* out) {
  // len <= kControl: render() never lets a range cross a control segment.
  // Read positions in ring coordinates from the segment's start (fits an int, and a sample's
  // position does not depend on where a block starts); independent per sample, so this
  // vectorises, and only the history reads are scalar.
  double frac[kControl];
  int index[kControl];
  double gain[kControl];
  const double origin = static_cast<double>(((n0 - i_seg) & kRingMask) + kRing);
  const double d0 = p.delay0;
  const double d1 = p.delay1;
  const double g0 = p.gain0;
  const double g1 = p.gain1;
  const auto j0 = static_cast<double>(i_seg);
  const auto count = static_cast<int>(len);
  for (int i = 0; i < count; ++i) {  // an int counter: it converts to double in vector lanes
    const double j = j0 + static_cast<double>(i);
    const double w = j / kControl;
    frac[i] = origin + j - lerp(d0, d1, w);  // the position, for now
    gain[i] = lerp(g0, g1, w);
  }
  for (std::size_t i = 0; i < len; ++i) {
    // floor() by truncation of a positive position: std::floor is a library call on baseline
    // x86-64.
    index[i] = static_cast<int>(frac[i]);
    frac[i] -= static_cast<double>(index[i]);
  }
  for (std::size_t i = 0; i < len; ++i) {
    const auto base = index[i] - kSincTaps / 2 + 1;
    const float* taps = p.kernel->taps(frac[i]);
    float v = static_cast<float>(gain[i]) *
              dsp::dot(taps, &p.ring[static_cast<std::size_t>(base & kRingMask)], kSincTaps);
    if (p.ring_a != nullptr) {  // g = 1 - a(f) (1 - cos theta)
      const double w = (j0 + static_cast<double>(i)) / kControl;
      v += static_cast<float>(lerp(p.a_gain0, p.a_gain1, w)) *
           dsp::dot(taps, &p.ring_a[static_cast<std::size_t>(base & kRingMask)], kSincTaps);
    }
    if (p.ring_air != nullptr) {  // exp(-alpha(f) r) ~ 1 - alpha(f) r
      const double w = (j0 + static_cast<double>(i)) / kControl;
      v += static_cast<float>(lerp(p.air_gain0, p.air_gain1, w)) *
           dsp::dot(taps, &p.ring_air[static_cast<std::size_t>(base & kRingMask)], kSincTaps);
    }
    if (p.fir != nullptr) {
      p.hist_pos = (p.hist_pos + 1) % kFirTaps;
      p.hist[static_cast<std::size_t>(p.hist_pos)] = v;
      p.hist[static_cast<std::size_t>(p.hist_pos + kFirTaps)] = v;
      out[i] += dsp::dot(p.fir, &p.hist[static_cast<std::size_t>(p.hist_pos + 1)], kFirTaps);
    } else {
      out[i] += v;
    }
  }
}

}  // namespace

HarmonicTone HarmonicTone::flute() {
  return {525.0, {1.0, 0.35, 0.15, 0.08, 0.04}, 0.0, 5.0};
}

HarmonicTone HarmonicTone::violin() {
  HarmonicTone t{262.0, {}, 0.0, 5.5};
  for (int h = 1; h <= 12; ++h) t.harmonic_amplitudes.push_back(1.0 / h);
  return t;
}

OctaveBands Directivity::alpha() const {
  switch (pattern) {
    case Pattern::kOmni:
      return OctaveBands{};
    case Pattern::kCardioid:
      return {0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5};
    case Pattern::kSupercardioid:
      return {0.63, 0.63, 0.63, 0.63, 0.63, 0.63, 0.63};
    case Pattern::kInstrument:
      return {0.0, 0.05, 0.15, 0.3, 0.45, 0.55, 0.6};
  }
  return OctaveBands{};
}

double Directivity::gain(std::size_t band, double cos_theta) const {
  return 1.0 - alpha()[band] * (1.0 - cos_theta);
}

double AcousticConfig::coverLossDb(double f) const {
  return cover_tl_db + 10.0 * std::log10(1.0 + (f / cover_tl_corner_hz) * (f / cover_tl_corner_hz));
}

std::array<OctaveBands, 6> RoomConfig::uniformAbsorption(double alpha) {
  std::array<OctaveBands, 6> a{};
  for (auto& wall : a) wall.fill(alpha);
  return a;
}

double RoomConfig::volume() const {
  const Eigen::Vector3d l = max_corner - min_corner;
  return l.x() * l.y() * l.z();
}

double RoomConfig::surfaceArea() const {
  const Eigen::Vector3d l = max_corner - min_corner;
  return 2.0 * (l.x() * l.y() + l.y() * l.z() + l.x() * l.z());
}

double RoomConfig::meanAbsorption(std::size_t band) const {
  const Eigen::Vector3d l = max_corner - min_corner;
  // Walls -x, +x are y by z; -y, +y are x by z; floor and ceiling x by y.
  const std::array<double, 6> area{l.y() * l.z(), l.y() * l.z(), l.x() * l.z(),
                                   l.x() * l.z(), l.x() * l.y(), l.x() * l.y()};
  double sum = 0.0;
  for (std::size_t w = 0; w < 6; ++w) sum += area[w] * absorption[w][band];
  return sum / surfaceArea();
}

double eyringRt60(const RoomConfig& room, std::size_t band, double c) {
  const double v = room.volume();
  const double alpha = room.meanAbsorption(band);
  // Air: m = alpha_air / (10 log10 e) per metre of energy.
  const double m = room.air.enabled ? airAbsorptionDbPerM(kOctaveBandsHz[band], room.air) /
                                          (10.0 / std::log(10.0))
                                    : 0.0;
  const double loss = -room.surfaceArea() * std::log1p(-std::min(alpha, 1.0)) + 4.0 * m * v;
  return 24.0 * std::log(10.0) * v / (c * loss);
}

double arauPuchadesRt60(const RoomConfig& room, std::size_t band, double c) {
  const double v = room.volume();
  const double s = room.surfaceArea();
  const Eigen::Vector3d l = room.max_corner - room.min_corner;
  const double m = room.air.enabled ? airAbsorptionDbPerM(kOctaveBandsHz[band], room.air) /
                                          (10.0 / std::log(10.0))
                                    : 0.0;
  // The pairs of opposite surfaces (x walls, y walls, floor and ceiling): each pair's Eyring
  // time with its own mean absorption, weighted geometrically by the pair's share of the area.
  const std::array<double, 3> pair_area{2.0 * l.y() * l.z(), 2.0 * l.x() * l.z(),
                                        2.0 * l.x() * l.y()};
  double log_t = 0.0;
  for (std::size_t p = 0; p < 3; ++p) {
    const double alpha =
        std::min(0.5 * (room.absorption[2 * p][band] + room.absorption[2 * p + 1][band]), 1.0);
    const double loss = -s * std::log1p(-alpha) + 4.0 * m * v;
    if (!(loss > 0.0)) return std::numeric_limits<double>::infinity();
    log_t += pair_area[p] / s * std::log(24.0 * std::log(10.0) * v / (c * loss));
  }
  return std::exp(log_t);
}

double airAbsorptionDbPerM(double f, const AirAbsorption& air) {
  // ISO 9613-1:1993, Eq. (3) to (5) and Annex B's saturation pressure.
  constexpr double kRefKpa = 101.325;
  constexpr double kT0 = 293.15;   // reference temperature, K
  constexpr double kT01 = 273.16;  // triple-point isotherm, K
  const double t = air.temperature_c + 273.15;
  const double pa = air.pressure_kpa / kRefKpa;
  const double psat = std::pow(10.0, -6.8346 * std::pow(kT01 / t, 1.261) + 4.6151);
  const double h = air.humidity_percent * psat / pa;  // molar concentration of water vapour, %
  const double fr_o = pa * (24.0 + 4.04e4 * h * (0.02 + h) / (0.391 + h));
  const double fr_n = pa * std::pow(t / kT0, -0.5) *
                      (9.0 + 280.0 * h * std::exp(-4.170 * (std::cbrt(kT0 / t) - 1.0)));
  const double f2 = f * f;
  return 8.686 * f2 *
         (1.84e-11 / pa * std::sqrt(t / kT0) +
          std::pow(t / kT0, -2.5) * (0.01275 * std::exp(-2239.1 / t) / (fr_o + f2 / fr_o) +
                                     0.1068 * std::exp(-3352.0 / t) / (fr_n + f2 / fr_n)));
}

double splToAmplitude(double db_spl, double full_scale_db_spl) {
  return std::pow(10.0, (db_spl - full_scale_db_spl) / 20.0);
}

struct AcousticPropagator::Impl {
  struct Snapshot {
    double t = 0.0;
    std::vector<Eigen::Vector3d> sources;
    std::array<Eigen::Vector3d, 4> mics;
    Eigen::Vector3d head = Eigen::Vector3d::Zero();
    std::array<Eigen::Vector3d, kJointCount> motors;
    std::array<double, kJointCount> speed{};
  };

  /// A source: its signal and the history of it that the paths read.
  struct Source : SignalGenerator {
    using SignalGenerator::SignalGenerator;
    std::vector<float> ring = std::vector<float>(2 * kRing, 0.0f);  // doubled for contiguous reads
    // A pattern that changes with frequency, or air absorption: linear-phase filters of the
    // signal read `delay` samples ahead (the longest filter's delay) into dir_hist; x at
    // their centre goes into `ring`, its a(f)-filtered copy into ring_a, its alpha(f)-filtered
    // one into ring_air (all doubled).
    std::vector<float> dir_fir;   // reversed taps
    std::vector<float> air_fir;   // reversed taps
    std::vector<float> dir_hist;  // doubled ring of the raw samples (kDirectivityTaps)
    int dir_pos = 0;
    int delay = 0;  // samples the signal is read ahead
    bool primed = false;
    std::vector<float> ring_a;
    std::vector<float> ring_air;
    /// Appends a raw sample; returns the newest (newest[-d]: d samples before it).
    const float* push(float v) {
      dir_pos = (dir_pos + 1) % kDirectivityTaps;
      const auto k = static_cast<std::size_t>(dir_pos);
      dir_hist[k] = v;
      dir_hist[k + kDirectivityTaps] = v;
      return &dir_hist[k + kDirectivityTaps];
    }
  };

  struct Ctrl {
    double delay = 0.0;  // samples
    double gain = 0.0;
    double theta = 0.0;
    double range = 0.0;     // m from the head centre (sphere head)
    double a_gain = 0.0;    // -gain (1 - cos theta): a pattern that changes with frequency
    double air_gain = 0.0;  // -gain x path length: air absorption
  };

  struct Path {
    int source = 0;
    int side = 0;  // 0 left, 1 right
    bool fir = false;
    Ctrl c0, c1;
    std::vector<float> coeffs;  // reversed FIR for this segment
    std::vector<float> hist;    // doubled ring of the FIR input
    int hist_pos = 0;
    double tau = -1.0;  // travel time at the last control point (s): the next one's first guess
  };

  Impl(const World& world, AcousticConfig c, std::vector<SoundSource> specs_in)
      : cfg(std::move(c)),
        head(world.numeric("cover_radius_m").at(0), checkedSpeed(cfg.speed_of_sound)),
        specs(std::move(specs_in)) {
    validate(world, specs);
    if (cfg.head == HeadModel::kSphere) {
      bank = std::make_unique<HeadFilterBank>(head, kFs);
      const double reader = (kSincTaps / 2 + 2) / kFs - bank->bulkDelay(0.0);
      min_head_range = std::max(HeadFilterBank::kRanges.front(), reader * cfg.speed_of_sound);
    }
    for (std::size_t i = 0; i < specs.size(); ++i) {
      Source s(specs[i], cfg.full_scale_db_spl, dsp::Rng(cfg.seed, 100 + i));
      s.spec.directivity.facing_world.normalize();
      if (s.spec.directivity.frequencyDependent()) {
        s.dir_fir = bandFir(s.spec.directivity.alpha(), kDirectivityDelay);
        s.ring_a.assign(2 * kRing, 0.0f);
        s.delay = kDirectivityDelay;
      }
      if (airOnDirectPath()) {
        OctaveBands alpha{};  // nepers of pressure per metre
        for (std::size_t b = 0; b < kOctaveBandsHz.size(); ++b)
          alpha[b] = airAbsorptionDbPerM(kOctaveBandsHz[b], cfg.room.air) * std::log(10.0) / 20.0;
        s.air_fir = bandFir(alpha, kAirDelay);
        air_max_np_per_m = *std::max_element(alpha.begin(), alpha.end());
        s.ring_air.assign(2 * kRing, 0.0f);
        s.delay = std::max(s.delay, kAirDelay);
      }
      if (s.delay > 0) s.dir_hist.assign(2 * kDirectivityTaps, 0.0f);
      sources.push_back(std::move(s));
    }
    for (int s = 0; s < static_cast<int>(sources.size()); ++s) {
      for (int side = 0; side < 2; ++side) {
        Path p;
        p.source = s;
        p.side = side;
        p.fir = bank != nullptr;
        if (p.fir) {
          p.coeffs.assign(kFirTaps, 0.0f);
          p.hist.assign(2 * kFirTaps, 0.0f);
        }
        paths.push_back(std::move(p));
      }
    }
    reverbs.resize(sources.size());
    const double tl = std::pow(10.0, -cfg.cover_tl_db / 20.0);
    for (int side = 0; side < 2; ++side) {
      tl_outside[side] = dsp::Biquad::firstOrderLowPass(tl, cfg.cover_tl_corner_hz, kFs);
      tl_motor[side] = tl_outside[side];
    }
    for (int j = 0; j < kJointCount; ++j) {
      const JointInfo& info = world.joint(static_cast<robot::Joint>(j));
      motors[static_cast<std::size_t>(j)] = MotorNoise(
          cfg.motors, static_cast<std::size_t>(j), cfg.full_scale_db_spl, info.speed_limit,
          robot::degToRad(world.numeric("moving_threshold_deg_s").at(0)), cfg.seed);
    }
    for (int c = 0; c < 4; ++c)
      self_noise.emplace_back(cfg.seed, 400 + static_cast<std::uint64_t>(c));
    self_noise_rms =
        std::isfinite(cfg.self_noise_dbfs) ? std::pow(10.0, cfg.self_noise_dbfs / 20.0) : 0.0;
  }

  /// The air's loss on the direct path, as the room's images have it on theirs.
  [[nodiscard]] bool airOnDirectPath() const { return cfg.room.enabled && cfg.room.air.enabled; }

  static double checkedSpeed(double c) {
    if (!(c > 0.0) || !std::isfinite(c)) throw Error("acoustics: speed_of_sound: expected > 0 m/s");
    return c;
  }

  void validate(const World& world, const std::vector<SoundSource>& specs) const {
    const auto fail = [](const std::string& field, const std::string& expected) {
      throw Error("acoustics: " + field + ": expected " + expected);
    };
    if (!(cfg.cover_tl_db >= 0.0)) fail("cover_tl_db", "a loss >= 0 dB");
    if (!(cfg.cover_tl_corner_hz > 0.0)) fail("cover_tl_corner_hz", "a frequency > 0 Hz");
    if (!std::isfinite(cfg.full_scale_db_spl)) fail("full_scale_db_spl", "a finite level");
    if (std::isnan(cfg.self_noise_dbfs) || cfg.self_noise_dbfs > 0.0) {
      fail("self_noise_dbfs", "a level <= 0 dBFS (or -inf for none)");
    }
    if (cfg.room.enabled) {
      const RoomConfig& room = cfg.room;
      if (room.max_order < 0 || room.max_order > RoomConfig::kMaxOrder)
        fail("room.max_order", "0.." + std::to_string(RoomConfig::kMaxOrder));
      for (const auto& wall : room.absorption) {
        for (double a : wall) {
          if (!(a >= 0.0 && a <= 1.0)) fail("room.absorption", "values in 0..1");
        }
      }
      if (!room.min_corner.allFinite() || !room.max_corner.allFinite() ||
          !((room.max_corner - room.min_corner).minCoeff() > 0.0)) {
        fail("room.max_corner", "a corner above min_corner on every axis");
      }
      if (!(room.update_distance_m > 0.0 && room.update_distance_m <= 1.0))
        fail("room.update_distance_m", "0 < d <= 1 m");
      if (room.air.enabled) {
        if (!(room.air.temperature_c >= -50.0 && room.air.temperature_c <= 60.0))
          fail("room.air.temperature_c", "-50..60 degrees C");
        if (!(room.air.humidity_percent >= 0.0 && room.air.humidity_percent <= 100.0))
          fail("room.air.humidity_percent", "0..100 %");
        if (!(room.air.pressure_kpa >= 10.0 && room.air.pressure_kpa <= 200.0))
          fail("room.air.pressure_kpa", "10..200 kPa");
      }
    }
    for (const char* site : kMicSites) (void)world.sitePose(site);
    (void)world.bodyPose("head");
    std::map<std::string, int> names;
    for (const auto& s : specs) {
      const std::string where = s.label();
      if (s.name.empty()) fail("source name", "a non-empty name");
      if (names[s.name]++ > 0) fail(where, "a unique name");
      try {
        (void)world.bodyPose(s.body);
      } catch (const Error& e) {
        throw Error(where + ": body '" + s.body + "': " + e.what());
      }
      if (!std::isfinite(s.level_db_spl)) fail(where + ": level_db_spl", "a finite level");
      if (!(s.attack_s >= 0.0) || !(s.release_s >= 0.0))
        fail(where + ": attack_s/release_s", ">= 0 s");
      if (!(s.stop_s >= s.start_s)) fail(where + ": stop_s", "a time after start_s");
      if (!s.directivity.facing_world.allFinite() || !(s.directivity.facing_world.norm() > 1e-9))
        fail(where + ": directivity.facing", "a direction (a non-zero vector)");
      if (const auto* t = std::get_if<HarmonicTone>(&s.signal)) {
        if (!(t->f0_hz > 0.0 && t->f0_hz < 20000.0)) fail(where + ": f0_hz", "0 < f0 < 20000 Hz");
        if (t->harmonic_amplitudes.empty())
          fail(where + ": harmonic_amplitudes", "at least one amplitude");
        if (!(t->vibrato_depth >= 0.0 && t->vibrato_depth < HarmonicTone::kMaxVibratoDepth))
          fail(where + ": vibrato_depth", "0 <= depth < 0.5");
      }
    }
  }

  /// The i with snaps[i].t <= t < snaps[i + 1].t, for front().t < t < back().t. Captures are
  /// usually evenly spaced (one per physics step), so the interpolated guess is within a step or
  /// two; a binary search takes over when it is not.
  std::size_t bracket(double t) const {
    const std::size_t last = snaps.size() - 1;
    const double span = snaps.back().t - snaps.front().t;
    auto i = static_cast<std::size_t>((t - snaps.front().t) / span * static_cast<double>(last));
    i = std::min(i, last - 1);
    for (int step = 0; step < 4; ++step) {
      if (snaps[i].t > t) {
        --i;
      } else if (snaps[i + 1].t <= t) {
        ++i;
      } else {
        return i;
      }
    }
    const auto it = std::upper_bound(snaps.begin(), snaps.end(), t,
                                     [](double v, const Snapshot& x) { return v < x.t; });
    return static_cast<std::size_t>(it - snaps.begin()) - 1;
  }

  Snapshot geometryAt(double t) const {
    if (snaps.empty()) throw Error("acoustics: render() before the first capture()");
    if (t <= snaps.front().t) return snaps.front();
    if (t >= snaps.back().t) return snaps.back();
    const std::size_t i = bracket(t);
    const Snapshot& a = snaps[i];
    const Snapshot& b = snaps[i + 1];
    const double w = (t - a.t) / (b.t - a.t);
    Snapshot s = a;
    s.t = t;
    for (std::size_t k = 0; k < s.sources.size(); ++k)
      s.sources[k] = a.sources[k] + w * (b.sources[k] - a.sources[k]);
    for (std::size_t k = 0; k < 4; ++k) s.mics[k] = a.mics[k] + w * (b.mics[k] - a.mics[k]);
    s.head = a.head + w * (b.head - a.head);
    for (std::size_t k = 0; k < kJointCount; ++k) {
      s.motors[k] = a.motors[k] + w * (b.motors[k] - a.motors[k]);
      s.speed[k] = lerp(a.speed[k], b.speed[k], w);
    }
    return s;
  }

  /// Source position at the emission time of the sound that reaches `receiver` at g.t: the
  /// retarded time t - tau with tau = |x_src(t - tau) - receiver| / c, by fixed-point iteration
  /// (it contracts by v / c per step). Cold (the first control point): two steps from the
  /// present position, after which the position is off by (v / c)^2 of the source's
  /// displacement during tau (1e-4 samples of delay at 1 m/s and 30 m). Warm: one step from the
  /// previous control point's tau, which is off by |d tau / dt| x 1 ms, so the position by v
  /// times that (4e-4 samples at 1 m/s with the head turning).
  Eigen::Vector3d emittedFrom(Path& p, const Snapshot& g, const Eigen::Vector3d& receiver) const {
    const auto s = static_cast<std::size_t>(p.source);
    Eigen::Vector3d src;
    if (p.tau >= 0.0) {
      src = sourcePositionAt(s, g.t - p.tau);
    } else {
      src = g.sources[s];
      for (int it = 0; it < 2; ++it) {
        const double tau = (src - receiver).norm() / cfg.speed_of_sound;
        src = sourcePositionAt(s, g.t - tau);
      }
    }
    p.tau = (src - receiver).norm() / cfg.speed_of_sound;
    return src;
  }

  /// A source inside the head (its sphere, or within 1 cm of a free-field microphone) has no
  /// propagation path (at the centre the direction is 0/0: a WAV of NaN); one outside the room,
  /// or within 1 cm of a wall, has no image sources that mean anything; nor has a room whose
  /// walls do not hold the head (its sphere) and every microphone.
  void checkSources(const Snapshot& g) const {
    constexpr double kMargin = 0.01;
    if (cfg.room.enabled) {
      const double head_extent = cfg.head == HeadModel::kSphere ? head.radius() : 0.0;
      const auto holds = [&](const Eigen::Vector3d& p, double extent, const std::string& what) {
        for (int a = 0; a < 3; ++a) {
          if (p[a] - extent > cfg.room.min_corner[a] + kMargin &&
              p[a] + extent < cfg.room.max_corner[a] - kMargin)
            continue;
          char b[320];
          std::snprintf(b, sizeof(b),
                        ": %s at t = %.3f s, world (%.3f, %.3f, %.3f) m, is not inside the room "
                        "(its %c spans %.3f to %.3f m); expected a room that holds the robot's "
                        "head and every source, 1 cm from every wall",
                        what.c_str(), g.t, p.x(), p.y(), p.z(), "xyz"[a], cfg.room.min_corner[a],
                        cfg.room.max_corner[a]);
          throw Error(cfg.room.where + b);
        }
      };
      holds(g.head, head_extent, "the robot's head");
      for (std::size_t k = 0; k < g.mics.size(); ++k)
        holds(g.mics[k], 0.0, std::string("microphone ") + kMicSites[k]);
    }
    for (std::size_t i = 0; i < sources.size(); ++i) {
      const Eigen::Vector3d& p = g.sources[i];
      const auto where = [&] {
        char b[160];
        std::snprintf(b, sizeof(b), " at t = %.3f s, world (%.3f, %.3f, %.3f) m", g.t, p.x(), p.y(),
                      p.z());
        return std::string(b);
      };
      const std::string name = sources[i].spec.label();
      if (cfg.head == HeadModel::kSphere) {
        const double r = (p - g.head).norm();
        if (!(r > head.radius() + kMargin))
          throw Error(name + where() + ": " + std::to_string(r) +
                      " m from the head centre, inside the head (its radius is " +
                      std::to_string(head.radius()) + " m); expected a source outside it");
        if (r < min_head_range) {
          char b[240];
          std::snprintf(b, sizeof(b),
                        ": %.3f m from the head centre (%.3f m from its surface); the head model "
                        "needs at least %.3f m (%.3f m from the surface)",
                        r, r - head.radius(), min_head_range, min_head_range - head.radius());
          throw Error(name + where() + b);
        }
      } else {
        for (const auto& mic : g.mics) {
          if (!((p - mic).norm() > kMargin))
            throw Error(name + where() + ": on a microphone; expected at least 1 cm away");
        }
      }
      if (cfg.room.enabled) {
        for (int a = 0; a < 3; ++a) {
          if (!(p[a] > cfg.room.min_corner[a] + kMargin && p[a] < cfg.room.max_corner[a] - kMargin))
            throw Error(name + where() + ": outside the room or on a wall (the room spans " +
                        std::string("xyz").substr(static_cast<std::size_t>(a), 1) + " " +
                        std::to_string(cfg.room.min_corner[a]) + " to " +
                        std::to_string(cfg.room.max_corner[a]) +
                        " m); expected inside, at least 1 cm from every wall");
        }
      }
    }
  }

  Eigen::Vector3d sourcePositionAt(std::size_t s, double t) const {
    if (t <= snaps.front().t) return snaps.front().sources[s];
    if (t >= snaps.back().t) return snaps.back().sources[s];
    const std::size_t i = bracket(t);
    const Snapshot& a = snaps[i];
    const Snapshot& b = snaps[i + 1];
    const double w = (t - a.t) / (b.t - a.t);
    return a.sources[s] + w * (b.sources[s] - a.sources[s]);
  }

  /// Unit vectors from the head centre to the external microphones (the sphere's ear axes),
  /// once per control point for all the paths.
  static std::array<Eigen::Vector3d, 2> earAxes(const Snapshot& g) {
    return {(g.mics[0] - g.head).normalized(), (g.mics[1] - g.head).normalized()};
  }

  Ctrl pathCtrl(Path& p, const Snapshot& g, const std::array<Eigen::Vector3d, 2>& ears) const {
    const Eigen::Vector3d receiver =
        cfg.head == HeadModel::kSphere ? g.head : g.mics[static_cast<std::size_t>(p.side)];
    const Eigen::Vector3d src = emittedFrom(p, g, receiver);
    const double c = cfg.speed_of_sound;
    Ctrl out;
    if (cfg.head == HeadModel::kSphere) {
      const Eigen::Vector3d v = src - g.head;
      const double r = v.norm();
      const Eigen::Vector3d& normal = ears[static_cast<std::size_t>(p.side)];
      const double cos_theta = std::clamp(v.dot(normal) / r, -1.0, 1.0);
      out.theta = std::acos(cos_theta);  // the head filter's angle and range
      out.range = r;
      // Bulk delay + residual FIR.
      out.delay = (r / c + bank->bulkDelay(out.theta)) * kFs;
      out.gain = 1.0 / r;
    } else {
      const double r = (src - g.mics[static_cast<std::size_t>(p.side)]).norm();
      out.delay = r / c * kFs;
      out.gain = 1.0 / r;
      out.range = r;
    }
    // The pattern for the direction the sound leaves the source in, toward the receiver.
    const Directivity& dir = sources[static_cast<std::size_t>(p.source)].spec.directivity;
    if (dir.pattern != Directivity::Pattern::kOmni) {
      const double cos_theta = (receiver - src).normalized().dot(dir.facing_world);
      if (dir.frequencyDependent()) {
        out.a_gain = -out.gain * (1.0 - cos_theta);
      } else {
        out.gain *= dir.gain(0, cos_theta);
      }
    }
    // exp(-alpha(f) r) as 1 - alpha(f) x with x fitted where alpha is largest (8 kHz):
    // exact there, and where alpha is small the loss is small.
    if (air_max_np_per_m > 0.0)
      out.air_gain = -out.gain * -std::expm1(-air_max_np_per_m * out.range) / air_max_np_per_m;
    const double min_delay = kSincTaps / 2 + 2;
    if (out.delay < min_delay) {
      throw Error(sources[static_cast<std::size_t>(p.source)].spec.label() +
                  " is too close to a microphone (delay " + std::to_string(out.delay) +
                  " samples; the propagator needs >= " + std::to_string(min_delay) + ")");
    }
    if (out.delay > kRing - kSincTaps - 2 * kControl) {
      throw Error(sources[static_cast<std::size_t>(p.source)].spec.label() +
                  ": a path is longer than the propagator's " +
                  std::to_string(static_cast<int>(kRing / kFs * c)) + " m history");
    }
    return out;
  }

  void motorCtrl(const Snapshot& g, bool end) {
    for (std::size_t j = 0; j < kJointCount; ++j) {
      MotorNoise& m = motors[j];
      (end ? m.s1 : m.s0) = std::abs(g.speed[j]);
      auto& gains = end ? m.g1 : m.g0;
      for (std::size_t k = 0; k < 4; ++k) {
        gains[k] =
            kMotorReferenceM / std::max((g.mics[k] - g.motors[j]).norm(), kMinMotorDistanceM);
      }
    }
  }

  void enterSegment(std::int64_t k) {
    if (k == segment) return;
    const bool next = k == segment + 1 && segment >= 0;
    segment = k;
    const Snapshot g0 = next ? Snapshot{} : geometryAt(static_cast<double>(k * kControl) / kFs);
    const Snapshot g1 = geometryAt(static_cast<double>((k + 1) * kControl) / kFs);
    const auto ears0 = next ? std::array<Eigen::Vector3d, 2>{} : earAxes(g0);
    const auto ears1 = earAxes(g1);
    for (Path& p : paths) {
      if (!next) p.tau = -1.0;  // no previous control point: a cold start
      p.c0 = next ? p.c1 : pathCtrl(p, g0, ears0);
      p.c1 = pathCtrl(p, g1, ears1);
      if (p.fir) {
        std::vector<float> h(kFirTaps);
        bank->coefficients(p.c0.theta, p.c0.range, h.data());
        std::reverse_copy(h.begin(), h.end(), p.coeffs.begin());
      }
    }
    if (next) {
      for (MotorNoise& m : motors) {
        m.s0 = m.s1;
        m.g0 = m.g1;
      }
    } else {
      motorCtrl(g0, false);
    }
    motorCtrl(g1, true);
    // Geometry older than the longest path's travel time is no longer needed.
    const double t0 = static_cast<double>(k * kControl) / kFs - static_cast<double>(kRing) / kFs;
    while (snaps.size() > 1 && snaps[1].t <= t0) snaps.pop_front();
  }

  ReverbGeometry reverbGeometry(std::size_t source, const Snapshot& g) const {
    ReverbGeometry r;
    r.source = g.sources[source];
    r.directivity = sources[source].spec.directivity;
    if (cfg.head == HeadModel::kSphere) {
      r.receivers = {g.head, g.head};
      r.ears = earAxes(g);
    } else {
      r.receivers = {g.mics[0], g.mics[1]};
    }
    return r;
  }

  /// The room's reflections of every source over [n0, n1) (within one of its blocks) into
  /// `outside`; each source's history ring already holds its samples up to n1.
  void addReflections(std::int64_t n0, std::int64_t n1) {
    constexpr int kB = RoomReverb::kBlock;
    const auto len = static_cast<std::size_t>(n1 - n0);
    const std::int64_t k = n0 / kB;
    const auto at = static_cast<std::size_t>(n0 - k * kB);
    std::optional<Snapshot> g;
    for (std::size_t s = 0; s < sources.size(); ++s) {
      if (n0 % kB == 0) {
        if (!g) g = geometryAt(static_cast<double>(n0) / kFs);
        const ReverbGeometry rg = reverbGeometry(s, *g);
        if (!reverbs[s])
          reverbs[s] = std::make_unique<RoomReverb>(
              cfg, cfg.head == HeadModel::kSphere ? &head : nullptr, 500 + 2 * s, rg);
        reverbs[s]->beginBlock(k, rg);
      }
      const float* x = &sources[s].ring[static_cast<std::size_t>(n0 & kRingMask)];
      reverbs[s]->push(x, len);
      for (int side = 0; side < 2; ++side) {
        const float* r = reverbs[s]->output(side) + at;
        auto& o = outside[static_cast<std::size_t>(side)];
        for (std::size_t i = 0; i < len; ++i) o[i] += r[i];
      }
    }
  }

  void processRange(std::int64_t n0, std::int64_t n1, AudioBlock& block, std::size_t offset) {
    const auto len = static_cast<std::size_t>(n1 - n0);
    const std::int64_t seg_start = segment * kControl;
    for (Source& s : sources) {
      for (std::int64_t n = n0; n < n1; ++n) {
        const auto at = static_cast<std::size_t>(n & kRingMask);
        float v = 0.0f;
        if (s.delay == 0) {
          v = static_cast<float>(s.sample(n));
        } else {
          // The signal is read s.delay samples ahead, so that the filters' centre, where x
          // itself is taken, is sample n: the filters delay nothing.
          if (!s.primed) {
            for (int m = 0; m < s.delay; ++m) s.push(static_cast<float>(s.sample(n + m)));
            s.primed = true;
          }
          const float* newest = s.push(static_cast<float>(s.sample(n + s.delay)));
          // A filter of delay D: its window ends s.delay - D samples back from the newest.
          const auto filtered = [&](const std::vector<float>& fir, int delay) {
            const int taps = 2 * delay + 1;
            return dsp::dot(fir.data(), newest - (s.delay - delay) - (taps - 1), taps);
          };
          if (!s.dir_fir.empty()) {
            const float a = filtered(s.dir_fir, kDirectivityDelay);
            s.ring_a[at] = a;
            s.ring_a[at + kRing] = a;
          }
          if (!s.air_fir.empty()) {
            const float a = filtered(s.air_fir, kAirDelay);
            s.ring_air[at] = a;
            s.ring_air[at + kRing] = a;
          }
          v = *(newest - s.delay);
        }
        s.ring[at] = v;
        s.ring[at + kRing] = v;
      }
    }
    for (auto& o : outside) o.assign(len, 0.0);
    for (Path& p : paths) {
      PathRun run{sources[static_cast<std::size_t>(p.source)].ring.data(),
                  &kernel,
                  p.c0.delay,
                  p.c1.delay,
                  p.c0.gain,
                  p.c1.gain,
                  p.fir ? p.coeffs.data() : nullptr,
                  p.hist.data(),
                  p.hist_pos,
                  nullptr,
                  p.c0.a_gain,
                  p.c1.a_gain,
                  nullptr,
                  p.c0.air_gain,
                  p.c1.air_gain};
      const Source& src = sources[static_cast<std::size_t>(p.source)];
      if (!src.ring_a.empty()) run.ring_a = src.ring_a.data();
      if (!src.ring_air.empty()) run.ring_air = src.ring_air.data();
      accumulatePath(run, n0 - seg_start, n0, len,
                     outside[static_cast<std::size_t>(p.side)].data());
      p.hist_pos = run.hist_pos;
    }
    if (cfg.room.enabled && cfg.room.max_order > 0) addReflections(n0, n1);
    const bool motors_on = cfg.motors.enabled;
    for (std::size_t i = 0; i < len; ++i) {
      const std::int64_t n = n0 + static_cast<std::int64_t>(i);
      const double w = static_cast<double>(n - seg_start) / kControl;
      std::array<double, 4> motor{};  // motor sound at each microphone (before the cover)
      if (motors_on) {
        for (MotorNoise& m : motors) {
          const double x = m.sample(cfg.motors, n, lerp(m.s0, m.s1, w));
          if (x == 0.0) continue;
          for (std::size_t k = 0; k < 4; ++k) motor[k] += lerp(m.g0[k], m.g1[k], w) * x;
        }
      }
      std::array<double, 4> ch{};
      for (int side = 0; side < 2; ++side) {
        const double out = outside[static_cast<std::size_t>(side)][i];
        // External: outside sound + motors through the cover. Internal: motors directly +
        // the outside sound reaching the twin external microphone, through the cover.
        ch[static_cast<std::size_t>(side)] =
            out + tl_motor[side](motor[static_cast<std::size_t>(side)]);
        ch[static_cast<std::size_t>(side + 2)] =
            tl_outside[side](out) + motor[static_cast<std::size_t>(side + 2)];
      }
      for (std::size_t k = 0; k < 4; ++k) {
        double v = ch[k];
        if (self_noise_rms > 0.0) v += self_noise_rms * self_noise[k].gaussian();
        if (v > 1.0 || v < -1.0) {
          v = std::clamp(v, -1.0, 1.0);
          block.clipped = true;
          ++clipped;
        }
        block.channels[k][offset + i] = static_cast<float>(v);
      }
    }
    // Bursts that are over no longer need checking.
    const auto tau8 = static_cast<std::int64_t>(8 * cfg.motors.burst_decay_s * kFs);
    for (MotorNoise& m : motors) {
      std::erase_if(m.bursts, [&](const MotorBurst& b) { return b.start + tau8 < n1; });
    }
  }

  AcousticConfig cfg;
  robot::SphereHead head;
  std::vector<SoundSource> specs;
  double air_max_np_per_m = 0.0;  // the air's largest band loss, nepers of pressure per metre
  std::unique_ptr<HeadFilterBank> bank;
  /// The nearest a source may be to the head centre: its direct path's read position (the
  /// delay less the head's bulk advance) must stay behind the sinc's half length, and the
  /// bank's tables start there.
  double min_head_range = 0.0;
  dsp::FractionalDelayKernel kernel;
  std::vector<Source> sources;
  std::vector<std::unique_ptr<RoomReverb>> reverbs;  // per source, from the first block
  std::vector<Path> paths;
  std::array<MotorNoise, kJointCount> motors;
  std::array<dsp::Biquad, 2> tl_outside;
  std::array<dsp::Biquad, 2> tl_motor;
  std::vector<dsp::Rng> self_noise;
  double self_noise_rms = 0.0;
  std::array<std::vector<double>, 2> outside;
  std::deque<Snapshot> snaps;
  std::int64_t segment = -1;
  std::int64_t next = 0;
  std::int64_t clipped = 0;
};

AcousticPropagator::AcousticPropagator(const World& world, AcousticConfig config,
                                       std::vector<SoundSource> sources)
    : impl_(std::make_unique<Impl>(world, std::move(config), std::move(sources))) {}
AcousticPropagator::~AcousticPropagator() = default;
AcousticPropagator::AcousticPropagator(AcousticPropagator&&) noexcept = default;
AcousticPropagator& AcousticPropagator::operator=(AcousticPropagator&&) noexcept = default;

void AcousticPropagator::capture(const World& world, std::span<const StopperHit> hits) {
  Impl& m = *impl_;
  Impl::Snapshot s;
  s.t = world.time();
  if (!m.snaps.empty() && s.t <= m.snaps.back().t) {
    if (s.t < m.snaps.back().t) throw Error("acoustics: capture() went back in time");
    m.snaps.pop_back();  // the same instant again: the newer state wins
  }
  for (const auto& src : m.sources)
    s.sources.push_back(world.bodyPose(src.spec.body).translation());
  for (std::size_t k = 0; k < 4; ++k) s.mics[k] = world.sitePose(kMicSites[k]).translation();
  s.head = world.bodyPose("head").translation();
  m.checkSources(s);
  for (int j = 0; j < kJointCount; ++j) {
    const auto joint = static_cast<robot::Joint>(j);
    s.speed[static_cast<std::size_t>(j)] = world.jointVelocity(joint);
    s.motors[static_cast<std::size_t>(j)] = world.jointAnchor(joint);
  }
  m.snaps.push_back(std::move(s));
  for (const StopperHit& hit : hits) {
    auto& motor = m.motors[static_cast<std::size_t>(robot::index(hit.joint))];
    const double amp = splToAmplitude(m.cfg.motors.burst_level_db_spl, m.cfg.full_scale_db_spl) *
                       std::min(hit.speed / motor.speed_limit, 2.0);
    motor.bursts.push_back({std::max<std::int64_t>(std::llround(hit.t * kFs), m.next), amp});
  }
}

robot::AudioBlock AcousticPropagator::render(std::size_t frames) {
  Impl& m = *impl_;
  AudioBlock block;
  block.first_sample = m.next;
  for (auto& c : block.channels) c.assign(frames, 0.0f);
  std::int64_t n = m.next;
  const std::int64_t end = m.next + static_cast<std::int64_t>(frames);
  while (n < end) {
    const std::int64_t k = n / kControl;
    // Ranges end at control points and at the room's blocks.
    const std::int64_t block_end = (n / RoomReverb::kBlock + 1) * RoomReverb::kBlock;
    const std::int64_t seg_end = std::min({end, (k + 1) * kControl, block_end});
    m.enterSegment(k);
    m.processRange(n, seg_end, block, static_cast<std::size_t>(n - m.next));
    n = seg_end;
  }
  m.next = end;
  return block;
}

void AcousticPropagator::setSourceActive(std::string_view name, bool active, double t) {
  for (auto& s : impl_->sources) {
    if (s.spec.name != name) continue;
    const std::int64_t at = std::max<std::int64_t>(std::llround(t * kFs), impl_->next);
    auto it = std::upper_bound(s.events.begin() + static_cast<std::ptrdiff_t>(s.next_event),
                               s.events.end(), at,
                               [](std::int64_t v, const SourceEvent& e) { return v < e.sample; });
    s.events.insert(it, {at, active});
    return;
  }
  throw Error("acoustics: no sound source named '" + std::string(name) + "'");
}

std::vector<std::pair<double, double>> AcousticPropagator::emissionSegments(std::string_view name,
                                                                            double from_s,
                                                                            double to_s) const {
  for (const auto& s : impl_->sources) {
    if (s.spec.name == name) return s.activeSegments(from_s, to_s);
  }
  throw Error("acoustics: no sound source named '" + std::string(name) + "'");
}

std::int64_t AcousticPropagator::nextSample() const {
  return impl_->next;
}
const AcousticConfig& AcousticPropagator::config() const {
  return impl_->cfg;
}
std::int64_t AcousticPropagator::clippedSamples() const {
  return impl_->clipped;
}

const std::vector<SoundSource>& AcousticPropagator::sources() const {
  return impl_->specs;
}

}  // namespace avsa::sim
