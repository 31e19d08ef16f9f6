#include "cli_main.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <exception>
#include <filesystem>

#include "avsa/common/error.hpp"
#include "avsa/experiment/staged_output.hpp"

namespace avsa::tools {

void configureApp(CLI::App& app) {
  app.require_subcommand(1);
  app.add_flag_callback(
      "-v,--verbose", [] { spdlog::set_level(spdlog::level::debug); }, "Log debug messages");
  spdlog::set_pattern("%^[%l]%$ %v");
}

int runApp(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command's own status: 2 an expectation failed, 128 + signal
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every other command-line error is bad input (1), not
    // CLI11's own codes.
    return app.exit(e) == 0 ? 0 : 1;
  } catch (const experiment::Interrupted& e) {
    std::fprintf(stderr, "\navsa: interrupted by signal %d%s; nothing was published\n", e.signal,
                 e.during.empty() ? "" : (" during " + e.during).c_str());
    return 128 + e.signal;
  } catch (const Error& e) {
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

}  // namespace avsa::tools
