#pragma once
// Runs a command as a child process (its output to /dev/null) and returns its exit status and
// resource usage from wait4: for tests and benchmarks that bound a command's memory or time
// its CPU.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

namespace avsa::test {

struct ChildUsage {
  int status = -1;       ///< as waitpid gives it
  double cpu_s = 0.0;    ///< user + system
  long peak_rss_kb = 0;  ///< ru_maxrss
};

/// `output`: where its stdout and stderr go (a file path; /dev/null when empty).
inline ChildUsage runChild(const std::string& exe, const std::vector<std::string>& args,
                           const std::string& output = {}) {
  std::vector<std::string> copy = args;
  std::string path = exe;
  std::vector<char*> argv{path.data()};
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);  // the child must not print what the parent buffered
  const pid_t pid = ::fork();
  if (pid == 0) {
    const char* to = output.empty() ? "/dev/null" : output.c_str();
    std::freopen(to, "w", stdout);
    ::dup2(::fileno(stdout), STDERR_FILENO);
    ::execv(path.c_str(), argv.data());
    ::_exit(127);
  }
  ChildUsage u;
  rusage ru{};
  ::wait4(pid, &u.status, 0, &ru);
  u.cpu_s = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
            1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  u.peak_rss_kb = ru.ru_maxrss;
  return u;
}

}  // namespace avsa::test
