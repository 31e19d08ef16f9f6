// Sect. 7.3: the interaural model and directions by auditory epipolar geometry (Eq. 17, 18).
#include "direction_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "avsa/robot/multiversion.hpp"
#include "avsa/robot/sphere_head.hpp"
#include "fast_cosine.hpp"

namespace avsa::audio {
namespace {

/// |z| as sqrt(re^2 + im^2) (no scaled hypot: the spectra are far from overflow).
double magnitude(std::complex<double> z) {
  return std::sqrt(z.real() * z.real() + z.imag() * z.imag());
}

/// r[i] = cos(r[i]) for the direction search's residuals, in a loop of its own (vectorised).
AVSA_ROW_LOOP void cosinesInPlace(double* __restrict r, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) r[i] = fastCosine(r[i]);
}

}  // namespace

DirectionModel::DirectionModel(const AuditionParameters& p)
    : head_(p.head),
      head_radius_(p.head_radius),
      speed_of_sound_(p.speed_of_sound),
      mic_spacing_(p.mic_spacing),
      max_harmonic_hz_(p.max_harmonic_hz) {
  if (head_ == HeadGeometry::kSphere) buildSphereTable();
}

void DirectionModel::buildSphereTable() {
  const robot::SphereHead head(head_radius_, speed_of_sound_);
  table_freqs = static_cast<int>(max_harmonic_hz_ / kTableStepHz) + 2;
  itd_table.resize(static_cast<std::size_t>(table_freqs * kAzimuths));
  // Azimuth a - 90 deg puts the left ear at incidence a deg and the right at 180 - a deg:
  // one phase delay per incidence 0..180 deg serves both ears.
  std::vector<double> incidence(kAzimuths);
  for (int a = 0; a < kAzimuths; ++a) incidence[static_cast<std::size_t>(a)] = a * M_PI / 180.0;
  std::vector<double> delay(kAzimuths);
  std::vector<std::complex<double>> response(kAzimuths);
  ild_table.resize(itd_table.size());
  for (int fi = 0; fi < table_freqs; ++fi) {
    const double f = std::max(fi * kTableStepHz, 5.0);
    head.phaseDelays(f, incidence, delay);
    head.responses(f, incidence, response);
    for (int a = 0; a < kAzimuths; ++a) {
      const auto l = static_cast<std::size_t>(a);
      const auto r = static_cast<std::size_t>(kAzimuths - 1 - a);
      itd_table[static_cast<std::size_t>(fi * kAzimuths + a)] = delay[l] - delay[r];
      ild_table[static_cast<std::size_t>(fi * kAzimuths + a)] =
          std::abs(response[r]) / std::max(1e-12, std::abs(response[l]));
    }
  }
}

/// A table over (frequency, azimuth) read at f, h_deg: bilinear.
double DirectionModel::lookup(const std::vector<double>& table, double f, double h_deg) const {
  const double fx = std::clamp(f / kTableStepHz, 0.0, table_freqs - 1.001);
  const double ax = std::clamp(h_deg + 90.0, 0.0, kAzimuths - 1.001);
  const int f0 = static_cast<int>(fx);
  const int a0 = static_cast<int>(ax);
  const double wf = fx - f0;
  const double wa = ax - a0;
  const auto t = [&](int fi, int ai) {
    return table[static_cast<std::size_t>(fi * kAzimuths + ai)];
  };
  return (1 - wf) * ((1 - wa) * t(f0, a0) + wa * t(f0, a0 + 1)) +
         wf * ((1 - wa) * t(f0 + 1, a0) + wa * t(f0 + 1, a0 + 1));
}

/// |R| / |L| for a source at h_deg (1 without a head model).
double DirectionModel::ild(double f, double h_deg) const {
  return head_ == HeadGeometry::kNone ? 1.0 : lookup(ild_table, f, h_deg);
}

/// Interaural time difference (tau_L - tau_R, s) for azimuth h (deg, positive right).
double DirectionModel::itd(double f, double h_deg) const {
  if (head_ == HeadGeometry::kNone) {
    return mic_spacing_ * std::sin(h_deg * M_PI / 180.0) / speed_of_sound_;  // Eq. (18)
  }
  return lookup(itd_table, f, h_deg);
}

std::optional<Direction> DirectionModel::of(const std::vector<Peak>& harmonics) const {
  if (harmonics.empty()) return std::nullopt;
  double total = 0.0;
  for (const auto& p : harmonics) total += p.amplitude;
  if (total <= 0.0) return std::nullopt;
  // Per harmonic: the IPD (Eq. 17; the cosine needs no wrapping), 2 pi f and the weight.
  const std::size_t nh = harmonics.size();
  std::vector<double> scratch(5 * nh);
  double* ipd = scratch.data();
  double* omega = ipd + nh;
  double* weight = omega + nh;
  double* residual = weight + nh;
  double* wf = residual + nh;           // the table's weight of the row above f
  std::vector<const double*> rows(nh);  // the table's row below f
  const bool table = head_ == HeadGeometry::kSphere;
  for (std::size_t i = 0; i < nh; ++i) {
    ipd[i] = harmonics[i].phase_right - harmonics[i].phase_left;
    omega[i] = 2.0 * M_PI * harmonics[i].f_hz;
    weight[i] = harmonics[i].amplitude;
    if (table) {
      const double fx = std::clamp(harmonics[i].f_hz / kTableStepHz, 0.0, table_freqs - 1.001);
      const int f0 = static_cast<int>(fx);
      wf[i] = fx - f0;
      rows[i] = itd_table.data() + static_cast<std::size_t>(f0 * kAzimuths);
    }
  }
  const auto sum = [&] {
    cosinesInPlace(residual, nh);
    double s = 0.0;
    for (std::size_t i = 0; i < nh; ++i) s += weight[i] * residual[i];
    return s;
  };
  const auto score = [&](double h) {
    for (std::size_t i = 0; i < nh; ++i)
      residual[i] = ipd[i] - omega[i] * itd(harmonics[i].f_hz, h);
    return sum();
  };
  // On the 2-degree grid the azimuth falls on a table column (itd()'s weight in azimuth is
  // 0 there), so the lookup is one interpolation in frequency: the same value, bit for bit.
  const auto scoreOnGrid = [&](double h) {
    const auto a = static_cast<std::size_t>(h + 90.0);
    if (!table || a + 1 >= static_cast<std::size_t>(kAzimuths)) return score(h);
    for (std::size_t i = 0; i < nh; ++i) {
      const double t = (1 - wf[i]) * rows[i][a] + wf[i] * rows[i][a + kAzimuths];
      residual[i] = ipd[i] - omega[i] * t;
    }
    return sum();
  };
  // Every direction hypothesis is tested on all harmonics together: phase wraps above
  // v / (2 b) are resolved by the harmonics that agree.
  double best_h = 0.0;
  double best = -1e300;
  for (double h = -90.0; h <= 90.0; h += 2.0) {
    const double s = scoreOnGrid(h);
    if (s > best) {
      best = s;
      best_h = h;
    }
  }
  // Parabolic refinement on the 2-degree grid.
  if (best_h > -90.0 && best_h < 90.0) {
    const double sl = scoreOnGrid(best_h - 2.0);
    const double sr = scoreOnGrid(best_h + 2.0);
    const double den = sl - 2.0 * best + sr;
    if (den < 0.0) {
      const double off = std::clamp(0.5 * (sl - sr) / den, -1.0, 1.0) * 2.0;
      const double h = best_h + off;
      const double s = score(h);
      if (s >= best - 1e-12 * std::abs(best)) {
        best = std::max(best, s);
        best_h = h;
      }
    }
  }
  Direction d;
  d.h_alpha_deg = best_h;
  d.theta_deg = 90.0 - best_h;  // H_alpha = 90 - theta (DESIGN.md section 3)
  d.confidence = std::max(0.0, best / total);
  d.harmonics_used = static_cast<int>(harmonics.size());
  return d;
}

/// The direction of a sound whose peaks also hold another sound (an octave pair) of known
/// right / left ratio c at each peak (`ratio`, measured from its frames alone; where unknown,
/// the head model's for its direction h_other) and expected amplitude `expected`. At each
/// peak (raw bins) L = v + f and R = c v + s f with s = ILD(f, h) exp(i omega ITD(f, h)) for a
/// trial direction h of this sound: f = (R - c L) / (s - c) cancels the other sound exactly
/// and v = L - f; the direction is the one whose v has the expected amplitudes (least
/// squares, 1-degree grid, parabolic refinement).
std::optional<Direction> DirectionModel::beside(const std::vector<Peak>& harmonics,
                                                const std::vector<double>& expected,
                                                const std::vector<std::complex<double>>& ratio,
                                                double h_other) const {
  if (harmonics.size() < 2 || harmonics.size() != expected.size()) return std::nullopt;
  using C = std::complex<double>;
  std::vector<C> left(harmonics.size());
  std::vector<C> right(harmonics.size());
  std::vector<C> s_other(harmonics.size());
  double norm = 0.0;
  for (std::size_t i = 0; i < harmonics.size(); ++i) {
    const auto& p = harmonics[i];
    left[i] = p.bin_left;
    right[i] = p.bin_right;
    // The other sound's measured R / L where its track has one, else the head model's.
    s_other[i] = i < ratio.size() && std::abs(ratio[i]) > 0.0
                     ? ratio[i]
                     : std::polar(ild(p.f_hz, h_other), 2.0 * M_PI * p.f_hz * itd(p.f_hz, h_other));
    norm += expected[i] * expected[i];
  }
  if (norm <= 0.0) return std::nullopt;
  const auto cost = [&](double h) {
    double c = 0.0;
    for (std::size_t i = 0; i < harmonics.size(); ++i) {
      const double f_hz = harmonics[i].f_hz;
      const C s = std::polar(ild(f_hz, h), 2.0 * M_PI * f_hz * itd(f_hz, h));
      const C den = s - s_other[i];
      // Near the other sound's direction the two cannot be told apart at this peak.
      const double den2 = std::norm(den);
      if (den2 < 0.05 * 0.05) return std::numeric_limits<double>::infinity();
      // By hand: the library's complex division and |z| are out-of-line calls (C99's
      // infinity rules, a scaled hypot), and this cost runs 183 times per frame of a pair.
      const C num = right[i] - s_other[i] * left[i];
      const C f = num * std::conj(den) / den2;
      const double e = magnitude(left[i] - f) - expected[i];
      c += e * e;
    }
    return c / norm;
  };
  double best_h = 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (double h = -90.0; h <= 90.0; h += 1.0) {
    const double c = cost(h);
    if (c < best) {
      best = c;
      best_h = h;
    }
  }
  if (!std::isfinite(best)) return std::nullopt;
  if (best_h > -90.0 && best_h < 90.0) {
    const double cl = cost(best_h - 1.0);
    const double cr = cost(best_h + 1.0);
    const double den = cl - 2.0 * best + cr;
    if (std::isfinite(cl) && std::isfinite(cr) && den > 0.0)
      best_h += std::clamp(0.5 * (cl - cr) / den, -0.5, 0.5);
  }
  Direction d;
  d.h_alpha_deg = best_h;
  d.theta_deg = 90.0 - best_h;
  d.confidence = std::clamp(1.0 - best, 0.0, 1.0);
  d.harmonics_used = static_cast<int>(harmonics.size());
  return d;
}

}  // namespace avsa::audio
