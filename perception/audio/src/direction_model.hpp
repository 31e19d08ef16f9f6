#pragma once
// Sect. 7.3: the interaural model of the external pair (free field: Eq. (18); the rigid sphere:
// tables of its phase delays and level ratios) and the direction of a pitch from its harmonics
// by auditory epipolar geometry (Eq. 17, 18), alone or beside a sound an octave below.
#include <array>
#include <complex>
#include <optional>
#include <vector>

#include "avsa/audio/audition.hpp"

namespace avsa::audio {

class DirectionModel {
 public:
  explicit DirectionModel(const AuditionParameters& params);

  /// Interaural time difference tau_L - tau_R (s) at f for azimuth h (deg, positive right).
  [[nodiscard]] double itd(double f_hz, double h_deg) const;
  /// |R| / |L| at f for azimuth h (1 without a head model).
  [[nodiscard]] double ild(double f_hz, double h_deg) const;
  /// The direction that best explains the harmonics' interaural phases, every hypothesis
  /// tested on all of them together (phase wraps resolved by the harmonics that agree).
  [[nodiscard]] std::optional<Direction> of(const std::vector<Peak>& harmonics) const;
  /// The direction of a sound whose peaks also hold another sound (an octave pair) of known
  /// right / left ratio at each peak (`ratio`; where unknown, the head model's for h_other)
  /// and expected amplitudes `expected` (docs/audition.md, "Octave pairs").
  [[nodiscard]] std::optional<Direction> beside(const std::vector<Peak>& harmonics,
                                                const std::vector<double>& expected,
                                                const std::vector<std::complex<double>>& ratio,
                                                double h_other) const;

 private:
  static constexpr double kTableStepHz = 10.0;
  static constexpr int kAzimuths = 181;  // -90..90 deg, 1 deg
  void buildSphereTable();
  [[nodiscard]] double lookup(const std::vector<double>& table, double f, double h_deg) const;
  /// At f, for every grid azimuth -90..90 (1 degree): omega ITD and |R| / |L|.
  void trialTransfers(double f_hz, std::array<double, kAzimuths>& phase,
                      std::array<double, kAzimuths>& level) const;

  HeadGeometry head_;
  double head_radius_;
  double speed_of_sound_;
  double mic_spacing_;
  double max_harmonic_hz_;
  int table_freqs = 0;
  std::vector<double> itd_table;
  std::vector<double> ild_table;  ///< |R| / |L| of the sphere head, as itd_table
};

}  // namespace avsa::audio
