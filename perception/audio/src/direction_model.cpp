// Sect. 7.3: the interaural model and directions by auditory epipolar geometry (Eq. 17, 18).
#include "direction_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "avsa/common/simd.hpp"
#include "avsa/robot/sphere_head.hpp"
#include "fast_cosine.hpp"

namespace avsa::audio {
namespace {

/// r[i] = cos(r[i]) for the direction search's residuals, in a loop of its own (vectorised).
AVSA_ROW_LOOP void cosinesInPlace(double* __restrict r, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) r[i] = fastCosine(r[i]);
}

/// c[i], s[i] = cos(x[i]), sin(x[i]), in a loop of its own (vectorised).
AVSA_ROW_LOOP void cosinesAndSines(const double* __restrict x, double* __restrict c,
                                   double* __restrict s, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) fastCosineAndSine(x[i], c[i], s[i]);
}

/// One peak's part of DirectionModel::beside's cost at n trial azimuths, whose transfers are
/// s = level (cos, sin): with the other sound's ratio c, f = (R - c L) / (s - c) and
/// v = L - f, cost += (|v| - expected)^2; infinite where s is within 0.05 of c (near the
/// other sound's direction the two cannot be told apart at this peak). The complex division
/// and |z| by hand: the library's are out-of-line calls (C99's infinity rules, a scaled
/// hypot), and this runs for every peak of a pair in every frame.
AVSA_ROW_LOOP void besideCosts(std::complex<double> left, std::complex<double> right,
                               std::complex<double> c, double expected,
                               const double* __restrict cosines, const double* __restrict sines,
                               const double* __restrict level, double* __restrict cost,
                               std::size_t n) {
  const double nr = right.real() - (c.real() * left.real() - c.imag() * left.imag());
  const double ni = right.imag() - (c.real() * left.imag() + c.imag() * left.real());
  for (std::size_t k = 0; k < n; ++k) {
    const double dr = level[k] * cosines[k] - c.real();
    const double di = level[k] * sines[k] - c.imag();
    const double den2 = dr * dr + di * di;
    // f = num conj(den) / |den|^2
    const double fr = (nr * dr + ni * di) / den2;
    const double fi = (ni * dr - nr * di) / den2;
    const double vr = left.real() - fr;
    const double vi = left.imag() - fi;
    const double e = std::sqrt(vr * vr + vi * vi) - expected;
    cost[k] = den2 < 0.05 * 0.05 ? std::numeric_limits<double>::infinity() : cost[k] + e * e;
  }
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
  const auto score = [&](double h) {
    for (std::size_t i = 0; i < nh; ++i)
      residual[i] = ipd[i] - omega[i] * itd(harmonics[i].f_hz, h);
    cosinesInPlace(residual, nh);
    double s = 0.0;
    for (std::size_t i = 0; i < nh; ++i) s += weight[i] * residual[i];
    return s;
  };
  // Every direction hypothesis is tested on all harmonics together: phase wraps above
  // v / (2 b) are resolved by the harmonics that agree. The 2-degree grid's scores are summed
  // harmonic by harmonic over all its azimuths at once (the loops over azimuths vectorise);
  // on the grid the azimuth falls on a table column, so the lookup is one interpolation in
  // frequency: itd()'s value, bit for bit.
  constexpr std::size_t kGrid = (kAzimuths - 1) / 2 + 1;  // -90, -88, ..., 90
  std::array<double, kGrid> scores{};
  std::array<double, kGrid> r;
  for (std::size_t i = 0; i < nh; ++i) {
    // The last column (90 degrees) has none beside it: itd() there, as for free field.
    const std::size_t from_table = table ? kGrid - 1 : 0;
    for (std::size_t j = 0; j < from_table; ++j) {
      const double t = (1 - wf[i]) * rows[i][2 * j] + wf[i] * rows[i][2 * j + kAzimuths];
      r[j] = ipd[i] - omega[i] * t;
    }
    for (std::size_t j = from_table; j < kGrid; ++j)
      r[j] = ipd[i] - omega[i] * itd(harmonics[i].f_hz, 2.0 * static_cast<double>(j) - 90.0);
    cosinesInPlace(r.data(), kGrid);
    for (std::size_t j = 0; j < kGrid; ++j) scores[j] += weight[i] * r[j];
  }
  const auto best_at =
      static_cast<std::size_t>(std::max_element(scores.begin(), scores.end()) - scores.begin());
  double best = scores[best_at];
  double best_h = 2.0 * static_cast<double>(best_at) - 90.0;
  // Parabolic refinement on the 2-degree grid.
  if (best_at > 0 && best_at + 1 < kGrid) {
    const double sl = scores[best_at - 1];
    const double sr = scores[best_at + 1];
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
  d.theta_deg = 90.0 - best_h;  // H_alpha = 90 - theta (Eq. 18)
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
  double norm = 0.0;
  for (const double e : expected) norm += e * e;
  if (norm <= 0.0) return std::nullopt;
  // The cost of every grid azimuth (-90..90, 1 degree) summed harmonic by harmonic: the
  // inner loops run over the azimuths (they vectorise), the trial transfer s of each from the
  // table's two rows around the harmonic's frequency (on the grid the table needs no
  // interpolation in azimuth).
  constexpr auto kN = static_cast<std::size_t>(kAzimuths);
  std::array<double, kN> cost{};
  std::array<double, kN> phase;
  std::array<double, kN> cosines;
  std::array<double, kN> sines;
  std::array<double, kN> level;
  for (std::size_t i = 0; i < harmonics.size(); ++i) {
    const auto& p = harmonics[i];
    // The other sound's measured R / L where its track has one, else the head model's.
    const std::complex<double> c =
        i < ratio.size() && std::abs(ratio[i]) > 0.0
            ? ratio[i]
            : std::polar(ild(p.f_hz, h_other), 2.0 * M_PI * p.f_hz * itd(p.f_hz, h_other));
    trialTransfers(p.f_hz, phase, level);
    cosinesAndSines(phase.data(), cosines.data(), sines.data(), kN);
    besideCosts(p.bin_left, p.bin_right, c, expected[i], cosines.data(), sines.data(), level.data(),
                cost.data(), kN);
  }
  const auto best_at =
      static_cast<std::size_t>(std::min_element(cost.begin(), cost.end()) - cost.begin());
  const double best = cost[best_at] / norm;
  if (!std::isfinite(best)) return std::nullopt;
  double best_h = static_cast<double>(best_at) - 90.0;
  // Parabolic refinement on the grid.
  if (best_at > 0 && best_at + 1 < kN) {
    const double cl = cost[best_at - 1] / norm;
    const double cr = cost[best_at + 1] / norm;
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

void DirectionModel::trialTransfers(double f_hz, std::array<double, kAzimuths>& phase,
                                    std::array<double, kAzimuths>& level) const {
  const double omega = 2.0 * M_PI * f_hz;
  if (head_ == HeadGeometry::kNone) {
    for (int a = 0; a < kAzimuths; ++a) {
      const auto k = static_cast<std::size_t>(a);
      phase[k] = omega * itd(f_hz, a - 90.0);
      level[k] = 1.0;
    }
    return;
  }
  const double fx = std::clamp(f_hz / kTableStepHz, 0.0, table_freqs - 1.001);
  const int f0 = static_cast<int>(fx);
  const double wf = fx - f0;
  const double* t = itd_table.data() + static_cast<std::size_t>(f0 * kAzimuths);
  const double* g = ild_table.data() + static_cast<std::size_t>(f0 * kAzimuths);
  for (std::size_t k = 0; k < static_cast<std::size_t>(kAzimuths); ++k) {
    phase[k] = omega * ((1 - wf) * t[k] + wf * t[k + kAzimuths]);
    level[k] = (1 - wf) * g[k] + wf * g[k + kAzimuths];
  }
}

}  // namespace avsa::audio
