#pragma once
// Sect. 7.2: harmonic grouping. A frame's peaks are grouped into pitches, strongest first (a
// peak may be harmonic 1..4 of a missing fundamental); a second sound an octave or a twelfth
// above a found one, whose harmonics are all shared with it, is found from excess energy on
// the shared harmonics (pointing elsewhere) or from a changed interaural relation there. Each
// pitch gets its direction (Sect. 7.3); a shared pair's two directions are separated.
#include <complex>
#include <optional>
#include <vector>

#include "avsa/audio/audition.hpp"

namespace avsa::audio {

class DirectionModel;
class SoundTracker;

class HarmonicGrouper {
 public:
  /// `head` must outlive the grouper.
  HarmonicGrouper(const AuditionParameters& params, const DirectionModel& head);

  /// The pitches of one frame's peaks, each with its direction. `sounds`: the sounds followed
  /// so far (what each alone put at its harmonics, and which are announced). `motors`: the
  /// head moves, so every harmonic's interaural relation changes with it and a changed
  /// relation no longer shows a second sound (only excess energy does). `shares_upper[i]`
  /// receives whether pitch i shares its harmonics n = m k with a hidden sound above it.
  [[nodiscard]] std::vector<FramePitch> group(const std::vector<Peak>& peaks, bool motors,
                                              const SoundTracker& sounds,
                                              std::vector<bool>& shares_upper) const;

 private:
  struct Candidate {
    double f0 = 0.0;
    double score = 0.0;
    std::vector<int> peaks;
    std::vector<int> numbers;
  };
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
  /// The directions of the harmonics n = m k of a pitch (`shared`) and of its others: one
  /// sound's when they agree within kSameDirectionDeg (same(); not when either gives none).
  struct SubsetDirections {
    bool computed = false;
    std::optional<Direction> own;     ///< from the harmonics n != m k
    std::optional<Direction> shared;  ///< from the harmonics n = m k
    [[nodiscard]] bool same() const;
  };

  void evaluate(double f0, const std::vector<Peak>& peaks, bool sorted,
                const std::vector<bool>& used, Candidate& c) const;
  [[nodiscard]] std::vector<FramePitch> pitches(const std::vector<Peak>& peaks,
                                                std::vector<Shared>& shared, bool motors,
                                                const SoundTracker& sounds) const;
  [[nodiscard]] bool multipleOfAnother(const FramePitch& p,
                                       const std::vector<FramePitch>& found) const;
  [[nodiscard]] SubsetDirections subsetDirections(const FramePitch& fp, int m,
                                                  const std::vector<Peak>& shared) const;
  [[nodiscard]] bool transferChanged(const FramePitch& fp, int m, const SoundTracker& sounds) const;
  void separateShared(std::vector<FramePitch>& pitches, std::vector<Shared>& shared,
                      const SoundTracker& sounds, std::vector<bool>& shares_upper) const;
  static FramePitch makePitch(const Candidate& c, const std::vector<Peak>& peaks);

  /// Two sources an octave apart this close in direction are told apart by onsets and levels
  /// no more (a single source's harmonic subsets agree within about 1 degree free field).
  static constexpr double kSameDirectionDeg = 5.0;

  AuditionParameters params_;
  const DirectionModel* head_;
};

}  // namespace avsa::audio
