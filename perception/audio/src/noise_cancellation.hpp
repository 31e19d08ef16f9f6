#pragma once
// Sect. 7.1: motor-noise cancellation on the STFT of the four channels. The burst heuristic
// ignores subbands a motor's burst holds (internal much louder than external, in a run of
// twenty strong subbands, while a motor runs); the adaptive filter (frequency-domain NLMS per
// subband) takes each internal microphone as its external twin's noise reference.
#include <array>
#include <complex>
#include <vector>

#include "avsa/audio/audition.hpp"

namespace avsa::audio {

class MotorNoiseCanceller {
 public:
  /// `window`: the STFT's analysis window (its energy scales the internal pair's quiet floor).
  MotorNoiseCanceller(const AuditionParameters& params, const std::vector<float>& window);

  /// One frame's spectra (external left, right, internal left, right): while motors run,
  /// marks the burst's subbands in `ignore` and cancels the noise in the external two (in
  /// place). Gives both pairs' power per bin (p_ext before cancellation) and returns the
  /// number of subbands ignored.
  int process(std::array<std::vector<std::complex<float>>, 4>& spectra, bool motors,
              std::vector<bool>& ignore, std::vector<double>& p_int, std::vector<double>& p_ext);

  /// External power before over after cancellation in the subbands it worked on, dB.
  [[nodiscard]] double cancellationDb() const;

 private:
  using C = std::complex<double>;
  AuditionParameters params_;
  std::array<std::vector<C>, 2> nlms_;
  std::vector<double> int_floor_;  ///< per bin: the internal pair's quiet floor (-1: unset)
  double quiet_bin_power_ = 0.0;
  double before_ = 0.0;
  double after_ = 0.0;
};

}  // namespace avsa::audio
