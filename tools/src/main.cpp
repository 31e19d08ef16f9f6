// avsa-full: every command of the avsa CLI (the `avsa` executable runs `avsa audio` itself and
// hands every other command to this one; main_dispatch.cpp).
#include <mujoco/mujoco.h>

#include <CLI/CLI.hpp>
#include <string>

#include "avsa/version.hpp"
#include "cli_main.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app("avsa: audio-visual selective attention on a simulated (or real) SIG humanoid",
               "avsa");
  app.set_version_flag(
      "--version", std::string("avsa ") + avsa::kVersion + " (MuJoCo " + mj_versionString() + ")");
  avsa::tools::configureApp(app);
  avsa::tools::addRenderCommand(app);
  avsa::tools::addAudioSimCommand(app);
  avsa::tools::addVisionCommand(app);
  avsa::tools::addAudioCommand(app);
  avsa::tools::addShapeCommand(app);
  avsa::tools::addRunCommand(app);
  avsa::tools::addBenchCommand(app);
  avsa::tools::addRecordCommand(app);
  avsa::tools::addSweepCommand(app);
  return avsa::tools::runApp(app, argc, argv);
}
