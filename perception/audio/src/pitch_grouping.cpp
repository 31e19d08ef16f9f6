#include "pitch_grouping.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "direction_model.hpp"
#include "tracking.hpp"

namespace avsa::audio {

HarmonicGrouper::HarmonicGrouper(const AuditionParameters& params, const DirectionModel& head)
    : params_(params), head_(&head) {}

bool HarmonicGrouper::SubsetDirections::same() const {
  return own && shared && std::abs(own->h_alpha_deg - shared->h_alpha_deg) <= kSameDirectionDeg;
}

std::vector<FramePitch> HarmonicGrouper::group(const std::vector<Peak>& peaks, bool motors,
                                               const SoundTracker& sounds,
                                               std::vector<bool>& shares_upper) const {
  std::vector<Shared> shared;
  std::vector<FramePitch> out = pitches(peaks, shared, motors, sounds);
  // The pitches found directly have theirs; those an octave up (hidden) get theirs here.
  for (auto& fp : out) {
    if (!fp.direction) fp.direction = head_->of(fp.harmonics);
  }
  separateShared(out, shared, sounds, shares_upper);
  return out;
}

/// The candidate pitch f0 into c (whose vectors keep their capacity: no allocation per
/// candidate).
void HarmonicGrouper::evaluate(double f0, const std::vector<Peak>& peaks, bool sorted,
                               const std::vector<bool>& used, Candidate& c) const {
  c.f0 = f0;
  c.score = 0.0;
  c.peaks.clear();
  c.numbers.clear();
  int highest = 0;
  double matched = 0.0;
  for (int n = 1; n * f0 <= params_.max_harmonic_hz; ++n) {
    const double target = n * f0;
    const double tol = std::min(params_.harmonic_tolerance * target, 0.25 * f0);
    int best = -1;
    double best_d = tol;
    // Peaks usually come in ascending frequency (one per local maximum, at least two bins
    // apart): then only those within the tolerance are looked at, else all of them.
    const auto first = sorted ? std::lower_bound(peaks.begin(), peaks.end(), target - tol,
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

std::vector<FramePitch> HarmonicGrouper::pitches(const std::vector<Peak>& peaks,
                                                 std::vector<Shared>& shared, bool motors,
                                                 const SoundTracker& sounds) const {
  std::vector<FramePitch> out;
  std::vector<bool> used(peaks.size(), false);
  const bool sorted = std::is_sorted(peaks.begin(), peaks.end(),
                                     [](const Peak& a, const Peak& b) { return a.f_hz < b.f_hz; });
  // Strongest first; the same order every round.
  std::vector<std::size_t> order(peaks.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return peaks[a].amplitude > peaks[b].amplitude; });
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
        if (f0 < params_.min_f0_hz || f0 > params_.max_f0_hz) continue;
        evaluate(f0, peaks, sorted, used, c);
        if (static_cast<int>(c.numbers.size()) >= params_.min_harmonics && c.score > best.score)
          best = c;
      }
    }
    if (best.numbers.empty()) break;
    for (int i : best.peaks) used[static_cast<std::size_t>(i)] = true;
    FramePitch next = makePitch(best, peaks);
    next.direction = head_->of(next.harmonics);  // once: the gates below use it too
    if (multipleOfAnother(next, out)) continue;  // its peaks are the other's harmonics
    out.push_back(std::move(next));
  }
  // A peak at a harmonic of two pitches (a fifth: 3 x 220 = 2 x 330 Hz) holds both sounds and
  // went to whichever was found first: its interaural phase points between them. A pitch's
  // direction comes from its peaks no other pitch explains, where two or more are left.
  for (std::size_t i = 0; i < out.size(); ++i) {
    std::vector<Peak> own;
    for (const Peak& pk : out[i].harmonics) {
      const bool shared_peak = std::any_of(out.begin(), out.end(), [&](const FramePitch& o) {
        if (&o == &out[i]) return false;
        const double n = std::round(pk.f_hz / o.f0_hz);
        const double target = n * o.f0_hz;
        return n >= 1.0 && std::abs(pk.f_hz - target) <=
                               std::min(params_.harmonic_tolerance * target, 0.25 * o.f0_hz);
      });
      if (!shared_peak) own.push_back(pk);
    }
    if (own.size() >= 2 && own.size() < out[i].harmonics.size())
      out[i].direction = head_->of(own);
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
        // In the raw spectrum's units (DirectionModel::beside works on the bins): the peak's
        // own ratio of bin magnitude to sinusoid amplitude.
        const Peak& pk = fp.harmonics[i];
        expected_each.push_back(std::sqrt(below * above) *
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
      const bool followed = sounds.announcedAt(m * fp.f0_hz);
      // Excess energy alone is no second sound where the shared harmonics come from where
      // the lower sound's own ones do: a real instrument's harmonics are uneven (body
      // resonances, a bowed violin's even harmonics well above their neighbours), and its
      // shared ones still point at it.
      const bool excess = observed > (followed ? 1.15 : 1.5) * expected;
      // (Both directions are kept: the upper sound's plain one and the lower's from its own
      // harmonics are what group() would compute again.)
      SubsetDirections dirs;
      if (excess && hs.size() >= 2) dirs = subsetDirections(fp, m, hs);
      const bool apart = excess && hs.size() >= 2 && !dirs.same();
      if (hs.size() >= 2 && w_sum > 0.0 && (apart || (!motors && transferChanged(fp, m, sounds)))) {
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
bool HarmonicGrouper::multipleOfAnother(const FramePitch& p,
                                        const std::vector<FramePitch>& found) const {
  for (const FramePitch& lower : found) {
    const double ratio = p.f0_hz / lower.f0_hz;
    const double k = std::round(ratio);
    if (k < 2.0 || std::abs(ratio - k) > params_.harmonic_tolerance * k) continue;
    const auto& a = p.direction;
    const auto& b = lower.direction;
    if (a && b && std::abs(a->h_alpha_deg - b->h_alpha_deg) <= kSameDirectionDeg) return true;
  }
  return false;
}

HarmonicGrouper::SubsetDirections HarmonicGrouper::subsetDirections(
    const FramePitch& fp, int m, const std::vector<Peak>& shared) const {
  std::vector<Peak> own;
  for (std::size_t i = 0; i < fp.harmonics.size(); ++i) {
    if (fp.harmonic_numbers[i] % m != 0) own.push_back(fp.harmonics[i]);
  }
  return {true, own.empty() ? std::nullopt : head_->of(own), head_->of(shared)};
}

/// A second sound on the harmonics n = m k of fp: there the ears' relation changed from what
/// fp's sound alone gave (its reference), on two or more of them, while on its own harmonics
/// it did not (so the head did not move). This finds a sound an octave up as soon as it
/// starts, even when it adds little energy (the excess test needs 1.5 times).
bool HarmonicGrouper::transferChanged(const FramePitch& fp, int m,
                                      const SoundTracker& sounds) const {
  const SoundReference* ref = sounds.referenceFor(fp.f0_hz);
  if (ref == nullptr) return false;
  // Two or more changed, carrying at least half the shared harmonics' amplitude: a weak
  // harmonic near the detection threshold (12 dB) has a residual of 0.3 from noise alone,
  // and a real instrument has many of them.
  int changed = 0;
  double changed_amplitude = 0.0;
  double checked_amplitude = 0.0;
  for (std::size_t i = 0; i < fp.harmonics.size(); ++i) {
    const int n = fp.harmonic_numbers[i];
    if (n % m != 0 || !ref->has(n)) continue;
    checked_amplitude += fp.harmonics[i].amplitude;
    if (ref->residual(fp.harmonics[i], n, *head_) > SoundReference::kChanged) {
      ++changed;
      changed_amplitude += fp.harmonics[i].amplitude;
    }
  }
  if (changed < 2 || changed_amplitude < 0.5 * checked_amplitude) return false;
  const auto own = ref->medianResidual(fp, m, 2, *head_);
  return own && *own < SoundReference::kSame;
}

/// Harmonics shared by an octave (or twelfth) pair belong to both sounds: the lower one's
/// direction comes from its own harmonics only, and the upper one's from the shared peaks
/// with the lower one's part explained away (DirectionModel::beside).
void HarmonicGrouper::separateShared(std::vector<FramePitch>& pitches, std::vector<Shared>& shared,
                                     const SoundTracker& sounds,
                                     std::vector<bool>& shares_upper) const {
  shares_upper.assign(pitches.size(), false);
  for (auto& sh : shared) {
    FramePitch& lower = pitches[sh.lower];
    shares_upper[sh.lower] = true;
    // The lower sound's own level at each shared harmonic from its last frames alone, when
    // its track has them: a better prior than its neighbours' geometric mean.
    const SoundReference* ref = sounds.referenceFor(lower.f0_hz);
    // The measured relation holds only while the lower sound's own harmonics still show it
    // (the head has not turned since): else the head model's.
    const auto own_residual =
        ref != nullptr ? ref->medianResidual(lower, sh.m, 2, *head_) : std::nullopt;
    const bool fresh = own_residual && *own_residual < SoundReference::kSame;
    if (ref != nullptr && fresh) {
      std::size_t j = 0;
      for (std::size_t i = 0; i < lower.harmonics.size() && j < sh.expected.size(); ++i) {
        const int n = lower.harmonic_numbers[i];
        if (n % sh.m != 0 || !sh.used[i]) continue;
        const auto k = static_cast<std::size_t>(n);
        const double clean = n < SoundReference::kHarmonics ? ref->level[k] : 0.0;
        if (clean > 0.0) sh.expected[j] = clean;
        if (n < SoundReference::kHarmonics) sh.ratio[j] = ref->ratio[k];
        ++j;
      }
    }
    std::vector<Peak> own;
    for (std::size_t i = 0; i < lower.harmonics.size(); ++i) {
      if (lower.harmonic_numbers[i] % sh.m != 0) own.push_back(lower.harmonics[i]);
    }
    if (!own.empty()) lower.direction = sh.own_known ? sh.own_direction : head_->of(own);
    // Without a fresh measured relation (the head turns) the head model alone does not
    // separate the two under motor noise: the upper sound keeps the plain estimate.
    if (lower.direction && fresh) {
      FramePitch& upper = pitches[sh.upper];
      if (const auto d =
              head_->beside(upper.harmonics, sh.expected, sh.ratio, lower.direction->h_alpha_deg))
        upper.direction = d;
    }
  }
}

FramePitch HarmonicGrouper::makePitch(const Candidate& c, const std::vector<Peak>& peaks) {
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

}  // namespace avsa::audio
