#pragma once
// A scratch directory per test process: PREFIX_PID under the system's temp directory, created
// empty on first use and removed with everything in it when the process exits, so that test
// runs leave nothing behind (a run killed by a signal can still leave one; the next process
// with that PID empties it first).
#include <unistd.h>

#include <filesystem>
#include <map>
#include <string>
#include <system_error>
#include <utility>

namespace avsa::test {

class RemovedAtExit {
 public:
  explicit RemovedAtExit(std::filesystem::path p) : path_(std::move(p)) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~RemovedAtExit() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  RemovedAtExit(const RemovedAtExit&) = delete;
  RemovedAtExit& operator=(const RemovedAtExit&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// This process's directory for `prefix`.
inline const std::filesystem::path& processTempDir(const std::string& prefix) {
  static std::map<std::string, RemovedAtExit> dirs;  // destroyed, and so removed, at exit
  auto it = dirs.find(prefix);
  if (it == dirs.end()) {
    it = dirs.emplace(std::piecewise_construct, std::forward_as_tuple(prefix),
                      std::forward_as_tuple(std::filesystem::temp_directory_path() /
                                            (prefix + "_" + std::to_string(::getpid()))))
             .first;
  }
  return it->second.path();
}

}  // namespace avsa::test
