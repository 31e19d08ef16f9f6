#pragma once
// Subcommands of the avsa CLI. Each registers itself on the app; its callback throws
// avsa::Error for bad input, which main() turns into a message and a non-zero exit.
#include <CLI/CLI.hpp>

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

}  // namespace avsa::tools
