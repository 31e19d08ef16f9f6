#pragma once
// The scenario file's readers shared by its sections (scenario.cpp) and its sounds and rooms
// (scenario_sounds.cpp): the documented ranges (docs/scenario-format.md) and the readers of
// values that more than one section has.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "avsa/common/yaml_reader.hpp"
#include "avsa/sim/scenario.hpp"

namespace avsa::sim::scenario_fields {

using yaml::Reader;

inline std::string fmtNumber(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%g", v);
  return b;
}

// Documented ranges (docs/scenario-format.md): values beyond them are mistakes, and some would
// hold the loop for hours.
inline constexpr double kMaxPositionCm = 2000.0;  // 20 m from the report origin
inline constexpr double kMaxActionS = 600.0;      // one wait or timeout
inline constexpr double kMaxTimelineS = 3600.0;   // the whole timeline
inline constexpr double kMaxSpeedCmS = 1000.0;
inline constexpr double kMaxF0Hz = 20000.0;
inline constexpr double kMinLevelDbSpl = -20.0;
inline constexpr double kMaxLevelDbSpl = 140.0;

/// A position in cm, [x, y, z], each at most kMaxPositionCm in magnitude.
inline Eigen::Vector3d vec3(const Reader& r, const YAML::Node& n, const std::string& field) {
  if (!n || !n.IsSequence() || n.size() != 3) r.fail(n, field, "a list of three numbers [x, y, z]");
  const Eigen::Vector3d v(r.number(n[0], field + "[0]"), r.number(n[1], field + "[1]"),
                          r.number(n[2], field + "[2]"));
  for (int i = 0; i < 3; ++i)
    if (std::abs(v[i]) > kMaxPositionCm)
      r.fail(n[i], field + "[" + std::to_string(i) + "]",
             "at most " + fmtNumber(kMaxPositionCm) + " cm in magnitude");
  return v;
}

/// audio.room (docs/scenario-format.md): the shoebox, its order, absorption, air and tail.
RoomConfig parseRoom(const Reader& r, const YAML::Node& n, const std::string& at = "audio.room");
/// An object's sound: a preset name, or a mapping (a tone, noise, a WAV file, an instrument,
/// speech) with its level and timing. `object` and `body` name it.
SoundSource parseSound(const Reader& r, const YAML::Node& n, const std::string& where,
                       const std::string& object, const std::string& body);
/// A sound's directivity (its pattern and the direction it faces, `position_cm` its source's).
Directivity parseDirectivity(const Reader& r, const YAML::Node& n, const std::string& where,
                             const Eigen::Vector3d& position_cm);

/// timeline: the actions, each checked, with the longest time they can take in all bounded
/// (scenario_timeline.cpp).
std::vector<ScenarioAction> parseTimeline(const Reader& r, const YAML::Node& root,
                                          const Scenario& scenario);

}  // namespace avsa::sim::scenario_fields
