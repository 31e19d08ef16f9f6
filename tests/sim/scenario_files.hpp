#pragma once
// Scenario files written for a test: on the flute/violin scene, with its two plates, and the
// error a file gives when it is loaded.
#include <filesystem>
#include <fstream>
#include <string>

#include "../support/temp_dir.hpp"
#include "avsa/common/error.hpp"
#include "avsa/sim/scenario.hpp"

namespace avsa::sim::test {

/// `text` after a `model:` line naming the flute/violin scene, in this process's folder.
inline std::filesystem::path writeScenario(const std::string& name, const std::string& text) {
  const std::filesystem::path f = avsa::test::processTempDir("avsa_scenario") / name;
  std::ofstream(f) << "model: " << AVSA_MODELS_DIR << "/flute_violin.xml\n" << text;
  return f;
}

/// The violin and the flute at their Table 1 start positions, with their sounds (lines 2-4).
inline const std::string kObjects =
    "objects:\n"
    "  violin: {body: violin, position_cm: [27, -38, 183], sound: violin}\n"
    "  flute: {body: flute, position_cm: [-123, -39, 183], sound: {preset: flute, "
    "level_db_spl: 70}}\n";

/// The message of the avsa::Error that loading the file gives ("" when it loads).
inline std::string loadError(const std::string& name, const std::string& text) {
  try {
    (void)Scenario::load(writeScenario(name, text));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace avsa::sim::test
