// avsa: the command-line front end of the audio-visual selective-attention testbed.
#include <mujoco/mujoco.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "avsa/robot/error.hpp"
#include "avsa/version.hpp"
#include "commands.hpp"
#include "staged_output.hpp"

int main(int argc, char** argv) {
  CLI::App app("avsa: audio-visual selective attention on a simulated (or real) SIG humanoid",
               "avsa");
  app.set_version_flag(
      "--version", std::string("avsa ") + avsa::kVersion + " (MuJoCo " + mj_versionString() + ")");
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "Log debug messages");
  app.parse_complete_callback([&verbose] {
    if (verbose) spdlog::set_level(spdlog::level::debug);
  });
  avsa::tools::addRenderCommand(app);
  avsa::tools::addAudioSimCommand(app);
  avsa::tools::addVisionCommand(app);
  avsa::tools::addAudioCommand(app);
  avsa::tools::addShapeCommand(app);
  avsa::tools::addRunCommand(app);
  avsa::tools::addBenchCommand(app);
  avsa::tools::addRecordCommand(app);
  avsa::tools::addSweepCommand(app);
  spdlog::set_pattern("%^[%l]%$ %v");
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command's own status: 2 an expectation failed, 128 + signal
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every other command-line error is bad input (1), not
    // CLI11's own codes.
    return app.exit(e) == 0 ? 0 : 1;
  } catch (const avsa::tools::Interrupted& e) {
    std::fprintf(stderr, "\navsa: interrupted by signal %d; nothing was published\n", e.signal);
    return 128 + e.signal;
  } catch (const avsa::Error& e) {
    std::fprintf(stderr, "avsa: error: %s\n", e.what());
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    // Output paths the user gave (a directory that is a file, no permission): bad input.
    std::fprintf(stderr, "avsa: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "avsa: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
