#pragma once
// How the run's report writes numbers (table1.md/csv, report.html, the checks' details).
#include <cmath>
#include <cstdio>
#include <string>

#include <Eigen/Core>

namespace avsa::experiment::report {

/// One decimal: "12.3".
inline std::string fmt1(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.1f", v);
  return b;
}

/// Three decimals: "0.042".
inline std::string fmt3(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.3f", v);
  return b;
}

/// A position in whole units: "(12,-3,180)".
inline std::string triple(const Eigen::Vector3d& v) {
  char b[64];
  std::snprintf(b, sizeof(b), "(%.0f,%.0f,%.0f)", v.x(), v.y(), v.z());
  return b;
}

/// |a - b| of two angles in degrees, wrapped to at most 180.
inline double angleDiff(double a, double b) {
  return std::abs(std::remainder(a - b, 360.0));
}

}  // namespace avsa::experiment::report
