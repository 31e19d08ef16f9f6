#include "avsa/vision/cell_model.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "avsa/common/error.hpp"
#include "avsa/common/fftw.hpp"
#include "avsa/common/simd.hpp"
#include "cell_buffers.hpp"
#include "corners.hpp"
#include "gabor_fft.hpp"

namespace avsa::vision {
namespace {

/// A bilinear shift: out(y, x) = src(y + m + dy, x + m + dx) for the interior of a map with a
/// margin m on every side (|dx|, |dy| < m), as its integer part and four weights. The row
/// functions below read it inline, so no shifted map is materialised.
struct Shift {
  Shift(double dx, double dy)
      : ix(static_cast<int>(std::floor(dx))), iy(static_cast<int>(std::floor(dy))) {
    const auto fx = static_cast<float>(dx - ix);
    const auto fy = static_cast<float>(dy - iy);
    w00 = (1 - fx) * (1 - fy);
    w01 = fx * (1 - fy);
    w10 = (1 - fx) * fy;
    w11 = fx * fy;
  }
  /// The two source rows that output row y reads, in a map with margin m.
  [[nodiscard]] std::pair<const float*, const float*> rows(const cv::Mat& src, int m, int y) const {
    return {src.ptr<float>(y + m + iy) + m + ix, src.ptr<float>(y + m + iy + 1) + m + ix};
  }
  /// A shift along one axis reads two values, a p[x] + b q[x]: the two taps whose weights are
  /// not zero (the others add exact zeros in the four-tap read).
  struct Pair {
    const float* p;
    const float* q;
    float a, b;
  };
  [[nodiscard]] bool alongOneAxis() const {
    return (w01 == 0 && w11 == 0) || (w10 == 0 && w11 == 0) || (w00 == 0 && w01 == 0);
  }
  [[nodiscard]] Pair pair(const cv::Mat& src, int m, int y) const {
    const auto [r0, r1] = rows(src, m, y);
    if (w01 == 0 && w11 == 0) return {r0, r1, w00, w10};  // vertical
    if (w10 == 0 && w11 == 0) return {r0, r0 + 1, w00, w01};
    return {r1, r1 + 1, w10, w11};
  }
  int ix, iy;
  float w00 = 0, w01 = 0, w10 = 0, w11 = 0;
};

/// The direction of orientation i of n, (cos, sin) of i 180 / n deg, exact at 0 and 90 deg so
/// that the shifts along the axes read two taps, not four.
std::pair<double, double> orientationDirection(int i, int n) {
  if (i == 0) return {1.0, 0.0};
  if (2 * i == n) return {0.0, 1.0};
  const double th = i * M_PI / n;
  return {std::cos(th), std::sin(th)};
}

/// Eq. (5) and (6) for one row, the two shifted reads inline (restrict-qualified and not
/// inlined, so that the loops vectorise): o += max(0, fwd - wt h) + max(0, bwd - wt h) +
/// 2 max(0, h - wr q), summed in that order as the map-by-map version did.
AVSA_ROW_LOOP void inhibitionRow(const float* __restrict f0, const float* __restrict f1,
                                 const Shift& sf, const float* __restrict b0,
                                 const float* __restrict b1, const Shift& sb,
                                 const float* __restrict h, const float* __restrict q, float wt,
                                 float wr, float* __restrict o, int n) {
  const float fa = sf.w00, fb = sf.w01, fc = sf.w10, fd = sf.w11;
  const float ba = sb.w00, bb = sb.w01, bc = sb.w10, bd = sb.w11;
  for (int x = 0; x < n; ++x) {
    const float fwd = fa * f0[x] + fb * f0[x + 1] + fc * f1[x] + fd * f1[x + 1];
    const float bwd = ba * b0[x] + bb * b0[x + 1] + bc * b1[x] + bd * b1[x + 1];
    o[x] = (o[x] + std::max(0.0f, fwd - wt * h[x])) + std::max(0.0f, bwd - wt * h[x]);
  }
  // Eq. (6) in a loop of its own, the factor 2 inside the max (2 max(0, h - wr q) =
  // max(0, 2 h - 2 wr q) exactly: doubling is exact): GCC 12 if-converts neither three max()
  // in one loop body nor a product of a max().
  const float wr2 = 2.0f * wr;
  for (int x = 0; x < n; ++x) o[x] += std::max(0.0f, (h[x] + h[x]) - wr2 * q[x]);
}

/// Eq. (3), (4), (7) and (9) for one row, the four shifted reads (+-a, +-2a) inline: o = max(o,
/// max(0, max(|E^s|, E^d, 0) - inh)), as the map-by-map version computed it.
AVSA_ROW_LOOP void endStoppedRow(const float* __restrict p0, const float* __restrict p1,
                                 const Shift& sp, const float* __restrict m0,
                                 const float* __restrict m1, const Shift& sm,
                                 const float* __restrict q0, const float* __restrict q1,
                                 const Shift& sq, const float* __restrict n0,
                                 const float* __restrict n1, const Shift& sn,
                                 const float* __restrict h, const float* __restrict inh,
                                 float* __restrict o, int n) {
  for (int x = 0; x < n; ++x) {
    const float plus = sp.w00 * p0[x] + sp.w01 * p0[x + 1] + sp.w10 * p1[x] + sp.w11 * p1[x + 1];
    const float minus = sm.w00 * m0[x] + sm.w01 * m0[x + 1] + sm.w10 * m1[x] + sm.w11 * m1[x + 1];
    const float plus2 = sq.w00 * q0[x] + sq.w01 * q0[x + 1] + sq.w10 * q1[x] + sq.w11 * q1[x + 1];
    const float minus2 = sn.w00 * n0[x] + sn.w01 * n0[x + 1] + sn.w10 * n1[x] + sn.w11 * n1[x + 1];
    const float es = plus - minus;                         // Eq. (3), theta_i
    const float ed = h[x] - 0.5f * plus2 - 0.5f * minus2;  // Eq. (4)
    // Eq. (7) for E^s at theta_i and theta_i + 180 deg (sign flipped) and E^d; Eq. (9).
    const float best = std::max({std::abs(es), ed, 0.0f});
    o[x] = std::max(o[x], std::max(0.0f, best - inh[x]));
  }
}

/// inhibitionRow for shifts along one axis (Shift::Pair): the same sums without the zero taps.
AVSA_ROW_LOOP void inhibitionRowPairs(const float* __restrict fp, const float* __restrict fq,
                                      float fa, float fb, const float* __restrict bp,
                                      const float* __restrict bq, float ba, float bb,
                                      const float* __restrict h, const float* __restrict q,
                                      float wt, float wr, float* __restrict o, int n) {
  for (int x = 0; x < n; ++x) {
    const float fwd = fa * fp[x] + fb * fq[x];
    const float bwd = ba * bp[x] + bb * bq[x];
    o[x] = (o[x] + std::max(0.0f, fwd - wt * h[x])) + std::max(0.0f, bwd - wt * h[x]);
  }
  const float wr2 = 2.0f * wr;
  for (int x = 0; x < n; ++x) o[x] += std::max(0.0f, (h[x] + h[x]) - wr2 * q[x]);
}

/// endStoppedRow for shifts along one axis (Shift::Pair).
AVSA_ROW_LOOP void endStoppedRowPairs(const float* __restrict pp, const float* __restrict pq,
                                      float pa, float pb, const float* __restrict mp,
                                      const float* __restrict mq, float ma, float mb,
                                      const float* __restrict qp, const float* __restrict qq,
                                      float qa, float qb, const float* __restrict np,
                                      const float* __restrict nq, float na, float nb,
                                      const float* __restrict h, const float* __restrict inh,
                                      float* __restrict o, int n) {
  for (int x = 0; x < n; ++x) {
    const float plus = pa * pp[x] + pb * pq[x];
    const float minus = ma * mp[x] + mb * mq[x];
    const float plus2 = qa * qp[x] + qb * qq[x];
    const float minus2 = na * np[x] + nb * nq[x];
    const float es = plus - minus;                          // Eq. (3), theta_i
    const float ed = h[x] - 0.5f * plus2 - 0.5f * minus2;   // Eq. (4)
    const float best = std::max({std::abs(es), ed, 0.0f});  // Eq. (7), (9)
    o[x] = std::max(o[x], std::max(0.0f, best - inh[x]));
  }
}

/// m = max(m, a) elementwise.
AVSA_ROW_LOOP void maxInto(const float* __restrict a, float* __restrict m, int n) {
  for (int x = 0; x < n; ++x) m[x] = std::max(m[x], a[x]);
}

/// acc += a^2 elementwise.
AVSA_ROW_LOOP void addSquares(const float* __restrict a, float* __restrict acc, int n) {
  for (int x = 0; x < n; ++x) acc[x] += a[x] * a[x];
}

/// One row of one scale: C^all and E^all become the roots of their sums of squares (Eq. 10,
/// 11); they add to the averages with their weights (Eq. 12, 13); the scale of the strongest
/// E^all so far is kept.
AVSA_ROW_LOOP void finishRow(float* __restrict ca, float* __restrict ea, float sigma,
                             float c_weight, float e_weight, float* __restrict c_avg,
                             float* __restrict e_avg, float* __restrict best_e,
                             float* __restrict best_scale, int n) {
  for (int x = 0; x < n; ++x) {
    ca[x] = std::sqrt(ca[x]);
    ea[x] = std::sqrt(ea[x]);
    c_avg[x] += c_weight * ca[x];
    e_avg[x] += e_weight * ea[x];
    const bool better = ea[x] > best_e[x];
    best_e[x] = better ? ea[x] : best_e[x];
    best_scale[x] = better ? sigma : best_scale[x];
  }
}

}  // namespace

double CellModelParameters::sigmaAverage() const {
  const int half = std::max(1, (scales + 1) / 2);
  double sum = 0.0;
  for (int j = 0; j < half; ++j) sum += sigma(j);
  return sum / half;
}

void CellModelParameters::validate() const {
  const auto fail = [](const std::string& field, const std::string& expected) {
    throw Error("vision parameters: " + field + ": expected " + expected);
  };
  if (orientations < 2 || orientations > 16 || orientations % 2 != 0) {
    fail("orientations", "an even number 2..16 (Eq. 6 pairs orthogonal orientations)");
  }
  if (scales < 1 || scales > 12) fail("scales", "1..12");
  if (!(sigma0 >= 1.0 && sigma0 <= 20.0)) fail("sigma0", "1..20 px");
  if (!(delta_sigma >= 0.0 && delta_sigma <= 10.0)) fail("delta_sigma", "0..10 px");
  if (!(d > 0.0 && d <= 4.0)) fail("d", "0 < d <= 4");
  if (!(w_t >= 0.0) || !(w_r >= 0.0) || !(g >= 0.0)) fail("w_t, w_r, g", "non-negative weights");
  if (!(intensity_scale > 0.0)) fail("intensity_scale", "a positive number");
  if (!(corner_threshold >= 0.0)) fail("corner_threshold", "a non-negative number");
  if (border_margin < 0) fail("border_margin", "a non-negative number of pixels");
  if (subpixel_radius < 0 || subpixel_radius > 32) fail("subpixel_radius", "0..32 px");
  if (!(corner_separation >= 0.0 && corner_separation <= 32.0))
    fail("corner_separation", "0..32 px");
  if (!(spectral_floor >= 0.0 && spectral_floor <= 1e-2)) fail("spectral_floor", "0..0.01");
}

GaborKernel::GaborKernel(double sigma, double theta, double one_norm) {
  const int radius = static_cast<int>(std::ceil(3.5 * sigma));
  const int size = 2 * radius + 1;
  const double k = M_PI / (std::sqrt(2.0) * sigma);  // Eq. (1)
  std::vector<std::complex<double>> gabor(static_cast<std::size_t>(size * size));
  std::vector<double> gauss(gabor.size());
  std::complex<double> gabor_sum = 0.0;
  double gauss_sum = 0.0;
  for (int y = -radius; y <= radius; ++y) {
    for (int x = -radius; x <= radius; ++x) {
      const double g = std::exp(-(x * x + y * y) / (2.0 * sigma * sigma));
      const double phase = k * (x * std::cos(theta) + y * std::sin(theta));
      const auto idx = static_cast<std::size_t>((y + radius) * size + x + radius);
      gabor[idx] = g * std::complex<double>(std::cos(phase), std::sin(phase));
      gauss[idx] = g;
      gabor_sum += gabor[idx];
      gauss_sum += g;
    }
  }
  // Zero integral: subtract the Gaussian scaled by the Gabor's sum; then a fixed one-norm.
  const std::complex<double> c = gabor_sum / gauss_sum;
  double l1 = 0.0;
  for (std::size_t i = 0; i < gabor.size(); ++i) {
    gabor[i] -= c * gauss[i];
    l1 += std::abs(gabor[i]);
  }
  re_.create(size, size, CV_32F);
  im_.create(size, size, CV_32F);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const auto v = gabor[static_cast<std::size_t>(y * size + x)] * (one_norm / l1);
      re_.at<float>(y, x) = static_cast<float>(v.real());
      im_.at<float>(y, x) = static_cast<float>(v.imag());
    }
  }
}

double GaborKernel::sum() const {
  return std::hypot(cv::sum(re_)[0], cv::sum(im_)[0]);
}

double GaborKernel::oneNorm() const {
  cv::Mat mag;
  cv::magnitude(re_, im_, mag);
  return cv::sum(mag)[0];
}

std::array<cv::Mat, 3> opponentChannels(const cv::Mat& rgb) {
  std::array<cv::Mat, 3> out;
  for (auto& m : out) m.create(rgb.size(), CV_32F);
  for (int y = 0; y < rgb.rows; ++y) {
    const auto* p = rgb.ptr<cv::Vec3b>(y);
    float* grey = out[0].ptr<float>(y);
    float* rg = out[1].ptr<float>(y);
    float* by = out[2].ptr<float>(y);
    for (int x = 0; x < rgb.cols; ++x) {
      const float r = p[x][0];
      const float g = p[x][1];
      const float b = p[x][2];
      grey[x] = (r + g + b) / 3.0f;
      rg[x] = 0.5f * (r - g);
      by[x] = 0.5f * (b - 0.5f * (r + g));
    }
  }
  return out;
}

struct CellModel::Impl {
  Impl(CellModelParameters p, int threads) : params(p) {
    params.validate();
    if (threads < 0) throw Error("vision: threads: expected 0 (the machine's cores) or more");
    for (int j = 0; j < params.scales; ++j) {
      for (int i = 0; i < params.orientations; ++i) {
        kernels.emplace_back(params.sigma(j), i * M_PI / params.orientations,
                             params.intensity_scale);
      }
    }
    const double sigma_max = params.sigma(params.scales - 1);
    margin = static_cast<int>(std::ceil(2.0 * params.d * sigma_max)) + 2;
    pad = margin + kernels.back().radius();  // no wrap-around into the region
    workers = std::clamp(
        threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency()), 1, 4);
  }

  /// An upper bound of what prepare() and process() allocate for a w x h image (bytes): the
  /// FFT grids (per channel, per worker, the kernel spectra uncompacted), the margin regions
  /// (per channel and worker, the kept complex cells) and the image-size maps; computed before
  /// anything is allocated, so that an image too large is refused at once.
  [[nodiscard]] double bufferBytes(int w, int h) const {
    const double grid = static_cast<double>(GaborTransforms::niceSize(w + 2 * pad)) *
                        static_cast<double>(GaborTransforms::niceSize(h + 2 * pad));
    const double region = static_cast<double>(w + 2 * margin) * (h + 2 * margin);
    const double pixels = static_cast<double>(w) * h;
    const double n_ch = params.colour ? 3.0 : 1.0;
    const double n_or = params.orientations;
    const double s = params.scales;
    const double nk = static_cast<double>(kernels.size());
    constexpr double kComplex = 8.0;
    constexpr double kFloat = 4.0;
    return kComplex * grid * (n_ch + workers + 1.0 + nk) +
           kFloat * region * (n_ch * n_or + workers * n_or + nk) +
           kFloat * pixels * (2.0 * n_ch * s + 2.0 * s + 2.0 + 2.0 + 2.0 * n_ch + 4.0 * workers);
  }

  /// Plans, kernel spectra and maps for an image size.
  void prepare(int w, int h) {
    if (w == width && h == height) return;
    width = w;
    height = h;
    fw = GaborTransforms::niceSize(w + 2 * pad);
    fh = GaborTransforms::niceSize(h + 2 * pad);
    images.clear();
    // The maps of the old size go with their blocks.
    cells.clear();
    worker_maps.clear();
    odd_fine.clear();
    e_sigma.clear();
    c_max.clear();
    c_scale.clear();
    e_scale.clear();
    best.clear();
    best_scale = cv::Mat();
    best_e = cv::Mat();
    e_fine = cv::Mat();
    blocks.clear();
    fft.prepare(fw, fh, workers, kernels, params.spectral_floor);
  }

  /// Runs job(worker, i) for i < jobs on every worker thread, each taking the next job when it
  /// is free (a worker slowed by other load does fewer). Which worker runs a job does not
  /// change its result: each has the same plans.
  template <class Job>
  void parallelFor(int jobs, Job job) {
    std::atomic<int> next{0};
    const auto run = [&](int t) {
      for (int i = next++; i < jobs; i = next++) job(t, i);
    };
    std::vector<std::thread> threads;
    for (int t = 1; t < std::min(workers, jobs); ++t) threads.emplace_back(run, t);
    run(0);
    for (auto& th : threads) th.join();
  }

  /// C_{sigma_j, theta_i} of every channel (Eq. 2), each with a margin around the image. One job
  /// per (channel, scale) computes the scale's N orientations and then runs
  /// scale_done(worker, channel, j, maps), the N maps, while they are still in cache (the
  /// end-stopped stage). The first `kept` channels' maps stay, index [channel][j * N + i], and
  /// are returned; the others' are the worker's, overwritten by its next job (at 640 x 480 the
  /// 48 maps would take tens of megabytes, and a new place for each map keeps no cache warm).
  template <class ScaleDone>
  std::span<const std::vector<cv::Mat>> complexCells(const std::vector<cv::Mat>& channels,
                                                     std::size_t kept, ScaleDone scale_done) {
    const int nk = static_cast<int>(kernels.size());
    const auto n = static_cast<std::size_t>(fw * fh);
    const int region_w = width + 2 * margin;
    const int region_h = height + 2 * margin;
    const int n_or = params.orientations;
    kept = std::min(kept, channels.size());
    // Buffers persist between frames of one size: allocating them per frame costs more than
    // the arithmetic (page faults).
    while (images.size() < channels.size()) images.push_back(allocComplex(n));
    while (odd_fine.size() < channels.size()) {
      odd_fine.push_back(
          mapsInOneBlock(static_cast<std::size_t>(n_or), region_h, region_w, blocks));
    }
    if (cells.size() < kept) cells.resize(kept);
    for (std::size_t c = 0; c < kept; ++c) {
      if (cells[c].empty())
        cells[c] = mapsInOneBlock(static_cast<std::size_t>(nk), region_h, region_w, blocks);
    }
    while (worker_maps.size() < static_cast<std::size_t>(workers)) {
      worker_maps.push_back(
          mapsInOneBlock(static_cast<std::size_t>(n_or), region_h, region_w, blocks));
    }
    active = channels.size();
    // Forward transforms of the reflection-padded channels.
    parallelFor(static_cast<int>(channels.size()), [&](int t, int c) {
      GaborTransforms::Worker& fwk = fft.worker(t);
      cv::copyMakeBorder(channels[static_cast<std::size_t>(c)], fwk.padded, pad, fh - height - pad,
                         pad, fw - width - pad, cv::BORDER_REFLECT_101);
      fft.forward(fwk, images[static_cast<std::size_t>(c)].get(), [&](int y, fftwf_complex* row) {
        const float* src = fwk.padded.ptr<float>(y);
        for (int x = 0; x < fw; ++x) {
          row[x][0] = src[x];
          row[x][1] = 0.0f;
        }
      });
    });
    // Jobs scale by scale, the finest (the widest spectra, the longest jobs) first, so that the
    // shortest come last when the workers run out of jobs.
    const int n_ch = static_cast<int>(channels.size());
    parallelFor(n_ch * params.scales, [&](int t, int job) {
      const auto c = static_cast<std::size_t>(job % n_ch);
      const int j = job / n_ch;
      const std::span<cv::Mat> maps =
          c < kept ? std::span<cv::Mat>(cells[c]).subspan(static_cast<std::size_t>(j * n_or),
                                                          static_cast<std::size_t>(n_or))
                   : std::span<cv::Mat>(worker_maps[static_cast<std::size_t>(t)]);
      for (int i = 0; i < n_or; ++i) {
        // The finest scale's odd cells too: the sub-pixel corner estimate uses them.
        fft.inverseMagnitude(images[c].get(), static_cast<std::size_t>(j * n_or + i), fft.worker(t),
                             pad - margin, pad - margin, maps[static_cast<std::size_t>(i)],
                             j == 0 ? &odd_fine[c][static_cast<std::size_t>(i)] : nullptr);
      }
      scale_done(t, static_cast<int>(c), j, std::span<const cv::Mat>(maps));
    });
    return {cells.data(), kept};
  }

  /// Per-worker maps of the end-stopped stage, allocated once per image size.
  struct Scratch {
    cv::Mat inhib;
  };

  /// E_sigma (Eq. 3 to 7 and 9) of one channel at scale j from its N C maps (with margin), into
  /// e.
  void endStopped(std::span<const cv::Mat> c, int j, Scratch& w, cv::Mat& e) const {
    const int n_or = params.orientations;
    const double ds = params.d * params.sigma(j);
    const cv::Size size(width, height);
    std::vector<cv::Mat> c0(static_cast<std::size_t>(n_or));
    for (int i = 0; i < n_or; ++i) {
      c0[static_cast<std::size_t>(i)] =
          c[static_cast<std::size_t>(i)](cv::Rect(margin, margin, width, height));
    }
    w.inhib.create(size, CV_32F);
    cv::Mat& inhib = w.inhib;
    inhib.setTo(0.0f);
    const auto wt = static_cast<float>(params.w_t);
    const auto wr = static_cast<float>(params.w_r);
    for (int i = 0; i < n_or; ++i) {
      const auto [cs, sn] = orientationDirection(i, n_or);
      const cv::Mat& ci = c[static_cast<std::size_t>(i)];
      const cv::Mat& here = c0[static_cast<std::size_t>(i)];
      const cv::Mat& orth = c0[static_cast<std::size_t>((i + n_or / 2) % n_or)];
      // Eq. (5): theta_i and theta_i + 180 deg sample at +-(d sigma cos, d sigma sin).
      // Eq. (6): both theta_i and theta_i + 180 deg contribute the same term. One pass.
      const Shift fwd(ds * cs, ds * sn);
      const Shift bwd(-ds * cs, -ds * sn);
      const bool pairs = fwd.alongOneAxis() && bwd.alongOneAxis();
      for (int y = 0; y < height; ++y) {
        if (pairs) {
          const auto f = fwd.pair(ci, margin, y);
          const auto b = bwd.pair(ci, margin, y);
          inhibitionRowPairs(f.p, f.q, f.a, f.b, b.p, b.q, b.a, b.b, here.ptr<float>(y),
                             orth.ptr<float>(y), wt, wr, inhib.ptr<float>(y), width);
          continue;
        }
        const auto [f0, f1] = fwd.rows(ci, margin, y);
        const auto [b0, b1] = bwd.rows(ci, margin, y);
        inhibitionRow(f0, f1, fwd, b0, b1, bwd, here.ptr<float>(y), orth.ptr<float>(y), wt, wr,
                      inhib.ptr<float>(y), width);
      }
    }
    inhib *= params.g;
    e.create(size, CV_32F);
    e.setTo(0.0f);
    for (int i = 0; i < n_or; ++i) {
      const auto [cs, sn] = orientationDirection(i, n_or);
      const cv::Mat& ci = c[static_cast<std::size_t>(i)];
      const cv::Mat& here = c0[static_cast<std::size_t>(i)];
      const double ax = ds * sn;
      const double ay = -ds * cs;
      const Shift plus(ax, ay);
      const Shift minus(-ax, -ay);
      const Shift plus2(2 * ax, 2 * ay);
      const Shift minus2(-2 * ax, -2 * ay);
      const bool pairs = plus.alongOneAxis() && minus.alongOneAxis() && plus2.alongOneAxis() &&
                         minus2.alongOneAxis();
      for (int y = 0; y < height; ++y) {
        if (pairs) {
          const auto p = plus.pair(ci, margin, y);
          const auto mi = minus.pair(ci, margin, y);
          const auto q = plus2.pair(ci, margin, y);
          const auto nn = minus2.pair(ci, margin, y);
          endStoppedRowPairs(p.p, p.q, p.a, p.b, mi.p, mi.q, mi.a, mi.b, q.p, q.q, q.a, q.b, nn.p,
                             nn.q, nn.a, nn.b, here.ptr<float>(y), inhib.ptr<float>(y),
                             e.ptr<float>(y), width);
          continue;
        }
        const auto [p0, p1] = plus.rows(ci, margin, y);
        const auto [m0, m1] = minus.rows(ci, margin, y);
        const auto [q0, q1] = plus2.rows(ci, margin, y);
        const auto [n0, n1] = minus2.rows(ci, margin, y);
        endStoppedRow(p0, p1, plus, m0, m1, minus, q0, q1, plus2, n0, n1, minus2,
                      here.ptr<float>(y), inhib.ptr<float>(y), e.ptr<float>(y), width);
      }
    }
  }

  std::vector<cv::Mat> channelsOf(const cv::Mat& image) {
    if (image.empty() || image.depth() != CV_8U ||
        (image.channels() != 3 && image.channels() != 1)) {
      throw Error("vision: expected an 8-bit RGB or grey image");
    }
    const int min_side = 2 * margin + 2;
    if (image.cols < min_side || image.rows < min_side) {
      throw Error("vision: image " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                  " is smaller than the cell model's " + std::to_string(min_side) + " px");
    }
    if (image.cols != width || image.rows != height) {
      const double bytes = bufferBytes(image.cols, image.rows);
      if (bytes > static_cast<double>(kMaxCellModelBytes)) {
        char b[256];
        std::snprintf(b, sizeof(b),
                      "vision: image %dx%d: the cell model's buffers would take %.1f GB; expected "
                      "an image whose buffers fit in %.0f GB (docs/vision.md, \"Limits\")",
                      image.cols, image.rows, bytes / 1e9,
                      static_cast<double>(kMaxCellModelBytes) / 1e9);
        throw Error(b);
      }
    }
    prepare(image.cols, image.rows);
    std::vector<cv::Mat> channels;
    if (image.channels() == 3) {
      const auto opp = opponentChannels(image);
      channels.push_back(opp[0]);
      if (params.colour) {
        channels.push_back(opp[1]);
        channels.push_back(opp[2]);
      }
    } else {
      cv::Mat grey;
      image.convertTo(grey, CV_32F);
      channels.push_back(grey);
    }
    return channels;
  }

  /// C_sigma of one channel at one scale from its N maps, the strongest orientation at each
  /// pixel (Eq. 8), into m.
  void strongestOrientation(std::span<const cv::Mat> c, cv::Mat& m) const {
    const int n_or = params.orientations;
    for (int y = 0; y < height; ++y) {
      const auto row = [&](int i) {
        return c[static_cast<std::size_t>(i)].ptr<float>(y + margin) + margin;
      };
      float* out = m.ptr<float>(y);
      std::copy_n(row(0), width, out);
      for (int i = 1; i < n_or; ++i) maxInto(row(i), out, width);
    }
  }

  CellModelResult process(const cv::Mat& image, bool keep) {
    const auto channels = channelsOf(image);
    const int n_or = params.orientations;
    const int s = params.scales;
    const int half = std::max(1, (s + 1) / 2);
    // Per (channel, scale): its end-stopped cells and its strongest orientation, computed in
    // the job that computed the scale's complex cells.
    const int n_ch = static_cast<int>(channels.size());
    if (e_sigma.size() < static_cast<std::size_t>(n_ch * s)) {
      e_sigma = mapsInOneBlock(static_cast<std::size_t>(n_ch * s), height, width, blocks);
      c_max = mapsInOneBlock(static_cast<std::size_t>(n_ch * s), height, width, blocks);
    }
    scratch.resize(static_cast<std::size_t>(workers));
    // The grey channel's maps stay when they are asked for (c_grey).
    const auto cells = complexCells(
        channels, keep ? 1 : 0, [&](int t, int ch, int j, std::span<const cv::Mat> maps) {
          const auto at = static_cast<std::size_t>(ch * s + j);
          endStopped(maps, j, scratch[static_cast<std::size_t>(t)], e_sigma[at]);
          strongestOrientation(maps, c_max[at]);
        });
    CellModelResult r;
    r.c_avg = cv::Mat::zeros(height, width, CV_32F);
    r.e_avg = cv::Mat::zeros(height, width, CV_32F);
    if (best.empty()) {
      best = mapsInOneBlock(2, height, width, blocks);
      best_scale = best[0];
      best_e = best[1];
    }
    best_scale.setTo(0.0f);
    best_e.setTo(0.0f);
    // Eq. (10), (11), (12), (13) in bands of rows, in parallel; for each row the scales in
    // order, as one pass over the maps would.
    if (c_scale.empty()) {
      c_scale = mapsInOneBlock(static_cast<std::size_t>(s), height, width, blocks);
      e_scale = mapsInOneBlock(static_cast<std::size_t>(s), height, width, blocks);
    }
    constexpr int kBandRows = 16;
    parallelFor((height + kBandRows - 1) / kBandRows, [&](int /*worker*/, int band) {
      for (int y = band * kBandRows; y < std::min(height, (band + 1) * kBandRows); ++y) {
        for (int j = 0; j < s; ++j) {
          float* ca = c_scale[static_cast<std::size_t>(j)].ptr<float>(y);
          float* ea = e_scale[static_cast<std::size_t>(j)].ptr<float>(y);
          std::fill_n(ca, width, 0.0f);
          std::fill_n(ea, width, 0.0f);
          for (int ch = 0; ch < n_ch; ++ch) {
            const auto at = static_cast<std::size_t>(ch * s + j);
            addSquares(c_max[at].ptr<float>(y), ca, width);  // Eq. (10)
            addSquares(e_sigma[at].ptr<float>(y), ea, width);
          }
          finishRow(ca, ea, static_cast<float>(params.sigma(j)),
                    j < half ? 1.0f / static_cast<float>(half) : 0.0f, 1.0f / static_cast<float>(s),
                    r.c_avg.ptr<float>(y), r.e_avg.ptr<float>(y), best_e.ptr<float>(y),
                    best_scale.ptr<float>(y), width);
        }
      }
    });
    e_fine = e_scale[0];
    if (keep) {
      for (int j = 0; j < s; ++j) {
        r.c_per_scale.push_back(c_scale[static_cast<std::size_t>(j)].clone());
        r.e_per_scale.push_back(e_scale[static_cast<std::size_t>(j)].clone());
        std::vector<cv::Mat> grey;
        for (int i = 0; i < n_or; ++i) {
          grey.push_back(cells[0][static_cast<std::size_t>(j * n_or + i)](
                             cv::Rect(margin, margin, width, height))
                             .clone());
        }
        r.c_grey.push_back(std::move(grey));
      }
    }
    r.corners = localMaxima(r.e_avg, params.corner_threshold, params.border_margin);
    // Detect on the average of all scales, localise on the finest: the peak of a coarse
    // end-stopped cell lies inside an acute corner by a distance that grows with sigma; then
    // Foerstner's estimate from the odd cells, which puts it on the corner itself.
    const int reach = static_cast<int>(std::ceil(params.d * params.sigma(s - 1)));
    for (Corner& c : r.corners) {
      // The scale where E_avg^all peaks (a refined point can land where no scale responds).
      c.scale = best_scale.at<float>(static_cast<int>(std::lround(c.y)),
                                     static_cast<int>(std::lround(c.x)));
      refineOnFinestScale(c, reach, e_fine);
      if (params.subpixel_radius > 0)
        foerstner(c, reach, std::span<const std::vector<cv::Mat>>(odd_fine.data(), active),
                  params.subpixel_radius, margin);
    }
    r.corners = separated(std::move(r.corners), params.corner_separation, width, height);
    return r;
  }

  CellModelParameters params;
  std::vector<GaborKernel> kernels;
  int margin = 0;
  int pad = 0;
  int workers = 1;
  int width = 0;
  int height = 0;
  int fw = 0;
  int fh = 0;
  GaborTransforms fft;                            ///< plans and kernel spectra for this size
  std::vector<ComplexBuffer> images;              ///< each channel's spectrum
  std::vector<std::vector<cv::Mat>> cells;        ///< kept channels' C maps (complexCells)
  std::vector<std::vector<cv::Mat>> worker_maps;  ///< per worker: one job's N C maps
  /// The odd simple cells of the finest scale per channel and orientation (with margin).
  std::vector<std::vector<cv::Mat>> odd_fine;
  std::size_t active = 0;  ///< channels of the current image (cells and odd_fine may hold more)
  std::vector<cv::Mat> e_sigma;  ///< E_sigma per (channel, scale): [channel * S + j]
  std::vector<cv::Mat> c_max;    ///< C_sigma's strongest orientation (Eq. 8), the same index
  std::vector<Scratch> scratch;
  std::vector<cv::Mat> c_scale;  ///< C^all_sigma per scale (Eq. 10, 11)
  std::vector<cv::Mat> e_scale;  ///< E^all_sigma per scale
  cv::Mat best_scale;
  cv::Mat best_e;
  std::vector<cv::Mat> best;  ///< best_scale and best_e in one block
  cv::Mat e_fine;
  std::vector<FloatBlock> blocks;  ///< the memory of the maps above, for this image size
};

CellModel::CellModel(CellModelParameters params, int threads)
    : impl_(std::make_unique<Impl>(params, threads)) {}
CellModel::~CellModel() = default;
CellModel::CellModel(CellModel&&) noexcept = default;
CellModel& CellModel::operator=(CellModel&&) noexcept = default;

CellModelResult CellModel::process(const cv::Mat& rgb, bool keep_per_scale) {
  return impl_->process(rgb, keep_per_scale);
}

const CellModelParameters& CellModel::parameters() const {
  return impl_->params;
}

std::vector<std::vector<cv::Mat>> CellModel::complexCells(const cv::Mat& rgb) {
  Impl& m = *impl_;
  const auto channels = m.channelsOf(rgb);
  const auto cells =
      m.complexCells(channels, channels.size(), [](int, int, int, std::span<const cv::Mat>) {});
  std::vector<std::vector<cv::Mat>> out;
  for (const auto& channel : cells) {
    std::vector<cv::Mat> maps;
    for (const auto& c : channel)
      maps.push_back(c(cv::Rect(m.margin, m.margin, m.width, m.height)));
    out.push_back(std::move(maps));
  }
  return out;
}

}  // namespace avsa::vision
