#pragma once
// The STFT of Sect. 7 and the interpolated peaks of the external pair (Eq. 14 to 16).
#include <fftw3.h>

#include <complex>
#include <memory>
#include <vector>

#include "avsa/audio/audition.hpp"

namespace avsa::audio {

/// Windowed real FFTs of one size (FFTW, planned once; RAII for the plan and its buffers).
class Stft {
 public:
  explicit Stft(const std::vector<float>& window);
  [[nodiscard]] int bins() const { return bins_; }
  /// The spectrum of window .* x[0, N) into s (bins() values).
  void spectrum(const float* x, std::vector<std::complex<float>>& s);

 private:
  struct FftwfFree {
    void operator()(void* p) const { fftwf_free(p); }
  };
  struct PlanDestroy {
    void operator()(fftwf_plan_s* p) const { fftwf_destroy_plan(p); }
  };
  std::vector<float> window_;
  int bins_ = 0;
  std::unique_ptr<float, FftwfFree> in_;
  std::unique_ptr<fftwf_complex, FftwfFree> out_;
  std::unique_ptr<fftwf_plan_s, PlanDestroy> plan_;
};

/// The local maxima of the external pair's power p (after cancellation) up to
/// max_harmonic_hz that stand peak_snr_db over the spectral floor and are not ignored,
/// interpolated on both channels (Eq. 14 to 16). `power_db`, when given, receives the
/// spectrogram's dB spectrum.
std::vector<Peak> extractPeaks(const std::vector<std::complex<float>>& left_spectrum,
                               const std::vector<std::complex<float>>& right_spectrum,
                               const std::vector<double>& p, const std::vector<bool>& ignore,
                               const AuditionParameters& params, std::vector<float>* power_db);

}  // namespace avsa::audio
