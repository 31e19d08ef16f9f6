#pragma once
// What both avsa executables do around their commands: the common flags, and turning errors
// into messages and exit statuses (0 success, 1 bad input, 2 an expectation failed, 3 a bug,
// 128 + signal when interrupted).
#include <CLI/CLI.hpp>
#include <string>

namespace avsa::tools {

/// The avsa application with its common flags (-v); commands are added by the caller.
void configureApp(CLI::App& app);
/// Parses and runs; returns the process's exit status.
int runApp(CLI::App& app, int argc, char** argv);

}  // namespace avsa::tools
