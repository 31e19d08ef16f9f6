#pragma once
// Running a command line in the tests of the avsa executable: its exit status and what it
// printed (stdout and stderr together).
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <memory>
#include <string>

namespace avsa::test {

struct CliResult {
  int status = -1;     ///< the exit status, -1 when it did not exit normally
  std::string output;  ///< stdout and stderr together
};

inline CliResult runCommand(const std::string& command) {
  const std::string cmd = command + " 2>&1";
  CliResult r;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(cmd.c_str(), "r"), ::pclose);
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe.get()) != nullptr) r.output += buf.data();
  const int raw = ::pclose(pipe.release());
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

}  // namespace avsa::test
