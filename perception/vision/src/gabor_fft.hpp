#pragma once
// The complex cells' convolutions (Eq. 1, 2) as products of spectra, private to avsa_vision:
// per worker, the buffers and FFTW plans of an fw x fh grid, and each Gabor kernel's spectrum.
#include <fftw3.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "avsa/common/fftw.hpp"
#include "avsa/vision/cell_model.hpp"
#include "cell_buffers.hpp"

namespace avsa::vision {

/// Rows or columns per block of a transform's second pass: a block of 16 x 384 complex values
/// (48 KB) stays in cache between gather, transform and use.
inline constexpr int kFftBlock = 16;

/// count (at most kFftBlock) runs of `length` values, run c starting at src + c and stepping by
/// stride, into dst + c * dst_stride, one after the other: up to kFftBlock columns of a
/// row-major grid become contiguous.
void transposeBlock(const fftwf_complex* __restrict src, int stride, int length,
                    fftwf_complex* __restrict dst, int dst_stride, int count);

class GaborTransforms {
 public:
  /// Per-worker buffers and plans of the 2-D transforms, each done as two passes of 1-D
  /// transforms (FFTW_ESTIMATE's 2-D plans for these sizes copy the grid and allocate buffers
  /// on every call, which costs more than the transforms: docs/vision.md, "Cost"). Spectra are kept
  /// transposed (column kx is a contiguous run of fh values), so that the forward transform ends
  /// and the inverse one begins on contiguous columns, and the inverse one ends on image rows.
  struct Worker {
    ComplexBuffer line;              ///< max(fw, fh): one row or column before its transform
    ComplexBuffer grid;              ///< fh x fw after the forward row pass; fw x fh in the inverse
    ComplexBuffer block;             ///< kFftBlock rows of fw, or columns of fh, from grid
    ComplexBuffer block_out;         ///< their transforms
    fftw::FloatPlan row_forward;     ///< line (fw) -> a row of grid
    fftw::FloatPlan column_forward;  ///< block (kFftBlock columns of fh) -> spectrum columns
    fftw::FloatPlan column_inverse;  ///< line (fh) -> a column of grid
    fftw::FloatPlan row_inverse;     ///< block (kFftBlock rows of fw) -> block_out
    cv::Mat padded;                  ///< a reflection-padded channel
  };

  /// What the inverse transforms use of a kernel's spectrum (transposed: fw columns of fh): the
  /// columns that reach spectral_floor of its peak, their values stored one after another.
  struct KernelSpectrum {
    std::vector<int> columns;        ///< in increasing order
    std::vector<std::uint8_t> skip;  ///< per column: 1 where left out
    ComplexBuffer values;            ///< kept column i at values + i fh
  };

  /// Smallest n' >= n of the form 2^a, 3 2^a or 5 2^a with a >= 2. Multiples of 4 keep every row
  /// and column of a buffer on FFTW's 32-byte SIMD alignment (one plan runs on all of them); at
  /// most one factor other than 2 because FFTW's estimated plans for the others run slower than a
  /// longer transform (docs/vision.md, "Cost").
  static int niceSize(int n) {
    for (int m = std::max(n, 4);; ++m) {
      int r = m;
      int twos = 0;
      while (r % 2 == 0) r /= 2, ++twos;
      if (twos >= 2 && (r == 1 || r == 3 || r == 5)) return m;
    }
  }

  /// Plans and buffers for `workers` workers on an fw x fh grid (each from niceSize), and the
  /// spectra of `kernels` (their columns below `spectral_floor` of the peak left out; 0 keeps
  /// all).
  void prepare(int fw, int fh, int workers, const std::vector<GaborKernel>& kernels,
               double spectral_floor);
  [[nodiscard]] Worker& worker(int t) { return workers_[static_cast<std::size_t>(t)]; }

  /// The 2-D DFT of the fh x fw grid whose row y fill(y, row) writes, into out, transposed
  /// (out[kx * fh + ky]).
  template <class FillRow>
  void forward(Worker& f, fftwf_complex* out, FillRow fill) const {
    fftwf_complex* grid = f.grid.get();
    fftwf_complex* line = f.line.get();
    for (int y = 0; y < fh_; ++y) {
      fill(y, line);
      fftwf_execute_dft(f.row_forward.get(), line, grid + static_cast<std::size_t>(y * fw_));
    }
    // Columns in blocks of kFftBlock, each transformed straight into its place in out (a last,
    // narrower block through block_out).
    for (int bx = 0; bx < fw_; bx += kFftBlock) {
      const int bw = std::min(kFftBlock, fw_ - bx);
      transposeBlock(grid + bx, fw_, fh_, f.block.get(), fh_, bw);
      fftwf_complex* dst = out + static_cast<std::size_t>(bx * fh_);
      if (bw == kFftBlock) {
        fftwf_execute_dft(f.column_forward.get(), f.block.get(), dst);
      } else {
        fftwf_execute(f.column_forward.get());
        const auto* from = reinterpret_cast<const float*>(f.block_out.get());
        std::copy_n(from, 2 * static_cast<std::size_t>(bw * fh_), reinterpret_cast<float*>(dst));
      }
    }
  }

  /// |inverse DFT of image * the spectrum of kernel k| / n (both transposed spectra) over the
  /// region (origin x0, y0 in the FFT grid) into mag, and its imaginary part into odd if not
  /// null: the column pass multiplies each column as it transforms it; then only the region's
  /// rows, in blocks, each gathered, transformed and turned into magnitudes while in cache.
  void inverseMagnitude(const fftwf_complex* image, std::size_t k, Worker& f, int x0, int y0,
                        cv::Mat& mag, cv::Mat* odd) const;

 private:
  [[nodiscard]] KernelSpectrum compacted(const fftwf_complex* spectrum,
                                         double spectral_floor) const;
  void inverseRows(const fftwf_complex* grid, const KernelSpectrum& support, Worker& f, int x0,
                   int y0, cv::Mat& mag, cv::Mat* odd) const;

  int fw_ = 0;
  int fh_ = 0;
  std::vector<Worker> workers_;
  std::vector<KernelSpectrum> kernels_;
};

}  // namespace avsa::vision
