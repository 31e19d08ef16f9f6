// The STFT of Sect. 7: 1024-point periodic Hann windows, one real FFT per channel and frame.
#include "stft.hpp"

#include <cmath>

#include "avsa/audio/audition.hpp"

namespace avsa::audio {
std::vector<float> hannWindow(int n) {
  std::vector<float> w(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    w[static_cast<std::size_t>(i)] = static_cast<float>(0.5 - 0.5 * std::cos(2.0 * M_PI * i / n));
  return w;
}

Stft::Stft(const std::vector<float>& window) : window_(window) {
  const auto n = window_.size();
  bins_ = static_cast<int>(n / 2 + 1);
  in_ = fftw::allocateFloat<float>(n);
  out_ = fftw::allocateFloat<fftwf_complex>(static_cast<std::size_t>(bins_));
  plan_ = fftw::planFloat("audition: the STFT", [&] {
    return fftwf_plan_dft_r2c_1d(static_cast<int>(n), in_.get(), out_.get(), FFTW_ESTIMATE);
  });
}

void Stft::spectrum(const float* x, std::vector<std::complex<float>>& s) {
  const std::size_t n = window_.size();
  for (std::size_t i = 0; i < n; ++i) in_.get()[i] = window_[i] * x[i];
  fftwf_execute(plan_.get());
  s.resize(static_cast<std::size_t>(bins_));
  for (int k = 0; k < bins_; ++k)
    s[static_cast<std::size_t>(k)] = {out_.get()[k][0], out_.get()[k][1]};
}

}  // namespace avsa::audio
