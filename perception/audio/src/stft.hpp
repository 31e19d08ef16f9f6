#pragma once
// The STFT of Sect. 7: windowed real FFTs of one size (FFTW, planned once; RAII for the plan and
// its buffers). The window is hannWindow (audition.hpp): 1024-point periodic Hann.
#include <fftw3.h>

#include <complex>
#include <memory>
#include <vector>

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

}  // namespace avsa::audio
