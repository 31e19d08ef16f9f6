#include "avsa/audio/audition.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>
#include <numeric>
#include <queue>

#include "avsa/robot/error.hpp"
#include "broadband.hpp"
#include "direction_model.hpp"
#include "noise_cancellation.hpp"
#include "spectra.hpp"

namespace avsa::audio {
namespace {

using robot::AudioBlock;
constexpr double kFs = AudioBlock::kSampleRate;

}  // namespace

void AuditionParameters::validate() const {
  const auto fail = [](const std::string& f, const std::string& e) {
    throw Error("audition parameters: " + f + ": expected " + e);
  };
  if (fft_size < 64 || (fft_size & (fft_size - 1)) != 0) fail("fft_size", "a power of two >= 64");
  if (hop < 1 || hop > fft_size) fail("hop", "1..fft_size samples");
  if (!(speed_of_sound > 0.0)) fail("speed_of_sound", "> 0 m/s");
  if (!(mic_spacing > 0.0 && mic_spacing < 2.0)) fail("mic_spacing", "0 < b < 2 m");
  if (!(head_radius > 0.0)) fail("head_radius", "> 0 m");
  if (!(min_f0_hz > 0.0 && max_f0_hz > min_f0_hz)) fail("min_f0_hz/max_f0_hz", "0 < min < max");
  if (!(harmonic_tolerance > 0.0 && harmonic_tolerance < 0.2)) fail("harmonic_tolerance", "0..0.2");
  if (!(track_gap_s > 0.0 && track_hold_s >= track_gap_s && track_hold_s <= 10.0))
    fail("track_gap_s/track_hold_s", "0 < gap <= hold <= 10 s");
  if (broadband) {
    if (!(broadband_min_hz >= 50.0 && broadband_max_hz > broadband_min_hz + 500.0 &&
          broadband_max_hz <= max_harmonic_hz))
      fail("broadband_min_hz/broadband_max_hz",
           "50 Hz <= min, min + 500 Hz < max <= max_harmonic_hz");
    if (!(broadband_active_db >= 3.0 && broadband_active_db <= 60.0))
      fail("broadband_active_db", "3..60 dB");
    if (!(broadband_learn_s >= 0.0 && broadband_learn_s <= 10.0))
      fail("broadband_learn_s", "0..10 s");
    if (!(broadband_gap_s > 0.0 && broadband_gap_s <= 1.0))
      fail("broadband_gap_s", "0 < gap <= 1 s");
  }
}

namespace {

/// The median of v (the upper one of an even count).
double medianOf(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

/// The mean of the (t, value) samples with t_end - span <= t <= t_end; nothing if none.
std::optional<double> meanOfLast(const std::vector<std::pair<double, double>>& samples,
                                 double t_end, double span) {
  double sum = 0.0;
  int count = 0;
  for (auto it = samples.rbegin(); it != samples.rend(); ++it) {
    if (it->first > t_end + 1e-9) continue;
    if (it->first < t_end - span) break;
    sum += it->second;
    ++count;
  }
  if (count == 0) return std::nullopt;
  return sum / count;
}

}  // namespace

struct Audition::Impl {
  explicit Impl(AuditionParameters p)
      : params((p.validate(), p)),
        window(hannWindow(p.fft_size)),
        stft(window),
        directions(params),
        canceller(params, window) {
    const int n = params.fft_size;
    bins = stft.bins();
    if (params.broadband) {
      BroadbandDetector::Config bc;
      bc.fft_size = n;
      bc.sample_rate = kFs;
      bc.hop_s = params.hop / kFs;
      bc.min_hz = params.broadband_min_hz;
      bc.max_hz = params.broadband_max_hz;
      bc.active_db = params.broadband_active_db;
      bc.learn_s = params.broadband_learn_s;
      broadband.emplace(bc, [this](double f, double h) { return directions.itd(f, h); });
    }
  }

  AnalysisFrame analyse(std::size_t start, double t_centre, bool motors) {
    // Per-frame buffers are the object's: allocating them every 7.5 ms cost more than using
    // them.
    auto& s = spectra;
    for (std::size_t c = 0; c < 4; ++c) stft.spectrum(buffer[c].data() + start, s[c]);
    AnalysisFrame frame;
    frame.t = t_centre;
    frame.motors_active = motors;
    const int nb = bins;
    // Sect. 7.1: the burst heuristic and the adaptive filter (noise_cancellation.cpp).
    std::vector<bool>& ignore = frame.ignored;
    frame.burst_subbands = canceller.process(s, motors, ignore, p_int, p_ext);
    // Peaks of the external pair above the spectral floor (spectral subtraction).
    std::vector<double>& p = p_ext;  // now after cancellation
    for (int k = 0; k < nb; ++k)
      p[static_cast<std::size_t>(k)] = std::norm(s[0][static_cast<std::size_t>(k)]) +
                                       std::norm(s[1][static_cast<std::size_t>(k)]);
    frame.peaks =
        extractPeaks(s[0], s[1], p, ignore, params, params.spectrum ? &frame.power_db : nullptr);
    std::vector<Shared> shared;
    frame.pitches = pitches(frame.peaks, shared, motors);
    // The pitches found directly have theirs; those an octave up (hidden) get theirs here.
    for (auto& fp : frame.pitches) {
      if (!fp.direction) fp.direction = directions.of(fp.harmonics);
    }
    // Harmonics shared by an octave (or twelfth) pair belong to both sounds: the lower one's
    // direction comes from its own harmonics only, and the upper one's from the shared peaks
    // with the lower one's part explained away (directionBeside).
    shared_lower.assign(frame.pitches.size(), false);
    for (auto& sh : shared) {
      FramePitch& lower = frame.pitches[sh.lower];
      shared_lower[sh.lower] = true;
      // The lower sound's own level at each shared harmonic from its last frames alone, when
      // its track has them: a better prior than its neighbours' geometric mean.
      const TrackState* t = trackFor(lower.f0_hz);
      // The measured relation holds only while the lower sound's own harmonics still show it
      // (the head has not turned since): else the head model's.
      const auto own_residual = t != nullptr ? medianResidual(lower, *t, sh.m, 2) : std::nullopt;
      const bool fresh = own_residual && *own_residual < kSameResidual;
      if (t != nullptr && fresh) {
        std::size_t j = 0;
        for (std::size_t i = 0; i < lower.harmonics.size() && j < sh.expected.size(); ++i) {
          const int n = lower.harmonic_numbers[i];
          if (n % sh.m != 0 || !sh.used[i]) continue;
          const double clean = n < 64 ? t->clean_level[static_cast<std::size_t>(n)] : 0.0;
          if (clean > 0.0) sh.expected[j] = clean;
          if (n < 64) sh.ratio[j] = t->clean_ratio[static_cast<std::size_t>(n)];
          ++j;
        }
      }
      std::vector<Peak> own;
      for (std::size_t i = 0; i < lower.harmonics.size(); ++i) {
        if (lower.harmonic_numbers[i] % sh.m != 0) own.push_back(lower.harmonics[i]);
      }
      if (!own.empty()) lower.direction = sh.own_known ? sh.own_direction : directions.of(own);
      // Without a fresh measured relation (the head turns) the head model alone does not
      // separate the two under motor noise: the upper sound keeps the plain estimate.
      if (lower.direction && fresh) {
        FramePitch& upper = frame.pitches[sh.upper];
        if (const auto d = directions.beside(upper.harmonics, sh.expected, sh.ratio,
                                             lower.direction->h_alpha_deg))
          upper.direction = d;
      }
    }
    if (broadband) {
      // Sounds without pitch, on the bins no pitch holds (its harmonics' main lobes, +-3 bins)
      // and the burst heuristic left.
      // A harmonic's bins stay left out for kHarmonicHoldS after it was last seen: a room's
      // reverberation holds a sound's harmonics after its offset.
      std::vector<bool>& exclude = broadband_exclude;
      exclude.assign(ignore.begin(), ignore.end());
      harmonic_until.resize(static_cast<std::size_t>(nb), -1.0);
      for (const auto& fp : frame.pitches) {
        for (const auto& pk : fp.harmonics) {
          for (int k = std::max(0, pk.bin - 3); k <= std::min(nb - 1, pk.bin + 3); ++k)
            harmonic_until[static_cast<std::size_t>(k)] = t_centre + kHarmonicHoldS;
        }
      }
      for (int k = 0; k < nb; ++k) {
        if (harmonic_until[static_cast<std::size_t>(k)] >= t_centre)
          exclude[static_cast<std::size_t>(k)] = true;
      }
      const auto r = broadband->analyse(s[0], s[1], p, p_int, exclude);
      frame.broadband_active = r.active;
      frame.broadband_rising = r.rising;
      frame.broadband_h_deg = r.h_deg;
    }
    return frame;
  }

  // --- pitch ------------------------------------------------------------------------------
  struct Candidate {
    double f0 = 0.0;
    double score = 0.0;
    std::vector<int> peaks;
    std::vector<int> numbers;
  };

  /// The candidate pitch f0 into c (whose vectors keep their capacity: no allocation per
  /// candidate).
  void evaluate(double f0, const std::vector<Peak>& peaks, bool sorted,
                const std::vector<bool>& used, Candidate& c) const {
    c.f0 = f0;
    c.score = 0.0;
    c.peaks.clear();
    c.numbers.clear();
    int highest = 0;
    double matched = 0.0;
    for (int n = 1; n * f0 <= params.max_harmonic_hz; ++n) {
      const double target = n * f0;
      const double tol = std::min(params.harmonic_tolerance * target, 0.25 * f0);
      int best = -1;
      double best_d = tol;
      // Peaks usually come in ascending frequency (one per local maximum, at least two bins
      // apart): then only those within the tolerance are looked at, else all of them.
      const auto first = sorted
                             ? std::lower_bound(peaks.begin(), peaks.end(), target - tol,
                                                [](const Peak& p, double f) { return p.f_hz < f; })
                             : peaks.begin();
      for (auto it = first; it != peaks.end() && (!sorted || it->f_hz <= target + tol); ++it) {
        const auto i = static_cast<std::size_t>(it - peaks.begin());
        if (used[i]) continue;
        const double d = std::abs(it->f_hz - target);
        if (d <= best_d) {
          best_d = d;
          best = static_cast<int>(i);
        }
      }
      if (best >= 0) {
        c.peaks.push_back(best);
        c.numbers.push_back(n);
        matched += std::sqrt(peaks[static_cast<std::size_t>(best)].amplitude);
        highest = n;
      }
    }
    if (highest == 0) return;
    // Subharmonics explain the same peaks but leave every other harmonic missing.
    const double missing = 1.0 - static_cast<double>(c.numbers.size()) / highest;
    c.score = matched * (1.0 - missing);
  }

  /// An upper pitch hidden on the harmonics n = m k of pitch `lower`, with the lower sound's
  /// expected amplitude at each of them (from its neighbours n - 1 and n + 1).
  struct Shared {
    std::size_t lower = 0;
    std::size_t upper = 0;
    int m = 2;
    std::vector<double> expected;
    std::vector<bool> used;  ///< per harmonic of the lower pitch: shared (in expected's order)
    std::vector<std::complex<double>> ratio;  ///< the lower sound's R / L at each (0: unknown)
    bool own_known = false;                   ///< own_direction was computed (may be none)
    std::optional<Direction> own_direction;   ///< the lower's from its own harmonics
  };

  /// `motors`: the head moves, so every harmonic's interaural relation changes with it and
  /// a changed relation no longer shows a second sound (only excess energy does).
  std::vector<FramePitch> pitches(const std::vector<Peak>& peaks, std::vector<Shared>& shared,
                                  bool motors) const {
    std::vector<FramePitch> out;
    std::vector<bool> used(peaks.size(), false);
    const bool sorted = std::is_sorted(
        peaks.begin(), peaks.end(), [](const Peak& a, const Peak& b) { return a.f_hz < b.f_hz; });
    // Strongest first; the same order every round.
    std::vector<std::size_t> order(peaks.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return peaks[a].amplitude > peaks[b].amplitude;
    });
    Candidate best;
    Candidate c;
    for (int round = 0; round < 4; ++round) {
      best.f0 = 0.0;
      best.score = 0.0;
      best.peaks.clear();
      best.numbers.clear();
      int tried = 0;
      for (std::size_t i : order) {
        if (used[i]) continue;
        if (++tried > 12) break;
        for (int h = 1; h <= 4; ++h) {  // the peak may be harmonic h of a missing fundamental
          const double f0 = peaks[i].f_hz / h;
          if (f0 < params.min_f0_hz || f0 > params.max_f0_hz) continue;
          evaluate(f0, peaks, sorted, used, c);
          if (static_cast<int>(c.numbers.size()) >= params.min_harmonics && c.score > best.score)
            best = c;
        }
      }
      if (best.numbers.empty()) break;
      for (int i : best.peaks) used[static_cast<std::size_t>(i)] = true;
      FramePitch next = makePitch(best, peaks);
      next.direction = directions.of(next.harmonics);  // once: the gates below use it too
      if (multipleOfAnother(next, out)) continue;      // its peaks are the other's harmonics
      out.push_back(std::move(next));
    }
    // A second sound an octave (or a twelfth) above shares every one of its harmonics with the
    // lower one; it shows as excess energy on the lower pitch's harmonics n = m k.
    std::vector<FramePitch> hidden;
    for (std::size_t li = 0; li < out.size(); ++li) {
      const FramePitch& fp = out[li];
      for (int m : {2, 3}) {
        double observed = 0.0;
        double expected = 0.0;
        std::vector<double> expected_each;
        std::vector<bool> used_each(fp.harmonic_numbers.size(), false);
        std::vector<Peak> hs;
        std::vector<int> ns;
        double f_sum = 0.0;
        double w_sum = 0.0;
        for (std::size_t i = 0; i < fp.harmonic_numbers.size(); ++i) {
          const int n = fp.harmonic_numbers[i];
          if (n % m != 0) continue;
          double below = -1.0;
          double above = -1.0;
          for (std::size_t j = 0; j < fp.harmonic_numbers.size(); ++j) {
            if (fp.harmonic_numbers[j] == n - 1) below = fp.harmonics[j].amplitude;
            if (fp.harmonic_numbers[j] == n + 1) above = fp.harmonics[j].amplitude;
          }
          if (below <= 0.0 || above <= 0.0) continue;
          observed += fp.harmonics[i].amplitude;
          expected += std::sqrt(below * above);
          // In the raw spectrum's units (directionBeside works on the bins): the peak's own
          // ratio of bin magnitude to sinusoid amplitude.
          const Peak& pk = fp.harmonics[i];
          expected_each.push_back(
              std::sqrt(below * above) *
              (pk.amplitude > 0.0 ? std::abs(pk.bin_left) / pk.amplitude : 0.0));
          used_each[i] = true;
          hs.push_back(fp.harmonics[i]);
          ns.push_back(n / m);
          f_sum += fp.harmonics[i].amplitude * fp.harmonics[i].f_hz / (n / m);
          w_sum += fp.harmonics[i].amplitude;
        }
        // A sound already followed at m f0 needs less excess to go on than a new one to start
        // (it is credited the shared harmonics as long as they carry more than the lower
        // sound's share).
        const double upper = m * fp.f0_hz;
        const bool followed = std::any_of(open.begin(), open.end(), [&](const TrackState& t) {
          return t.announced &&
                 std::abs(t.f0s.back().second - upper) <= params.harmonic_tolerance * upper;
        });
        // Excess energy alone is no second sound where the shared harmonics come from where
        // the lower sound's own ones do: a real instrument's harmonics are uneven (body
        // resonances, a bowed violin's even harmonics well above their neighbours), and its
        // shared ones still point at it.
        const bool excess = observed > (followed ? 1.15 : 1.5) * expected;
        // (Both directions are kept: the upper sound's plain one and the lower's from its own
        // harmonics are what analyse() would compute again.)
        SubsetDirections dirs;
        if (excess && hs.size() >= 2) dirs = subsetDirections(fp, m, hs);
        const bool apart = excess && hs.size() >= 2 && !dirs.same();
        if (hs.size() >= 2 && w_sum > 0.0 && (apart || (!motors && transferChanged(fp, m)))) {
          FramePitch h;
          h.f0_hz = f_sum / w_sum;
          h.harmonics = hs;
          h.harmonic_numbers = ns;
          h.fundamental_present = ns.front() == 1;
          h.direction = dirs.shared;
          shared.push_back({li, out.size() + hidden.size(), m, expected_each, used_each,
                            std::vector<std::complex<double>>(expected_each.size(), 0.0),
                            dirs.computed, dirs.own});
          hidden.push_back(h);
          break;
        }
      }
    }
    out.insert(out.end(), hidden.begin(), hidden.end());
    return out;
  }

  /// Whether p, found after `found`, is at an integer multiple k >= 2 of one of them (within
  /// the harmonic tolerance) and from its direction: then p's peaks are harmonics k n of that
  /// sound that its own grid missed (a voice's pitch glides within the 21 ms window and
  /// smears its upper harmonics off the grid), not a second sound.
  bool multipleOfAnother(const FramePitch& p, const std::vector<FramePitch>& found) const {
    for (const FramePitch& lower : found) {
      const double ratio = p.f0_hz / lower.f0_hz;
      const double k = std::round(ratio);
      if (k < 2.0 || std::abs(ratio - k) > params.harmonic_tolerance * k) continue;
      const auto& a = p.direction;
      const auto& b = lower.direction;
      if (a && b && std::abs(a->h_alpha_deg - b->h_alpha_deg) <= kSameDirectionDeg) return true;
    }
    return false;
  }

  /// The directions of the harmonics n = m k of fp (`shared`) and of its others: one sound's
  /// when they agree within kSameDirectionDeg (same(); not when either gives none).
  struct SubsetDirections {
    bool computed = false;
    std::optional<Direction> own;     ///< from the harmonics n != m k
    std::optional<Direction> shared;  ///< from the harmonics n = m k
    [[nodiscard]] bool same() const {
      return own && shared && std::abs(own->h_alpha_deg - shared->h_alpha_deg) <= kSameDirectionDeg;
    }
  };
  SubsetDirections subsetDirections(const FramePitch& fp, int m,
                                    const std::vector<Peak>& shared) const {
    std::vector<Peak> own;
    for (std::size_t i = 0; i < fp.harmonics.size(); ++i) {
      if (fp.harmonic_numbers[i] % m != 0) own.push_back(fp.harmonics[i]);
    }
    return {true, own.empty() ? std::nullopt : directions.of(own), directions.of(shared)};
  }
  /// Two sources an octave apart this close in direction are told apart by onsets and levels
  /// no more (a single source's harmonic subsets agree within about 1 degree free field).
  static constexpr double kSameDirectionDeg = 5.0;

  static FramePitch makePitch(const Candidate& c, const std::vector<Peak>& peaks) {
    FramePitch fp;
    double num = 0.0;
    double den = 0.0;
    for (std::size_t i = 0; i < c.peaks.size(); ++i) {
      const Peak& p = peaks[static_cast<std::size_t>(c.peaks[i])];
      fp.harmonics.push_back(p);
      fp.harmonic_numbers.push_back(c.numbers[i]);
      // Least squares f0 = sum n f_n w / sum n^2 w, weighted by amplitude.
      num += c.numbers[i] * p.f_hz * p.amplitude;
      den += c.numbers[i] * c.numbers[i] * p.amplitude;
    }
    fp.f0_hz = den > 0.0 ? num / den : c.f0;
    fp.fundamental_present = !c.numbers.empty() && c.numbers.front() == 1;
    return fp;
  }

  // --- tracking ---------------------------------------------------------------------------
  struct TrackState {
    PitchTrack track;
    std::vector<std::pair<double, double>> power;  // (t, sum of harmonic amplitudes^2)
    std::vector<std::pair<double, double>> f0s;
    double f0_sum = 0.0;  // of f0s, in their order
    /// The powers split at their median (an exact running order statistic, so that summarising
    /// a long sound does not sort its whole history every time): `below` holds the smallest
    /// size / 2 of them, `above` the rest, whose least is the median.
    std::priority_queue<double> below;
    std::priority_queue<double, std::vector<double>, std::greater<>> above;
    void addPower(double t, double p) {
      power.emplace_back(t, p);
      if (above.empty() || p >= above.top()) {
        above.push(p);
      } else {
        below.push(p);
      }
      const std::size_t want = power.size() / 2;
      while (below.size() > want) {
        above.push(below.top());
        below.pop();
      }
      while (below.size() < want) {
        below.push(above.top());
        above.pop();
      }
    }
    std::vector<int> number_counts = std::vector<int>(64, 0);
    int frames = 0;
    double last_t = 0.0;
    double dir_num = 0.0;
    double dir_den = 0.0;
    double world_num = 0.0;
    double world_den = 0.0;
    bool announced = false;
    /// Left-channel amplitude of each harmonic number in the last frame where no sound an
    /// octave or a twelfth above shared it (0: none yet): what this sound alone puts there.
    std::vector<double> clean_level = std::vector<double>(64, 0.0);
    /// ... and its right / left ratio there (0: none yet): the head's transfer for this
    /// sound's direction as measured, model errors included.
    std::vector<std::complex<double>> clean_ratio = std::vector<std::complex<double>>(64, 0.0);
    std::vector<double> clean_f = std::vector<double>(64, 0.0);  ///< ... measured at (Hz)
  };

  /// The open track that continues pitch f0, if any.
  const TrackState* trackFor(double f0) const {
    for (const auto& o : open) {
      if (std::abs(o.f0s.back().second - f0) <= params.harmonic_tolerance * f0) return &o;
    }
    return nullptr;
  }

  /// How far a peak's right / left relation is from the one its sound had alone (t's
  /// clean_ratio at harmonic n): |R - c L| / (|c| |L|), about 0 for the same sound from the
  /// same place, large when a second sound from elsewhere shares the peak. The reference is
  /// carried from the frequency it was measured at to the peak's by the head's interaural delay
  /// for the sound's direction (the phase of R / L grows as 2 pi f ITD): a vibrato moves a
  /// high harmonic far enough (3.5 % at 4 kHz: 0.2 rad at 25 degrees) to look like a change.
  double transferResidual(const Peak& pk, const TrackState& t, int n) const {
    const auto k = static_cast<std::size_t>(n);
    std::complex<double> c = t.clean_ratio[k];
    if (t.clean_f[k] > 0.0) {
      const double h = t.dir_den > 0.0 ? t.dir_num / t.dir_den : 0.0;
      c *= std::polar(1.0, 2.0 * M_PI * (pk.f_hz - t.clean_f[k]) * directions.itd(pk.f_hz, h));
    }
    return std::abs(pk.bin_right - c * pk.bin_left) / (std::abs(c) * std::abs(pk.bin_left) + 1e-30);
  }

  /// A second sound on the harmonics n = m k of fp: there the ears' relation changed from what
  /// fp's sound alone gave (its track's clean_ratio), on two or more of them, while on its own
  /// harmonics it did not (so the head did not move). This finds a sound an octave up as soon
  /// as it starts, even when it adds little energy (the excess test needs 1.5 times).
  bool transferChanged(const FramePitch& fp, int m) const {
    const TrackState* t = trackFor(fp.f0_hz);
    if (t == nullptr) return false;
    // Two or more changed, carrying at least half the shared harmonics' amplitude: a weak
    // harmonic near the detection threshold (12 dB) has a residual of 0.3 from noise alone,
    // and a real instrument has many of them.
    int changed = 0;
    double changed_amplitude = 0.0;
    double checked_amplitude = 0.0;
    for (std::size_t i = 0; i < fp.harmonics.size(); ++i) {
      const int n = fp.harmonic_numbers[i];
      if (n >= 64 || n % m != 0 || std::abs(t->clean_ratio[static_cast<std::size_t>(n)]) <= 0.0)
        continue;
      checked_amplitude += fp.harmonics[i].amplitude;
      if (transferResidual(fp.harmonics[i], *t, n) > kChangedResidual) {
        ++changed;
        changed_amplitude += fp.harmonics[i].amplitude;
      }
    }
    if (changed < 2 || changed_amplitude < 0.5 * checked_amplitude) return false;
    const auto own = medianResidual(fp, *t, m, 2);
    return own && *own < kSameResidual;
  }

  /// The median of transferResidual over fp's harmonics that have a reference in t, leaving
  /// out the multiples of `skip_multiples_of` (0: none); nothing with fewer than `at_least`.
  std::optional<double> medianResidual(const FramePitch& fp, const TrackState& t,
                                       int skip_multiples_of, std::size_t at_least) const {
    std::vector<double> res;
    for (std::size_t i = 0; i < fp.harmonics.size(); ++i) {
      const int n = fp.harmonic_numbers[i];
      if (n >= 64 || (skip_multiples_of > 0 && n % skip_multiples_of == 0)) continue;
      if (std::abs(t.clean_ratio[static_cast<std::size_t>(n)]) > 0.0)
        res.push_back(transferResidual(fp.harmonics[i], t, n));
    }
    if (res.size() < at_least) return std::nullopt;
    return medianOf(std::move(res));
  }
  static constexpr double kSameResidual = 0.1;
  static constexpr double kChangedResidual = 0.25;

  void track(const AnalysisFrame& frame) {
    std::vector<bool> taken(open.size(), false);
    for (const auto& fp : frame.pitches) {
      int best = -1;
      double best_d = params.harmonic_tolerance;
      for (std::size_t i = 0; i < open.size(); ++i) {
        if (taken[i]) continue;
        const double d = std::abs(fp.f0_hz - open[i].f0s.back().second) / fp.f0_hz;
        if (d < best_d) {
          best_d = d;
          best = static_cast<int>(i);
        }
      }
      if (best < 0) {
        TrackState s;
        s.track.id = next_id++;
        open.push_back(s);
        taken.push_back(false);
        best = static_cast<int>(open.size()) - 1;
      }
      taken[static_cast<std::size_t>(best)] = true;
      TrackState& s = open[static_cast<std::size_t>(best)];
      double pw = 0.0;
      for (const auto& h : fp.harmonics) pw += h.amplitude * h.amplitude;
      s.addPower(frame.t, pw);
      s.f0s.emplace_back(frame.t, fp.f0_hz);
      s.f0_sum += fp.f0_hz;
      for (int n : fp.harmonic_numbers) {
        if (n < 64) ++s.number_counts[static_cast<std::size_t>(n)];
      }
      const auto pi = static_cast<std::size_t>(&fp - frame.pitches.data());
      if (pi >= shared_lower.size() || !shared_lower[pi]) {
        // What this sound alone gives at each harmonic. A value is renewed only where it still
        // agrees with the last one, or everywhere when the sound's own relation moved as a
        // whole (the head or the source moved): a second sound creeping in below the
        // detection's thresholds must not become the reference.
        // While the motors run every relation drifts with the head (higher harmonics faster),
        // and all are renewed: a reference held back from a drifting harmonic would make a
        // sound an octave up out of the head's own turn (a 262 Hz violin gave 524 and 787 Hz
        // "sounds" during a 30-degree turn).
        const auto whole = medianResidual(fp, s, 0, 1);
        const bool moved = frame.motors_active || !whole || *whole >= kSameResidual;
        for (std::size_t h = 0; h < fp.harmonics.size(); ++h) {
          const int n = fp.harmonic_numbers[h];
          if (n >= 64) continue;
          const auto& pk = fp.harmonics[h];
          auto& c = s.clean_ratio[static_cast<std::size_t>(n)];
          if (std::abs(pk.bin_left) <= 0.0) continue;
          if (!moved && std::abs(c) > 0.0 && transferResidual(pk, s, n) >= kSameResidual) continue;
          s.clean_level[static_cast<std::size_t>(n)] = std::abs(pk.bin_left);
          s.clean_f[static_cast<std::size_t>(n)] = pk.f_hz;
          c = pk.bin_right / pk.bin_left;
        }
      }
      ++s.frames;
      s.last_t = frame.t;
      if (fp.direction) {
        s.dir_num += fp.direction->confidence * fp.direction->h_alpha_deg;
        s.dir_den += fp.direction->confidence;
        s.track.direction_track.emplace_back(frame.t, fp.direction->h_alpha_deg);
        if (frame.head_yaw_deg) {
          // H_alpha is positive to the right, the yaw positive to the left.
          const double world = fp.direction->h_alpha_deg - *frame.head_yaw_deg;
          s.world_num += fp.direction->confidence * world;
          s.world_den += fp.direction->confidence;
          s.track.world_direction_track.emplace_back(frame.t, world);
        }
      }
      // The summary scans the whole track: while announced, refresh it every 16 frames.
      if (!s.announced || s.frames % 16 == 0) summarise(s);
      if (!s.announced && s.track.offset_s - s.track.onset_s >= params.min_track_s) {
        s.announced = true;
        // The median of the samples so far: an onset's first frames can be dominated by
        // another sound on shared harmonics (an octave) or by motor noise.
        const auto median = [](const std::vector<std::pair<double, double>>& samples,
                               std::optional<double> fallback) -> std::optional<double> {
          if (samples.empty()) return fallback;
          std::vector<double> v;
          for (const auto& [t, h] : samples) v.push_back(h);
          return medianOf(std::move(v));
        };
        events.push_back({AudioEvent::Type::kOnset, s.track.onset_s, s.track.id, s.track.f0_hz,
                          *median(s.track.direction_track, s.track.h_alpha_deg),
                          median(s.track.world_direction_track, s.track.azimuth_world_deg)});
      }
      publish(s);
    }
    for (std::size_t i = 0; i < open.size();) {
      // A pitch masked by motor noise, or hidden under the harmonics of a sound an octave or
      // a twelfth below it, is still sounding: its track holds for track_hold_s.
      const double f = open[i].f0s.back().second;
      const bool masked =
          frame.motors_active ||
          std::any_of(frame.pitches.begin(), frame.pitches.end(), [&](const FramePitch& p) {
            return std::abs(2.0 * p.f0_hz - f) <= params.harmonic_tolerance * f ||
                   std::abs(3.0 * p.f0_hz - f) <= params.harmonic_tolerance * f;
          });
      if (frame.t - open[i].last_t > (masked ? params.track_hold_s : params.track_gap_s)) {
        close(open[i]);
        open.erase(open.begin() + static_cast<std::ptrdiff_t>(i));
      } else {
        ++i;
      }
    }
  }

  /// Onset and offset at half power (-6 dB of the track's median power): the frame centres
  /// where the sound fills half the window's weight.
  void summarise(TrackState& s) const {
    const double half = 0.25 * s.above.top();  // a quarter of the median power
    s.track.onset_s = s.power.front().first;
    for (const auto& [t, p] : s.power) {
      if (p >= half) {
        s.track.onset_s = t;
        break;
      }
    }
    s.track.offset_s = s.power.back().first;
    for (auto it = s.power.rbegin(); it != s.power.rend(); ++it) {
      if (it->second >= half) {
        s.track.offset_s = it->first;
        break;
      }
    }
    s.track.f0_hz = s.f0_sum / static_cast<double>(s.f0s.size());
    s.track.harmonic_numbers.clear();
    for (int n = 1; n < 64; ++n) {
      if (3 * s.number_counts[static_cast<std::size_t>(n)] >= s.frames)
        s.track.harmonic_numbers.push_back(n);
    }
    if (s.world_den > 0.0) s.track.azimuth_world_deg = s.world_num / s.world_den;
    if (s.dir_den > 0.0) {
      s.track.h_alpha_deg = s.dir_num / s.dir_den;
      s.track.confidence = s.dir_den / static_cast<double>(s.frames);
    }
  }

  /// Makes s.track visible in tracks(): a copy when it is announced and when it ends; while it
  /// is open, tracks() copies it when asked (copying its growing direction track every frame
  /// made the pipeline quadratic in a sound's length).
  void publish(const TrackState& s) {
    for (auto& t : all) {
      if (t.id == s.track.id) {
        if (s.track.ended) {
          t = s.track;
        } else {
          stale = true;
        }
        return;
      }
    }
    if (s.announced) all.push_back(s.track);
  }

  const std::vector<PitchTrack>& published() const {
    if (stale) {
      for (auto& t : all) {
        if (t.ended) continue;
        for (const auto& s : open) {
          if (s.track.id == t.id) t = s.track;
        }
      }
      stale = false;
    }
    return all;
  }

  void close(TrackState& s) {
    summarise(s);
    s.track.ended = true;
    if (s.announced && s.dir_den > 0.0) {
      ended.emplace_back(s.track.offset_s, s.dir_num / s.dir_den);
      while (ended.size() > 1 && ended.front().first < s.track.offset_s - 2.0) ended.pop_front();
    }
    if (s.announced) {
      publish(s);
      // The offset carries where the sound was when it ended (the head may have turned since
      // the onset): the mean of the direction samples of its last 0.1 s.
      const double h =
          meanOfLast(s.track.direction_track, s.track.offset_s, 0.1).value_or(s.track.h_alpha_deg);
      const auto last_world = meanOfLast(s.track.world_direction_track, s.track.offset_s, 0.1);
      const std::optional<double> world = last_world ? last_world : s.track.azimuth_world_deg;
      events.push_back(
          {AudioEvent::Type::kOffset, s.track.offset_s, s.track.id, s.track.f0_hz, h, world});
    }
  }

  std::vector<AnalysisFrame> feed(const AudioBlock& block, bool motors,
                                  std::optional<double> head_yaw_deg) {
    if (block.first_sample != buffer_start + static_cast<std::int64_t>(buffer[0].size())) {
      if (buffer_start == 0 && buffer[0].empty()) {
        buffer_start = block.first_sample;
        next_frame = block.first_sample;
      } else {
        throw Error("audition: audio block starts at sample " + std::to_string(block.first_sample) +
                    "; expected " +
                    std::to_string(buffer_start + static_cast<std::int64_t>(buffer[0].size())) +
                    " (blocks must be contiguous)");
      }
    }
    for (std::size_t c = 0; c < 4; ++c) {
      const std::size_t at = buffer[c].size();
      buffer[c].insert(buffer[c].end(), block.channels[c].begin(), block.channels[c].end());
      // Samples outside the contract (NaN, Inf, beyond +-1: a glitching device) would poison
      // the adaptive filter's weights and every spectrum after them: NaN and Inf become 0,
      // the rest is limited to +-1, and they are counted.
      for (std::size_t i = at; i < buffer[c].size(); ++i) {
        float& x = buffer[c][i];
        if (std::isfinite(x) && std::abs(x) <= 1.0f) continue;
        x = std::isfinite(x) ? std::clamp(x, -1.0f, 1.0f) : 0.0f;
        ++invalid_samples;
      }
    }
    std::vector<AnalysisFrame> frames;
    const auto n = static_cast<std::int64_t>(params.fft_size);
    while (next_frame + n <= buffer_start + static_cast<std::int64_t>(buffer[0].size())) {
      const auto start = static_cast<std::size_t>(next_frame - buffer_start);
      const double t = (static_cast<double>(next_frame) + 0.5 * params.fft_size) / kFs;
      frames.push_back(analyse(start, t, motors));
      frames.back().head_yaw_deg = head_yaw_deg;
      track(frames.back());
      if (broadband) trackBroadband(frames.back());
      next_frame += params.hop;
    }
    // Drop samples no future frame needs.
    const auto drop =
        static_cast<std::size_t>(std::max<std::int64_t>(0, next_frame - buffer_start));
    if (drop > 0) {
      for (auto& b : buffer)
        b.erase(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(std::min(drop, b.size())));
      buffer_start += static_cast<std::int64_t>(drop);
    }
    return frames;
  }

  void finish() {
    for (auto& s : open) close(s);
    open.clear();
    if (bb.open) closeBroadband();
  }

  // --- sounds without pitch ---------------------------------------------------------------
  /// A broadband sound being heard: its frames' directions until it is announced (an onset
  /// event 0.1 s after it began, or when it ends if sooner: a clap), then its offset.
  struct BroadbandState {
    bool open = false;
    bool announced = false;
    bool attributed = false;  ///< part of a harmonic sound from its direction: no events
    double onset = 0.0;
    double last = 0.0;
    std::vector<double> h;
    std::vector<double> world;
    PitchTrack track;
  };
  static constexpr double kBroadbandAnnounceS = 0.1;
  /// Broadband energy within this of a harmonic sound's direction, while it sounds or within
  /// kBroadbandNearS of its ends, is that sound's own (a bow's noise, an attack, a consonant).
  static constexpr double kBroadbandSameDeg = 10.0;
  static constexpr double kBroadbandNearS = 0.3;

  void trackBroadband(const AnalysisFrame& frame) {
    if (frame.broadband_active && frame.broadband_h_deg && (bb.open || frame.broadband_rising)) {
      if (!bb.open) {
        bb = BroadbandState{};
        bb.open = true;
        bb.onset = frame.t;
      }
      bb.last = frame.t;
      bb.h.push_back(*frame.broadband_h_deg);
      if (frame.head_yaw_deg) bb.world.push_back(*frame.broadband_h_deg - *frame.head_yaw_deg);
      if (!bb.announced && !bb.attributed && frame.t - bb.onset >= kBroadbandAnnounceS)
        announceBroadband();
    } else if (bb.open && frame.t - bb.last > params.broadband_gap_s) {
      closeBroadband();
    }
  }

  void announceBroadband() {
    if (bb.h.size() < 2) return;  // one frame: a glitch, not a sound
    const double h = medianOf(bb.h);
    const bool harmonic_here = std::any_of(open.begin(), open.end(), [&](const TrackState& t) {
      // Announced, or on its way to be (a pitch held over 4 frames: noise makes pitches of a
      // frame or two): a voice's /h/ starts before its vowel's pitch is announced.
      return (t.announced || t.frames >= 4) && t.dir_den > 0.0 &&
             std::abs(t.dir_num / t.dir_den - h) <= kBroadbandSameDeg;
    });
    const bool harmonic_near = std::any_of(ended.begin(), ended.end(), [&](const auto& e) {
      return bb.onset - e.first <= kBroadbandNearS && std::abs(e.second - h) <= kBroadbandSameDeg;
    });
    if (harmonic_here || harmonic_near) {
      bb.attributed = true;
      return;
    }
    bb.announced = true;
    PitchTrack& t = bb.track;
    t.id = next_id++;
    t.broadband = true;
    t.onset_s = bb.onset;
    t.offset_s = bb.last;
    t.h_alpha_deg = h;
    t.confidence = 1.0;
    if (!bb.world.empty()) t.azimuth_world_deg = medianOf(bb.world);
    all.push_back(t);
    AudioEvent e{AudioEvent::Type::kOnset, t.onset_s, t.id, 0.0, h, t.azimuth_world_deg};
    e.broadband = true;
    events.push_back(e);
  }

  void closeBroadband() {
    if (!bb.announced && !bb.attributed) announceBroadband();
    if (bb.announced) {
      PitchTrack& t = bb.track;
      t.offset_s = bb.last;
      t.ended = true;
      t.h_alpha_deg = medianOf(bb.h);
      if (!bb.world.empty()) t.azimuth_world_deg = medianOf(bb.world);
      for (auto& a : all) {
        if (a.id == t.id) a = t;
      }
      AudioEvent e{AudioEvent::Type::kOffset, t.offset_s, t.id, 0.0, t.h_alpha_deg,
                   t.azimuth_world_deg};
      e.broadband = true;
      events.push_back(e);
    }
    bb.open = false;
  }

  AuditionParameters params;
  std::vector<float> window;
  int bins = 0;
  Stft stft;
  std::array<std::vector<std::complex<float>>, 4> spectra;  ///< the frame's, per channel
  std::vector<double> p_int;                                ///< internal pair's power per bin
  std::vector<double> p_ext;                                ///< external pair's power per bin
  DirectionModel directions;
  MotorNoiseCanceller canceller;
  std::array<std::vector<float>, 4> buffer;
  std::int64_t buffer_start = 0;
  std::int64_t next_frame = 0;
  std::int64_t invalid_samples = 0;  ///< NaN, Inf or beyond +-1, replaced (feed)
  std::vector<TrackState> open;
  std::vector<bool> shared_lower;  ///< per pitch of the frame just analysed: has an upper octave
  mutable std::vector<PitchTrack> all;  ///< announced tracks; open ones refreshed by published()
  mutable bool stale = false;
  std::vector<AudioEvent> events;
  int next_id = 1;
  std::optional<BroadbandDetector> broadband;
  std::vector<bool> broadband_exclude;
  std::vector<double> harmonic_until;  ///< per bin: a harmonic was there until this time + hold
  static constexpr double kHarmonicHoldS = 0.5;
  BroadbandState bb;
  /// Harmonic sounds that ended lately: (offset time, direction), for broadband attribution.
  std::deque<std::pair<double, double>> ended;
};

Audition::Audition(AuditionParameters params) : impl_(std::make_unique<Impl>(params)) {}
Audition::~Audition() = default;
Audition::Audition(Audition&&) noexcept = default;
Audition& Audition::operator=(Audition&&) noexcept = default;

std::vector<AnalysisFrame> Audition::feed(const robot::AudioBlock& block, bool motors_active,
                                          std::optional<double> head_yaw_deg) {
  return impl_->feed(block, motors_active, head_yaw_deg);
}
void Audition::finish() {
  impl_->finish();
}
std::vector<AudioEvent> Audition::takeEvents() {
  return std::exchange(impl_->events, {});
}
const std::vector<PitchTrack>& Audition::tracks() const {
  return impl_->published();
}
const AuditionParameters& Audition::parameters() const {
  return impl_->params;
}
std::int64_t Audition::invalidSamples() const {
  return impl_->invalid_samples;
}
double Audition::cancellationDb() const {
  return impl_->canceller.cancellationDb();
}

}  // namespace avsa::audio
