#pragma once
// A cosine (and sine) of inline arithmetic only, for the direction searches' inner loops.
#include <cmath>

namespace avsa::audio {
namespace detail {

/// x reduced to r in [-pi, pi] (rounding by the 1.5 * 2^52 shift: no library call), halved.
inline double halfReduced(double x) {
  constexpr double kShift = 6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
  const double turns = (x * (0.5 / M_PI) + kShift) - kShift;
  return 0.5 * (x - 2.0 * M_PI * turns);
}

/// cos y for |y| <= pi / 2 from y^2: the Taylor series to degree 12 (first omitted term below
/// 7e-9).
inline double cosineOfHalf(double y2) {
  return 1.0 + y2 * (-1.0 / 2 +
                     y2 * (1.0 / 24 +
                           y2 * (-1.0 / 720 + y2 * (1.0 / 40320 + y2 * (-1.0 / 3628800 +
                                                                        y2 * (1.0 / 479001600))))));
}

}  // namespace detail

/// cos(x) to within 2e-8 for |x| < 1e6 (the direction search evaluates some 1600 per frame, and
/// a loop over this vectorises where one over std::cos is a chain of library calls): x is
/// reduced to r in [-pi, pi], then cos r = 2 cos^2(r / 2) - 1.
inline double fastCosine(double x) {
  const double y = detail::halfReduced(x);
  const double c = detail::cosineOfHalf(y * y);
  return 2.0 * c * c - 1.0;
}

/// cos(x) and sin(x) together, each to within 2e-8 for |x| < 1e6: one reduction as in
/// fastCosine to y = r / 2, then cos r = 2 cos^2 y - 1 and sin r = 2 sin y cos y with the
/// Taylor series of sin y to degree 13 (first omitted term below 7e-10 for |y| <= pi / 2).
inline void fastCosineAndSine(double x, double& cosine, double& sine) {
  const double y = detail::halfReduced(x);
  const double y2 = y * y;
  const double c = detail::cosineOfHalf(y2);
  const double s =
      y * (1.0 +
           y2 * (-1.0 / 6 +
                 y2 * (1.0 / 120 +
                       y2 * (-1.0 / 5040 + y2 * (1.0 / 362880 + y2 * (-1.0 / 39916800 +
                                                                      y2 * (1.0 / 6227020800)))))));
  cosine = 2.0 * c * c - 1.0;
  sine = 2.0 * s * c;
}

}  // namespace avsa::audio
