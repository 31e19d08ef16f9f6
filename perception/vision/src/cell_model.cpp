#include "avsa/vision/cell_model.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <mutex>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "avsa/robot/error.hpp"

namespace avsa::vision {
namespace {

/// FFTW's planner is not thread-safe by default (executing plans is); every avsa library that
/// plans single-precision transforms switches it to its thread-safe mode first.
std::mutex& plannerMutex() {
  static std::once_flag once;
  std::call_once(once, [] { fftwf_make_planner_thread_safe(); });
  static std::mutex m;
  return m;
}

struct FftwfFree {
  void operator()(void* p) const { fftwf_free(p); }
};
struct FftwfPlanDestroy {
  void operator()(fftwf_plan_s* p) const {
    const std::lock_guard<std::mutex> lock(plannerMutex());
    fftwf_destroy_plan(p);
  }
};
using ComplexBuffer = std::unique_ptr<fftwf_complex, FftwfFree>;
using Plan = std::unique_ptr<fftwf_plan_s, FftwfPlanDestroy>;

ComplexBuffer allocComplex(std::size_t n) {
  auto* p = static_cast<fftwf_complex*>(fftwf_malloc(sizeof(fftwf_complex) * n));
  if (p == nullptr) throw Error("vision: out of memory for FFT buffers");
  return ComplexBuffer(p);
}

/// Smallest n' >= n whose only prime factors are 2, 3 and 5: FFTW_ESTIMATE plans for these
/// are about twice as fast as for sizes with a factor 7 (measured: 400 x 320 in 0.31 ms,
/// 392 x 315 in 0.64 ms).
int niceFftSize(int n) {
  for (int m = n;; ++m) {
    int r = m;
    for (int p : {2, 3, 5}) {
      while (r % p == 0) r /= p;
    }
    if (r == 1) return m;
  }
}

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
  int ix, iy;
  float w00 = 0, w01 = 0, w10 = 0, w11 = 0;
};

/// Eq. (5) and (6) for one row, the two shifted reads inline (restrict-qualified and not
/// inlined, so that the loops vectorise): o += max(0, fwd - wt h) + max(0, bwd - wt h) +
/// 2 max(0, h - wr q), summed in that order as the map-by-map version did.
[[gnu::noinline]] void inhibitionRow(const float* __restrict f0, const float* __restrict f1,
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
[[gnu::noinline]] void endStoppedRow(const float* __restrict p0, const float* __restrict p1,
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

std::vector<Corner> localMaxima(const cv::Mat& map, double threshold, int margin) {
  std::vector<Corner> out;
  const int m = std::max(margin, 1);
  for (int y = m; y < map.rows - m; ++y) {
    const float* r0 = map.ptr<float>(y - 1);
    const float* r1 = map.ptr<float>(y);
    const float* r2 = map.ptr<float>(y + 1);
    for (int x = m; x < map.cols - m; ++x) {
      const float v = r1[x];
      if (v <= threshold) continue;
      // Strict maximum, with ties broken toward the top-left so that a plateau gives one.
      if (!(v > r0[x - 1] && v > r0[x] && v > r0[x + 1] && v > r1[x - 1] && v >= r1[x + 1] &&
            v >= r2[x - 1] && v >= r2[x] && v >= r2[x + 1])) {
        continue;
      }
      // Quadratic refinement along each axis.
      const double dxx = r1[x - 1] - 2.0 * v + r1[x + 1];
      const double dyy = r0[x] - 2.0 * v + r2[x];
      const double ox =
          dxx < 0.0 ? std::clamp(0.5 * (r1[x - 1] - r1[x + 1]) / dxx, -0.5, 0.5) : 0.0;
      const double oy = dyy < 0.0 ? std::clamp(0.5 * (r0[x] - r2[x]) / dyy, -0.5, 0.5) : 0.0;
      out.push_back({x + ox, y + oy, v, 0.0});
    }
  }
  std::sort(out.begin(), out.end(),
            [](const Corner& a, const Corner& b) { return a.strength > b.strength; });
  return out;
}

struct CellModel::Impl {
  explicit Impl(CellModelParameters p) : params(p) {
    params.validate();
    for (int j = 0; j < params.scales; ++j) {
      for (int i = 0; i < params.orientations; ++i) {
        kernels.emplace_back(params.sigma(j), i * M_PI / params.orientations,
                             params.intensity_scale);
      }
    }
    const double sigma_max = params.sigma(params.scales - 1);
    margin = static_cast<int>(std::ceil(2.0 * params.d * sigma_max)) + 2;
    pad = margin + kernels.back().radius() + 1;
    workers = std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 4);
  }

  /// Plans and kernel spectra for an image size.
  void prepare(int w, int h) {
    if (w == width && h == height) return;
    width = w;
    height = h;
    fw = niceFftSize(w + 2 * pad);
    fh = niceFftSize(h + 2 * pad);
    const auto n = static_cast<std::size_t>(fw * fh);
    spectra.clear();
    buffers.clear();
    results.clear();
    images.clear();
    forward.clear();
    inverse.clear();
    for (int t = 0; t < workers; ++t) {
      buffers.push_back(allocComplex(n));
      results.push_back(allocComplex(n));
    }
    {
      const std::lock_guard<std::mutex> lock(plannerMutex());
      for (int t = 0; t < workers; ++t) {
        fftwf_complex* b = buffers[static_cast<std::size_t>(t)].get();
        fftwf_complex* o = results[static_cast<std::size_t>(t)].get();
        // FFTW_ESTIMATE: the plan (and so every bit of the result) does not depend on timing.
        // Out of place: in-place 2-D plans copy.
        forward.emplace_back(fftwf_plan_dft_2d(fh, fw, b, o, FFTW_FORWARD, FFTW_ESTIMATE));
        inverse.emplace_back(fftwf_plan_dft_2d(fh, fw, b, o, FFTW_BACKWARD, FFTW_ESTIMATE));
      }
    }
    // Kernel spectra: each kernel centred on (0, 0) with wrap-around, transformed once.
    fftwf_complex* b = buffers[0].get();
    for (const GaborKernel& k : kernels) {
      std::fill_n(reinterpret_cast<float*>(b), 2 * n, 0.0f);
      const int r = k.radius();
      for (int y = -r; y <= r; ++y) {
        for (int x = -r; x <= r; ++x) {
          const auto idx = static_cast<std::size_t>(((y + fh) % fh) * fw + (x + fw) % fw);
          b[idx][0] = k.real().at<float>(y + r, x + r);
          b[idx][1] = k.imag().at<float>(y + r, x + r);
        }
      }
      fftwf_execute(forward[0].get());
      ComplexBuffer s = allocComplex(n);
      std::copy_n(reinterpret_cast<float*>(results[0].get()), 2 * n,
                  reinterpret_cast<float*>(s.get()));
      spectra.push_back(std::move(s));
    }
  }

  /// C_{sigma_j, theta_i} of every channel (Eq. 2), each with a margin around the image.
  /// Index: [channel][j * N + i].
  const std::vector<std::vector<cv::Mat>>& complexCells(const std::vector<cv::Mat>& channels) {
    const int nk = static_cast<int>(kernels.size());
    const auto n = static_cast<std::size_t>(fw * fh);
    const int region_w = width + 2 * margin;
    const int region_h = height + 2 * margin;
    // Buffers persist between frames of one size: allocating them per frame costs more than
    // the arithmetic (page faults).
    while (images.size() < channels.size()) images.push_back(allocComplex(n));
    cells.resize(channels.size());
    for (auto& per_channel : cells) {
      per_channel.resize(static_cast<std::size_t>(nk));
      for (auto& m : per_channel) m.create(region_h, region_w, CV_32F);
    }
    auto& out = cells;
    // Forward transforms of the reflection-padded channels.
    for (std::size_t c = 0; c < channels.size(); ++c) {
      cv::Mat padded;
      cv::copyMakeBorder(channels[c], padded, pad, fh - height - pad, pad, fw - width - pad,
                         cv::BORDER_REFLECT_101);
      fftwf_complex* b = buffers[0].get();
      for (int y = 0; y < fh; ++y) {
        const float* row = padded.ptr<float>(y);
        for (int x = 0; x < fw; ++x) {
          b[y * fw + x][0] = row[x];
          b[y * fw + x][1] = 0.0f;
        }
      }
      fftwf_execute(forward[0].get());
      std::copy_n(reinterpret_cast<float*>(results[0].get()), 2 * n,
                  reinterpret_cast<float*>(images[c].get()));
    }
    const int jobs = static_cast<int>(channels.size()) * nk;
    const float scale = 1.0f / static_cast<float>(n);
    const auto work = [&](int t) {
      fftwf_complex* b = buffers[static_cast<std::size_t>(t)].get();
      for (int job = t; job < jobs; job += workers) {
        const int c = job / nk;
        const int k = job % nk;
        const fftwf_complex* img = images[static_cast<std::size_t>(c)].get();
        const fftwf_complex* ker = spectra[static_cast<std::size_t>(k)].get();
        for (std::size_t q = 0; q < n; ++q) {
          b[q][0] = img[q][0] * ker[q][0] - img[q][1] * ker[q][1];
          b[q][1] = img[q][0] * ker[q][1] + img[q][1] * ker[q][0];
        }
        fftwf_execute(inverse[static_cast<std::size_t>(t)].get());
        const fftwf_complex* res = results[static_cast<std::size_t>(t)].get();
        cv::Mat& mag = out[static_cast<std::size_t>(c)][static_cast<std::size_t>(k)];
        for (int y = 0; y < region_h; ++y) {
          const fftwf_complex* row =
              res + static_cast<std::size_t>((y + pad - margin) * fw + pad - margin);
          float* o = mag.ptr<float>(y);
          for (int x = 0; x < region_w; ++x) {
            o[x] = scale * std::sqrt(row[x][0] * row[x][0] + row[x][1] * row[x][1]);
          }
        }
      }
    };
    std::vector<std::thread> threads;
    for (int t = 1; t < workers; ++t) threads.emplace_back(work, t);
    work(0);
    for (auto& th : threads) th.join();
    return out;
  }

  /// Per-worker maps of the end-stopped stage, allocated once per image size.
  struct Scratch {
    cv::Mat inhib;
  };

  /// E_sigma (Eq. 3 to 7 and 9) of one channel at scale j from its C maps (with margin), into e.
  void endStopped(const std::vector<cv::Mat>& c, int j, Scratch& w, cv::Mat& e) const {
    const int n_or = params.orientations;
    const double ds = params.d * params.sigma(j);
    const cv::Size size(width, height);
    std::vector<cv::Mat> c0(static_cast<std::size_t>(n_or));
    for (int i = 0; i < n_or; ++i) {
      c0[static_cast<std::size_t>(i)] =
          c[static_cast<std::size_t>(j * n_or + i)](cv::Rect(margin, margin, width, height));
    }
    w.inhib.create(size, CV_32F);
    cv::Mat& inhib = w.inhib;
    inhib.setTo(0.0f);
    const auto wt = static_cast<float>(params.w_t);
    const auto wr = static_cast<float>(params.w_r);
    for (int i = 0; i < n_or; ++i) {
      const double th = i * M_PI / n_or;
      const cv::Mat& ci = c[static_cast<std::size_t>(j * n_or + i)];
      const cv::Mat& here = c0[static_cast<std::size_t>(i)];
      const cv::Mat& orth = c0[static_cast<std::size_t>((i + n_or / 2) % n_or)];
      // Eq. (5): theta_i and theta_i + 180 deg sample at +-(d sigma cos, d sigma sin).
      // Eq. (6): both theta_i and theta_i + 180 deg contribute the same term. One pass.
      const Shift fwd(ds * std::cos(th), ds * std::sin(th));
      const Shift bwd(-ds * std::cos(th), -ds * std::sin(th));
      for (int y = 0; y < height; ++y) {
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
      const double th = i * M_PI / n_or;
      const cv::Mat& ci = c[static_cast<std::size_t>(j * n_or + i)];
      const cv::Mat& here = c0[static_cast<std::size_t>(i)];
      const double ax = ds * std::sin(th);
      const double ay = -ds * std::cos(th);
      const Shift plus(ax, ay);
      const Shift minus(-ax, -ay);
      const Shift plus2(2 * ax, 2 * ay);
      const Shift minus2(-2 * ax, -2 * ay);
      for (int y = 0; y < height; ++y) {
        const auto [p0, p1] = plus.rows(ci, margin, y);
        const auto [m0, m1] = minus.rows(ci, margin, y);
        const auto [q0, q1] = plus2.rows(ci, margin, y);
        const auto [n0, n1] = minus2.rows(ci, margin, y);
        endStoppedRow(p0, p1, plus, m0, m1, minus, q0, q1, plus2, n0, n1, minus2,
                      here.ptr<float>(y), inhib.ptr<float>(y), e.ptr<float>(y), width);
      }
    }
  }

  /// Moves a corner to the strongest finest-scale E^all within `reach` pixels, sub-pixel.
  void refineOnFinestScale(Corner& c, int reach) const {
    const int cx = static_cast<int>(std::lround(c.x));
    const int cy = static_cast<int>(std::lround(c.y));
    int bx = cx;
    int by = cy;
    float best = -1.0f;
    for (int y = std::max(1, cy - reach); y <= std::min(height - 2, cy + reach); ++y) {
      for (int x = std::max(1, cx - reach); x <= std::min(width - 2, cx + reach); ++x) {
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) > reach * reach) continue;
        const float v = e_fine.at<float>(y, x);
        if (v > best) {
          best = v;
          bx = x;
          by = y;
        }
      }
    }
    if (best <= 0.0f) return;
    const auto at = [&](int x, int y) { return static_cast<double>(e_fine.at<float>(y, x)); };
    const double dxx = at(bx - 1, by) - 2 * best + at(bx + 1, by);
    const double dyy = at(bx, by - 1) - 2 * best + at(bx, by + 1);
    c.x =
        bx + (dxx < 0 ? std::clamp(0.5 * (at(bx - 1, by) - at(bx + 1, by)) / dxx, -0.5, 0.5) : 0.0);
    c.y =
        by + (dyy < 0 ? std::clamp(0.5 * (at(bx, by - 1) - at(bx, by + 1)) / dyy, -0.5, 0.5) : 0.0);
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

  CellModelResult process(const cv::Mat& image, bool keep) {
    const auto& cells = complexCells(channelsOf(image));
    const int n_or = params.orientations;
    const int s = params.scales;
    const int half = std::max(1, (s + 1) / 2);
    CellModelResult r;
    r.c_avg = cv::Mat::zeros(height, width, CV_32F);
    r.e_avg = cv::Mat::zeros(height, width, CV_32F);
    best_scale.create(height, width, CV_32F);
    best_scale.setTo(0.0f);
    best_e.create(height, width, CV_32F);
    best_e.setTo(0.0f);
    // End-stopped cells of every (channel, scale), in parallel.
    const int n_ch = static_cast<int>(cells.size());
    e_sigma.resize(static_cast<std::size_t>(n_ch * s));
    scratch.resize(static_cast<std::size_t>(workers));
    const auto work = [&](int t) {
      for (int job = t; job < n_ch * s; job += workers) {
        endStopped(cells[static_cast<std::size_t>(job / s)], job % s,
                   scratch[static_cast<std::size_t>(t)], e_sigma[static_cast<std::size_t>(job)]);
      }
    };
    std::vector<std::thread> threads;
    for (int t = 1; t < workers; ++t) threads.emplace_back(work, t);
    work(0);
    for (auto& th : threads) th.join();
    // Eq. (8), (10), (11), (12), (13) fused in one pass per scale: no temporaries.
    c_all.create(height, width, CV_32F);
    e_all.create(height, width, CV_32F);
    for (int j = 0; j < s; ++j) {
      const auto sigma = static_cast<float>(params.sigma(j));
      const float c_weight = j < half ? 1.0f / static_cast<float>(half) : 0.0f;
      const float e_weight = 1.0f / static_cast<float>(s);
      for (int y = 0; y < height; ++y) {
        float* ca = c_all.ptr<float>(y);
        float* ea = e_all.ptr<float>(y);
        std::fill_n(ca, width, 0.0f);
        std::fill_n(ea, width, 0.0f);
        for (int ch = 0; ch < n_ch; ++ch) {
          const auto& maps = cells[static_cast<std::size_t>(ch)];
          const float* row[16];
          for (int i = 0; i < n_or; ++i) {
            row[i] = maps[static_cast<std::size_t>(j * n_or + i)].ptr<float>(y + margin) + margin;
          }
          const float* es = e_sigma[static_cast<std::size_t>(ch * s + j)].ptr<float>(y);
          for (int x = 0; x < width; ++x) {
            float c = row[0][x];
            for (int i = 1; i < n_or; ++i) c = std::max(c, row[i][x]);
            ca[x] += c * c;
            ea[x] += es[x] * es[x];
          }
        }
        float* co = r.c_avg.ptr<float>(y);
        float* eo = r.e_avg.ptr<float>(y);
        float* be = best_e.ptr<float>(y);
        float* bs = best_scale.ptr<float>(y);
        for (int x = 0; x < width; ++x) {
          ca[x] = std::sqrt(ca[x]);
          ea[x] = std::sqrt(ea[x]);
          co[x] += c_weight * ca[x];
          eo[x] += e_weight * ea[x];
          if (ea[x] > be[x]) {
            be[x] = ea[x];
            bs[x] = sigma;
          }
        }
      }
      if (j == 0) e_fine = e_all.clone();
      if (keep) {
        r.c_per_scale.push_back(c_all.clone());
        r.e_per_scale.push_back(e_all.clone());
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
    // end-stopped cell lies inside an acute corner by a distance that grows with sigma.
    const int reach = static_cast<int>(std::ceil(params.d * params.sigma(s - 1)));
    for (Corner& c : r.corners) refineOnFinestScale(c, reach);
    for (Corner& c : r.corners) {
      c.scale = best_scale.at<float>(static_cast<int>(std::lround(c.y)),
                                     static_cast<int>(std::lround(c.x)));
    }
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
  std::vector<ComplexBuffer> spectra;
  std::vector<ComplexBuffer> buffers;
  std::vector<ComplexBuffer> results;
  std::vector<ComplexBuffer> images;
  std::vector<std::vector<cv::Mat>> cells;
  std::vector<cv::Mat> e_sigma;
  std::vector<Scratch> scratch;
  cv::Mat c_all;
  cv::Mat e_all;
  cv::Mat best_scale;
  cv::Mat best_e;
  cv::Mat e_fine;
  std::vector<Plan> forward;
  std::vector<Plan> inverse;
};

CellModel::CellModel(CellModelParameters params) : impl_(std::make_unique<Impl>(params)) {}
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
  const auto& cells = m.complexCells(m.channelsOf(rgb));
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
