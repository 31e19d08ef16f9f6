#pragma once
// Sect. 7.2 (continued) and 7.4: pitches followed over frames as sounds, with onsets and
// offsets at half power, directions per frame (head and world frames) and the audio events;
// the sounds without pitch of the broadband detector followed alongside. Each followed sound
// keeps what it alone put at its harmonics (SoundReference): the pitch grouping reads it to
// tell a second sound on shared harmonics.
#include <array>
#include <complex>
#include <deque>
#include <functional>
#include <optional>
#include <queue>
#include <utility>
#include <vector>

#include "avsa/audio/audition.hpp"

namespace avsa::audio {

class DirectionModel;

/// What one followed sound alone gave at each harmonic number: its left-channel level, its
/// right / left ratio (the head's transfer for the sound's direction as measured, model errors
/// included) and the frequency measured at, from the last frame where no sound an octave or a
/// twelfth above shared the harmonic. A ratio of 0 means none yet.
struct SoundReference {
  static constexpr int kHarmonics = 64;  ///< harmonic numbers 0..63 are kept
  std::array<double, kHarmonics> level{};
  std::array<std::complex<double>, kHarmonics> ratio{};
  std::array<double, kHarmonics> f_hz{};
  double h_alpha_deg = 0.0;  ///< the sound's mean direction so far (0 before it has one)

  /// Whether harmonic n has a ratio.
  [[nodiscard]] bool has(int n) const {
    return n >= 0 && n < kHarmonics && std::norm(ratio[static_cast<std::size_t>(n)]) > 0.0;
  }
  /// How far a peak's right / left relation is from the sound's alone at harmonic n:
  /// |R - c L| / (|c| |L|), about 0 for the same sound from the same place, large when a second
  /// sound from elsewhere shares the peak. The reference is carried from the frequency it was
  /// measured at to the peak's by the head's interaural delay for the sound's direction (the
  /// phase of R / L grows as 2 pi f ITD): a vibrato moves a high harmonic far enough (3.5 % at
  /// 4 kHz: 0.2 rad at 25 degrees) to look like a change.
  [[nodiscard]] double residual(const Peak& pk, int n, const DirectionModel& head) const;
  /// The median residual over fp's harmonics that have a ratio, leaving out the multiples of
  /// `skip_multiples_of` (0: none); nothing with fewer than `at_least`.
  [[nodiscard]] std::optional<double> medianResidual(const FramePitch& fp, int skip_multiples_of,
                                                     std::size_t at_least,
                                                     const DirectionModel& head) const;

  /// Below this a peak is the same sound from the same place; above kChanged, another sound
  /// shares it (a weak harmonic near the 12 dB detection threshold reaches 0.3 from noise).
  static constexpr double kSame = 0.1;
  static constexpr double kChanged = 0.25;
};

/// Follows the frames' pitches and broadband sounds, publishing tracks and events.
class SoundTracker {
 public:
  /// `head` must outlive the tracker.
  SoundTracker(const AuditionParameters& params, const DirectionModel& head);

  /// The reference of the open track that continues pitch f0 (within the harmonic tolerance),
  /// if any.
  [[nodiscard]] const SoundReference* referenceFor(double f0) const;
  /// Whether an announced open track is at f (within the harmonic tolerance).
  [[nodiscard]] bool announcedAt(double f) const;

  /// One analysed frame's pitches. `shares_upper[i]`: pitch i's harmonics n = m k also hold a
  /// sound m times higher (its reference is then not renewed there).
  void track(const AnalysisFrame& frame, const std::vector<bool>& shares_upper);
  /// One analysed frame's broadband result (AnalysisFrame::broadband_*).
  void trackBroadband(const AnalysisFrame& frame);
  /// Closes every open sound (the input ended).
  void finish();

  std::vector<AudioEvent> takeEvents() { return std::exchange(events_, {}); }
  /// Announced tracks, open ones up to date.
  [[nodiscard]] const std::vector<PitchTrack>& tracks() const;

 private:
  struct TrackState {
    PitchTrack track;
    SoundReference reference;
    std::vector<std::pair<double, double>> power;  // (t, sum of harmonic amplitudes^2)
    std::vector<std::pair<double, double>> f0s;
    double f0_sum = 0.0;  // of f0s, in their order
    /// The powers split at their median (an exact running order statistic, so that summarising
    /// a long sound does not sort its whole history every time): `below` holds the smallest
    /// size / 2 of them, `above` the rest, whose least is the median.
    std::priority_queue<double> below;
    std::priority_queue<double, std::vector<double>, std::greater<>> above;
    void addPower(double t, double p);
    std::array<int, SoundReference::kHarmonics> number_counts{};
    int frames = 0;
    double last_t = 0.0;
    double dir_num = 0.0;
    double dir_den = 0.0;
    double world_num = 0.0;
    double world_den = 0.0;
    bool announced = false;
  };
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

  void summarise(TrackState& s) const;
  void publish(const TrackState& s);
  void close(TrackState& s);
  void announceBroadband();
  void closeBroadband();

  AuditionParameters params_;
  const DirectionModel* head_;
  std::vector<TrackState> open_;
  mutable std::vector<PitchTrack> all_;  ///< announced tracks; open ones refreshed by tracks()
  mutable bool stale_ = false;
  std::vector<AudioEvent> events_;
  int next_id_ = 1;
  BroadbandState bb_;
  /// Harmonic sounds that ended lately: (offset time, direction), for broadband attribution.
  std::deque<std::pair<double, double>> ended_;
};

}  // namespace avsa::audio
