// The complex cells' transforms (gabor_fft.hpp): two passes of 1-D FFTs per 2-D transform, the
// kernel spectra compacted to the columns that matter, and the row loops between the passes.
#include "gabor_fft.hpp"

#include <cmath>
#include <string>

#include "avsa/common/simd.hpp"

namespace avsa::vision {
namespace {

/// out = a * b over n complex values (interleaved re, im).
AVSA_ROW_LOOP void multiplySpectra(const fftwf_complex* __restrict a,
                                   const fftwf_complex* __restrict b, fftwf_complex* __restrict out,
                                   int n) {
  for (int q = 0; q < n; ++q) {
    out[q][0] = a[q][0] * b[q][0] - a[q][1] * b[q][1];
    out[q][1] = a[q][0] * b[q][1] + a[q][1] * b[q][0];
  }
}

/// out[x] = scale |v[x]| for x < n.
AVSA_ROW_LOOP void magnitudeRow(const fftwf_complex* __restrict v, float scale,
                                float* __restrict out, int n) {
  for (int x = 0; x < n; ++x) out[x] = scale * std::sqrt(v[x][0] * v[x][0] + v[x][1] * v[x][1]);
}

/// out[x] = scale Im(v[x]) for x < n: the odd simple cell (Eq. 1's imaginary part).
AVSA_ROW_LOOP void imaginaryRow(const fftwf_complex* __restrict v, float scale,
                                float* __restrict out, int n) {
  for (int x = 0; x < n; ++x) out[x] = scale * v[x][1];
}

}  // namespace

void transposeBlock(const fftwf_complex* __restrict src, int stride, int length,
                    fftwf_complex* __restrict dst, int dst_stride, int count) {
  for (int i = 0; i < length; ++i) {
    const fftwf_complex* s = src + static_cast<std::size_t>(i) * static_cast<std::size_t>(stride);
    for (int c = 0; c < count; ++c) {
      dst[c * dst_stride + i][0] = s[c][0];
      dst[c * dst_stride + i][1] = s[c][1];
    }
  }
}

namespace {

/// As transposeBlock, but run i (i < length) is zeros where skip[i]: the columns of the grid that
/// the inverse transform left out.
void transposeBlockSkipping(const fftwf_complex* __restrict src, int stride, int length,
                            const std::uint8_t* __restrict skip, fftwf_complex* __restrict dst,
                            int dst_stride, int count) {
  for (int i = 0; i < length; ++i) {
    if (skip[i] != 0) {
      for (int c = 0; c < count; ++c) {
        dst[c * dst_stride + i][0] = 0.0f;
        dst[c * dst_stride + i][1] = 0.0f;
      }
      continue;
    }
    const fftwf_complex* s = src + static_cast<std::size_t>(i) * static_cast<std::size_t>(stride);
    for (int c = 0; c < count; ++c) {
      dst[c * dst_stride + i][0] = s[c][0];
      dst[c * dst_stride + i][1] = s[c][1];
    }
  }
}

}  // namespace

void GaborTransforms::prepare(int fw, int fh, int workers, const std::vector<GaborKernel>& kernels,
                              double spectral_floor) {
  fw_ = fw;
  fh_ = fh;
  kernels_.clear();
  workers_.clear();
  const auto n = static_cast<std::size_t>(fw_ * fh_);
  const auto nb = static_cast<std::size_t>(std::max(fw_, fh_) * kFftBlock);
  // FFTW_ESTIMATE: the plans (and so every bit of the result) do not depend on timing. Every
  // row and column of grid and of a spectrum has the alignment of the first (fw and fh are
  // multiples of 4), so the plans apply to all of them.
  const std::string what = "vision: the cell model's transforms";
  for (int t = 0; t < workers; ++t) {
    Worker f;
    f.line = allocComplex(static_cast<std::size_t>(std::max(fw_, fh_)));
    f.grid = allocComplex(n);
    f.block = allocComplex(nb);
    f.block_out = allocComplex(nb);
    fftwf_complex* line = f.line.get();
    fftwf_complex* grid = f.grid.get();
    f.row_forward = fftw::planFloat(
        what, [&] { return fftwf_plan_dft_1d(fw_, line, grid, FFTW_FORWARD, FFTW_ESTIMATE); });
    f.column_inverse = fftw::planFloat(
        what, [&] { return fftwf_plan_dft_1d(fh_, line, grid, FFTW_BACKWARD, FFTW_ESTIMATE); });
    f.column_forward = fftw::planFloat(what, [&] {
      return fftwf_plan_many_dft(1, &fh_, kFftBlock, f.block.get(), nullptr, 1, fh_,
                                 f.block_out.get(), nullptr, 1, fh_, FFTW_FORWARD, FFTW_ESTIMATE);
    });
    f.row_inverse = fftw::planFloat(what, [&] {
      return fftwf_plan_many_dft(1, &fw_, kFftBlock, f.block.get(), nullptr, 1, fw_,
                                 f.block_out.get(), nullptr, 1, fw_, FFTW_BACKWARD, FFTW_ESTIMATE);
    });
    workers_.push_back(std::move(f));
  }
  // Kernel spectra: each kernel centred on (0, 0) with wrap-around, transformed once.
  ComplexBuffer s = allocComplex(n);
  for (const GaborKernel& k : kernels) {
    const int r = k.radius();
    forward(workers_[0], s.get(), [&](int y, fftwf_complex* row) {
      std::fill_n(reinterpret_cast<float*>(row), 2 * fw_, 0.0f);
      const int ky = y <= r ? y : y - fh_;  // kernel row at grid row y
      if (ky < -r || ky > r) return;
      for (int x = -r; x <= r; ++x) {
        fftwf_complex& v = row[(x + fw_) % fw_];
        v[0] = k.real().at<float>(ky + r, x + r);
        v[1] = k.imag().at<float>(ky + r, x + r);
      }
    });
    kernels_.push_back(compacted(s.get(), spectral_floor));
  }
}

GaborTransforms::KernelSpectrum GaborTransforms::compacted(const fftwf_complex* spectrum,
                                                           double spectral_floor) const {
  std::vector<float> column_peak(static_cast<std::size_t>(fw_), 0.0f);
  float peak = 0.0f;
  for (int kx = 0; kx < fw_; ++kx) {
    const fftwf_complex* col = spectrum + static_cast<std::size_t>(kx * fh_);
    float m = 0.0f;
    for (int ky = 0; ky < fh_; ++ky)
      m = std::max(m, col[ky][0] * col[ky][0] + col[ky][1] * col[ky][1]);
    column_peak[static_cast<std::size_t>(kx)] = m;
    peak = std::max(peak, m);
  }
  const auto floor2 = static_cast<float>(spectral_floor * spectral_floor) * peak;
  KernelSpectrum ks;
  ks.skip.assign(static_cast<std::size_t>(fw_), 0);
  for (int kx = 0; kx < fw_; ++kx) {
    if (spectral_floor > 0.0 && column_peak[static_cast<std::size_t>(kx)] < floor2) {
      ks.skip[static_cast<std::size_t>(kx)] = 1;
    } else {
      ks.columns.push_back(kx);
    }
  }
  const auto column = static_cast<std::size_t>(fh_);
  ks.values = allocComplex(std::max<std::size_t>(ks.columns.size(), 1) * column);
  for (std::size_t i = 0; i < ks.columns.size(); ++i) {
    const auto* from =
        reinterpret_cast<const float*>(spectrum + static_cast<std::size_t>(ks.columns[i]) * column);
    std::copy_n(from, 2 * column, reinterpret_cast<float*>(ks.values.get() + i * column));
  }
  return ks;
}

void GaborTransforms::inverseMagnitude(const fftwf_complex* image, std::size_t k, Worker& f, int x0,
                                       int y0, cv::Mat& mag, cv::Mat* odd) const {
  const KernelSpectrum& ks = kernels_[k];
  const fftwf_complex* img = image;
  fftwf_complex* grid = f.grid.get();
  fftwf_complex* line = f.line.get();
  for (std::size_t i = 0; i < ks.columns.size(); ++i) {
    const auto at = static_cast<std::size_t>(ks.columns[i] * fh_);
    multiplySpectra(img + at, ks.values.get() + i * static_cast<std::size_t>(fh_), line, fh_);
    fftwf_execute_dft(f.column_inverse.get(), line, grid + at);
  }
  inverseRows(grid, ks, f, x0, y0, mag, odd);
}

void GaborTransforms::inverseRows(const fftwf_complex* grid, const KernelSpectrum& support,
                                  Worker& f, int x0, int y0, cv::Mat& mag, cv::Mat* odd) const {
  const float scale = 1.0f / static_cast<float>(fw_ * fh_);
  const fftwf_complex* rows = f.block_out.get();
  for (int by = 0; by < mag.rows; by += kFftBlock) {
    const int bh = std::min(kFftBlock, mag.rows - by);
    transposeBlockSkipping(grid + y0 + by, fh_, fw_, support.skip.data(), f.block.get(), fw_, bh);
    fftwf_execute(f.row_inverse.get());
    for (int r = 0; r < bh; ++r) {
      magnitudeRow(rows + static_cast<std::size_t>(r * fw_ + x0), scale, mag.ptr<float>(by + r),
                   mag.cols);
      if (odd != nullptr) {
        imaginaryRow(rows + static_cast<std::size_t>(r * fw_ + x0), scale, odd->ptr<float>(by + r),
                     mag.cols);
      }
    }
  }
}

}  // namespace avsa::vision
