#pragma once
// The STFT of Sect. 7: windowed real FFTs of one size (FFTW, planned once; RAII for the plan and
// its buffers). The window is hannWindow (audition.hpp): 1024-point periodic Hann.
#include <complex>
#include <vector>

#include "avsa/common/fftw.hpp"

namespace avsa::audio {

/// Windowed real FFTs of one size (FFTW, planned once; RAII for the plan and its buffers).
class Stft {
 public:
  explicit Stft(const std::vector<float>& window);
  [[nodiscard]] int bins() const { return bins_; }
  /// The spectrum of window .* x[0, N) into s (bins() values).
  void spectrum(const float* x, std::vector<std::complex<float>>& s);

 private:
  std::vector<float> window_;
  int bins_ = 0;
  fftw::FloatBuffer<float> in_;
  fftw::FloatBuffer<fftwf_complex> out_;
  fftw::FloatPlan plan_;
};

}  // namespace avsa::audio
