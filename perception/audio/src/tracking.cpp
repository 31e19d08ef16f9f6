#include "tracking.hpp"

#include <algorithm>
#include <cmath>

#include "direction_model.hpp"

namespace avsa::audio {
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

/// A broadband sound is announced this long after it began, a shorter one (a clap) too: a
/// voice's /h/ may end before its vowel's pitch is there to claim it.
constexpr double kBroadbandAnnounceS = 0.1;
/// Broadband energy within this of a harmonic sound's direction, while it sounds or within
/// kBroadbandNearS of its ends, is that sound's own (a bow's noise, an attack, a consonant).
constexpr double kBroadbandSameDeg = 10.0;
constexpr double kBroadbandNearS = 0.3;

}  // namespace

double SoundReference::residual(const Peak& pk, int n, const DirectionModel& head) const {
  const auto k = static_cast<std::size_t>(n);
  std::complex<double> c = ratio[k];
  if (f_hz[k] > 0.0)
    c *= std::polar(1.0, 2.0 * M_PI * (pk.f_hz - f_hz[k]) * head.itd(pk.f_hz, h_alpha_deg));
  // |z| as sqrt(norm z): std::abs is a scaled hypot, an out-of-line call, and this runs for
  // every harmonic of every followed pitch in every frame.
  return std::sqrt(std::norm(pk.bin_right - c * pk.bin_left)) /
         (std::sqrt(std::norm(c) * std::norm(pk.bin_left)) + 1e-30);
}

std::optional<double> SoundReference::medianResidual(const FramePitch& fp, int skip_multiples_of,
                                                     std::size_t at_least,
                                                     const DirectionModel& head) const {
  std::vector<double> res;
  for (std::size_t i = 0; i < fp.harmonics.size(); ++i) {
    const int n = fp.harmonic_numbers[i];
    if (n >= kHarmonics || (skip_multiples_of > 0 && n % skip_multiples_of == 0)) continue;
    if (has(n)) res.push_back(residual(fp.harmonics[i], n, head));
  }
  if (res.size() < at_least) return std::nullopt;
  return medianOf(std::move(res));
}

void SoundTracker::TrackState::addPower(double t, double p) {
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

SoundTracker::SoundTracker(const AuditionParameters& params, const DirectionModel& head)
    : params_(params), head_(&head) {}

const SoundReference* SoundTracker::referenceFor(double f0) const {
  for (const auto& o : open_) {
    if (std::abs(o.f0s.back().second - f0) <= params_.harmonic_tolerance * f0) return &o.reference;
  }
  return nullptr;
}

bool SoundTracker::announcedAt(double f) const {
  return std::any_of(open_.begin(), open_.end(), [&](const TrackState& t) {
    return t.announced && std::abs(t.f0s.back().second - f) <= params_.harmonic_tolerance * f;
  });
}

void SoundTracker::track(const AnalysisFrame& frame, const std::vector<bool>& shares_upper) {
  std::vector<bool> taken(open_.size(), false);
  for (std::size_t pi = 0; pi < frame.pitches.size(); ++pi) {
    const FramePitch& fp = frame.pitches[pi];
    int best = -1;
    double best_d = params_.harmonic_tolerance;
    for (std::size_t i = 0; i < open_.size(); ++i) {
      if (taken[i]) continue;
      const double d = std::abs(fp.f0_hz - open_[i].f0s.back().second) / fp.f0_hz;
      if (d < best_d) {
        best_d = d;
        best = static_cast<int>(i);
      }
    }
    if (best < 0) {
      TrackState s;
      s.track.id = next_id_++;
      open_.push_back(s);
      taken.push_back(false);
      best = static_cast<int>(open_.size()) - 1;
    }
    taken[static_cast<std::size_t>(best)] = true;
    TrackState& s = open_[static_cast<std::size_t>(best)];
    double pw = 0.0;
    for (const auto& h : fp.harmonics) pw += h.amplitude * h.amplitude;
    s.addPower(frame.t, pw);
    s.f0s.emplace_back(frame.t, fp.f0_hz);
    s.f0_sum += fp.f0_hz;
    for (int n : fp.harmonic_numbers) {
      if (n < SoundReference::kHarmonics) ++s.number_counts[static_cast<std::size_t>(n)];
    }
    if (pi >= shares_upper.size() || !shares_upper[pi]) {
      // What this sound alone gives at each harmonic. A value is renewed only where it still
      // agrees with the last one, or everywhere when the sound's own relation moved as a
      // whole (the head or the source moved): a second sound creeping in below the
      // detection's thresholds must not become the reference.
      // While the motors run every relation drifts with the head (higher harmonics faster),
      // and all are renewed: a reference held back from a drifting harmonic would make a
      // sound an octave up out of the head's own turn (a 262 Hz violin gave 524 and 787 Hz
      // "sounds" during a 30-degree turn).
      SoundReference& ref = s.reference;
      const auto whole = ref.medianResidual(fp, 0, 1, *head_);
      const bool moved = frame.motors_active || !whole || *whole >= SoundReference::kSame;
      for (std::size_t h = 0; h < fp.harmonics.size(); ++h) {
        const int n = fp.harmonic_numbers[h];
        if (n >= SoundReference::kHarmonics) continue;
        const auto& pk = fp.harmonics[h];
        const auto k = static_cast<std::size_t>(n);
        if (std::abs(pk.bin_left) <= 0.0) continue;
        if (!moved && ref.has(n) && ref.residual(pk, n, *head_) >= SoundReference::kSame) continue;
        ref.level[k] = std::abs(pk.bin_left);
        ref.f_hz[k] = pk.f_hz;
        ref.ratio[k] = pk.bin_right / pk.bin_left;
      }
    }
    ++s.frames;
    s.last_t = frame.t;
    if (fp.direction) {
      s.dir_num += fp.direction->confidence * fp.direction->h_alpha_deg;
      s.dir_den += fp.direction->confidence;
      if (s.dir_den > 0.0) s.reference.h_alpha_deg = s.dir_num / s.dir_den;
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
    if (!s.announced && s.track.offset_s - s.track.onset_s >= params_.min_track_s) {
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
      events_.push_back({AudioEvent::Type::kOnset, s.track.onset_s, s.track.id, s.track.f0_hz,
                         *median(s.track.direction_track, s.track.h_alpha_deg),
                         median(s.track.world_direction_track, s.track.azimuth_world_deg)});
    }
    publish(s);
  }
  for (std::size_t i = 0; i < open_.size();) {
    // A pitch masked by motor noise, or hidden under the harmonics of a sound an octave or
    // a twelfth below it, is still sounding: its track holds for track_hold_s.
    const double f = open_[i].f0s.back().second;
    const bool masked =
        frame.motors_active ||
        std::any_of(frame.pitches.begin(), frame.pitches.end(), [&](const FramePitch& p) {
          return std::abs(2.0 * p.f0_hz - f) <= params_.harmonic_tolerance * f ||
                 std::abs(3.0 * p.f0_hz - f) <= params_.harmonic_tolerance * f;
        });
    if (frame.t - open_[i].last_t > (masked ? params_.track_hold_s : params_.track_gap_s)) {
      close(open_[i]);
      open_.erase(open_.begin() + static_cast<std::ptrdiff_t>(i));
    } else {
      ++i;
    }
  }
}

/// Onset and offset at half power (-6 dB of the track's median power): the frame centres
/// where the sound fills half the window's weight.
void SoundTracker::summarise(TrackState& s) const {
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
  for (int n = 1; n < SoundReference::kHarmonics; ++n) {
    if (3 * s.number_counts[static_cast<std::size_t>(n)] >= s.frames)
      s.track.harmonic_numbers.push_back(n);
  }
  if (s.world_den > 0.0) s.track.azimuth_world_deg = s.world_num / s.world_den;
  if (s.dir_den > 0.0) {
    s.track.h_alpha_deg = s.reference.h_alpha_deg;
    s.track.confidence = s.dir_den / static_cast<double>(s.frames);
  }
}

/// Makes s.track visible in tracks(): a copy when it is announced and when it ends; while it
/// is open, tracks() copies it when asked (copying its growing direction track every frame
/// made the pipeline quadratic in a sound's length).
void SoundTracker::publish(const TrackState& s) {
  for (auto& t : all_) {
    if (t.id == s.track.id) {
      if (s.track.ended) {
        t = s.track;
      } else {
        stale_ = true;
      }
      return;
    }
  }
  if (s.announced) all_.push_back(s.track);
}

const std::vector<PitchTrack>& SoundTracker::tracks() const {
  if (stale_) {
    for (auto& t : all_) {
      if (t.ended) continue;
      for (const auto& s : open_) {
        if (s.track.id == t.id) t = s.track;
      }
    }
    stale_ = false;
  }
  return all_;
}

void SoundTracker::close(TrackState& s) {
  summarise(s);
  s.track.ended = true;
  if (s.announced && s.dir_den > 0.0) {
    ended_.emplace_back(s.track.offset_s, s.reference.h_alpha_deg);
    while (ended_.size() > 1 && ended_.front().first < s.track.offset_s - 2.0) ended_.pop_front();
  }
  if (s.announced) {
    publish(s);
    // The offset carries where the sound was when it ended (the head may have turned since
    // the onset): the mean of the direction samples of its last 0.1 s.
    const double h =
        meanOfLast(s.track.direction_track, s.track.offset_s, 0.1).value_or(s.track.h_alpha_deg);
    const auto last_world = meanOfLast(s.track.world_direction_track, s.track.offset_s, 0.1);
    const std::optional<double> world = last_world ? last_world : s.track.azimuth_world_deg;
    events_.push_back(
        {AudioEvent::Type::kOffset, s.track.offset_s, s.track.id, s.track.f0_hz, h, world});
  }
}

void SoundTracker::finish() {
  for (auto& s : open_) close(s);
  open_.clear();
  if (bb_.open) closeBroadband();
}

// --- sounds without pitch -----------------------------------------------------------------

void SoundTracker::trackBroadband(const AnalysisFrame& frame) {
  if (frame.broadband_active && frame.broadband_h_deg && (bb_.open || frame.broadband_rising)) {
    if (!bb_.open) {
      bb_ = BroadbandState{};
      bb_.open = true;
      bb_.onset = frame.t;
    }
    bb_.last = frame.t;
    bb_.h.push_back(*frame.broadband_h_deg);
    if (frame.head_yaw_deg) bb_.world.push_back(*frame.broadband_h_deg - *frame.head_yaw_deg);
    if (!bb_.announced && !bb_.attributed && frame.t - bb_.onset >= kBroadbandAnnounceS)
      announceBroadband();
  } else if (bb_.open && frame.t - bb_.last > params_.broadband_gap_s &&
             (bb_.announced || bb_.attributed || frame.t - bb_.onset >= kBroadbandAnnounceS)) {
    closeBroadband();
  }
}

void SoundTracker::announceBroadband() {
  if (bb_.h.size() < 2) return;  // one frame: a glitch, not a sound
  const double h = medianOf(bb_.h);
  const bool harmonic_here = std::any_of(open_.begin(), open_.end(), [&](const TrackState& t) {
    // Announced, or on its way to be (a pitch held over 4 frames: noise makes pitches of a
    // frame or two): a voice's /h/ starts before its vowel's pitch is announced.
    return (t.announced || t.frames >= 4) && t.dir_den > 0.0 &&
           std::abs(t.reference.h_alpha_deg - h) <= kBroadbandSameDeg;
  });
  const bool harmonic_near = std::any_of(ended_.begin(), ended_.end(), [&](const auto& e) {
    return bb_.onset - e.first <= kBroadbandNearS && std::abs(e.second - h) <= kBroadbandSameDeg;
  });
  if (harmonic_here || harmonic_near) {
    bb_.attributed = true;
    return;
  }
  bb_.announced = true;
  PitchTrack& t = bb_.track;
  t.id = next_id_++;
  t.broadband = true;
  t.onset_s = bb_.onset;
  t.offset_s = bb_.last;
  t.h_alpha_deg = h;
  t.confidence = 1.0;
  if (!bb_.world.empty()) t.azimuth_world_deg = medianOf(bb_.world);
  all_.push_back(t);
  AudioEvent e{AudioEvent::Type::kOnset, t.onset_s, t.id, 0.0, h, t.azimuth_world_deg};
  e.broadband = true;
  events_.push_back(e);
}

void SoundTracker::closeBroadband() {
  if (!bb_.announced && !bb_.attributed) announceBroadband();
  if (bb_.announced) {
    PitchTrack& t = bb_.track;
    t.offset_s = bb_.last;
    t.ended = true;
    t.h_alpha_deg = medianOf(bb_.h);
    if (!bb_.world.empty()) t.azimuth_world_deg = medianOf(bb_.world);
    for (auto& a : all_) {
      if (a.id == t.id) a = t;
    }
    AudioEvent e{AudioEvent::Type::kOffset, t.offset_s, t.id, 0.0, t.h_alpha_deg,
                 t.azimuth_world_deg};
    e.broadband = true;
    events_.push_back(e);
  }
  bb_.open = false;
}

}  // namespace avsa::audio
