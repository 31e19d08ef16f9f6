#pragma once
// The rigid-sphere head (Rayleigh; Duda & Martens 1998, "Range dependence of the response of a
// spherical head model", JASA 104(5)): the sound pressure on the surface of a rigid sphere of
// radius a for a plane wave, relative to the free-field pressure at the sphere's centre.
// Shared by the acoustic simulator (sim/) and audition (perception/audio/), which corrects the
// auditory epipolar geometry for the head.
#include <complex>
#include <span>
#include <vector>

namespace avsa::robot {

class SphereHead {
 public:
  /// radius in metres, speed of sound in m/s.
  SphereHead(double radius_m, double speed_of_sound_m_s);

  /// Transfer function at frequency f (Hz) for a point on the surface whose outward normal makes
  /// the angle `incidence_rad` (0..pi) with the direction toward the source. DSP sign
  /// convention: a delay tau is exp(-i 2 pi f tau). H(0) = 1.
  [[nodiscard]] std::complex<double> response(double f_hz, double incidence_rad) const;
  /// The same for a point source `range_m` from the centre (Duda and Martens' range-dependent
  /// series), relative to the free-field pressure the source makes at the centre; an infinite
  /// range is the plane wave. range_m must exceed the radius.
  [[nodiscard]] std::complex<double> response(double f_hz, double incidence_rad,
                                              double range_m) const;

  /// Phase delay of the surface point relative to the centre, seconds: -arg(H) / omega
  /// (negative on the lit side, where sound arrives before it reaches the centre).
  [[nodiscard]] double phaseDelay(double f_hz, double incidence_rad) const;

  /// phaseDelay(f_hz, incidences_rad[i]) into out[i] for every i (the same size): the series'
  /// terms that depend on frequency only are computed once (tables over many angles).
  void phaseDelays(double f_hz, std::span<const double> incidences_rad,
                   std::span<double> out) const;

  /// response() at many incidences of one frequency (the series' frequency terms once).
  void responses(double f_hz, std::span<const double> incidences_rad,
                 std::span<std::complex<double>> out) const;
  /// ... and for a point source at range_m (infinite: the plane wave).
  void responses(double f_hz, std::span<const double> incidences_rad,
                 std::span<std::complex<double>> out, double range_m) const;

  /// Interaural phase delay (seconds) between two antipodal ears for a source at `azimuth_rad`
  /// from the median plane toward the right ear (positive = source on the right, the left ear
  /// hears it later): phaseDelay(left) - phaseDelay(right).
  [[nodiscard]] double interauralPhaseDelay(double f_hz, double azimuth_rad) const;
  /// Interaural level difference, dB, right minus left, same azimuth convention.
  [[nodiscard]] double interauralLevelDifferenceDb(double f_hz, double azimuth_rad) const;

  /// Woodworth's frequency-independent arrival time relative to the centre (seconds):
  /// -(a/c) cos(theta) on the lit side, (a/c)(theta - pi/2) in the shadow.
  [[nodiscard]] double woodworthDelay(double incidence_rad) const;

  [[nodiscard]] double radius() const { return a_; }
  [[nodiscard]] double speedOfSound() const { return c_; }

 private:
  /// ka at frequency f.
  [[nodiscard]] double ka(double f_hz) const;
  /// The terms of the series for H at ka = mu that do not depend on the angle, for a source at
  /// rho = range / radius (infinite: the plane wave).
  static std::vector<std::complex<double>> seriesCoefficients(double mu, double rho);
  /// H (DSP convention) from those terms at every angle.
  static void sums(const std::vector<std::complex<double>>& coef,
                   std::span<const double> incidences_rad, std::span<std::complex<double>> out);
  /// The phase delay of response h, unwrapped relative to Woodworth's delay.
  [[nodiscard]] double unwrappedDelay(double f_hz, double incidence_rad,
                                      std::complex<double> h) const;

  double a_;
  double c_;
};

}  // namespace avsa::robot
