#pragma once
// Subcommands of the avsa CLI. Each registers itself on the app; its callback throws
// avsa::Error for bad input, which main() turns into a message and a non-zero exit.
#include <CLI/CLI.hpp>
#include <string>

#include "avsa/common/seed.hpp"

namespace avsa::tools {

void addRenderCommand(CLI::App& app);
void addAudioSimCommand(CLI::App& app);
void addVisionCommand(CLI::App& app);
void addAudioCommand(CLI::App& app);
void addShapeCommand(CLI::App& app);
void addRunCommand(CLI::App& app);
void addBenchCommand(CLI::App& app);
void addRecordCommand(CLI::App& app);
void addSweepCommand(CLI::App& app);

/// --seed's check: the one bound of every seed (kMaxSeed), applied to the text before
/// CLI11 converts it (which would take -1 as 2^64 - 1 and saturate beyond).
inline CLI::Validator seedCheck() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        return parseSeed(text) ? "" : "expected a whole number from 0 to 2^53, got '" + text + "'";
      },
      "0..2^53");
}

}  // namespace avsa::tools
