#include "cli_main.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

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
    // --help and --version exit 0 with CLI11's own text; every other command-line error is bad
    // input (1), one line in avsa's form naming where to read more.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::string command = "avsa";
    for (const CLI::App* sub = &app; sub != nullptr;) {
      const auto parsed = sub->get_subcommands();
      sub = parsed.empty() ? nullptr : parsed.front();
      if (sub != nullptr) command += " " + sub->get_name();
    }
    std::fprintf(stderr, "avsa: error: %s (%s --help)\n", e.what(), command.c_str());
    return 1;
  } catch (const experiment::Interrupted& e) {
    std::fprintf(stderr, "\navsa: interrupted by signal %d%s; nothing was published\n", e.signal,
                 e.during.empty() ? "" : (" during " + e.during).c_str());
    return 128 + e.signal;
  } catch (const Error& e) {
    std::fprintf(stderr, "avsa: error: %s\n", e.what());
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    // Output paths the user gave (a directory that is a file, no permission): bad input, named
    // by the path first as every other error names its file.
    std::fprintf(stderr, "avsa: error: %s: %s\n", e.path1().string().c_str(),
                 e.code().message().c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "avsa: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}

}  // namespace avsa::tools
