// avsa: the command-line front end of the audio-visual selective-attention testbed.
//
// `avsa audio` runs here, in an executable that links only what audition needs; every other
// command is handed, arguments unchanged, to avsa-full beside this executable (exec: the same
// process, so its exit status and signals are the command's own). The full set of libraries
// (MuJoCo, OSMesa's LLVM, OpenCV's codecs with GDAL and FFmpeg) takes longer to load than the
// analysis of a minute of sound (docs/audition.md, "avsa audio end to end").
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string_view>

#include "cli_main.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  int command = 1;  // the first argument that is not an option names the command
  while (command < argc && argv[command][0] == '-') ++command;
  if (command < argc && std::string_view(argv[command]) == "audio") {
    CLI::App app("avsa: audio-visual selective attention on a simulated (or real) SIG humanoid",
                 "avsa");
    avsa::tools::configureApp(app);
    avsa::tools::addAudioCommand(app);
    return avsa::tools::runApp(app, argc, argv);
  }
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const auto full =
      (ec ? std::filesystem::path(argv[0]).parent_path() : self.parent_path()) / "avsa-full";
  ::execv(full.c_str(), argv);
  std::fprintf(stderr, "avsa: internal error: cannot run %s: %s\n", full.c_str(),
               std::strerror(errno));
  return 3;
}
