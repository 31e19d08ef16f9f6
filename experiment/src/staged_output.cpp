#include "avsa/experiment/staged_output.hpp"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>
#include <string>

#include "avsa/common/error.hpp"

namespace avsa::experiment {
namespace {

namespace fs = std::filesystem;

bool processAlive(long pid) {
  return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
}

}  // namespace

void removeStaleStaging(const fs::path& out) {
  const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  const std::string name = out.filename().string();
  for (const char* kind : {".old-", ".partial-"}) {  // .old first: it may be the only output
    const std::string prefix = name + kind;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string f = e.path().filename().string();
      if (f.rfind(prefix, 0) != 0) continue;
      long pid = 0;
      try {
        std::size_t used = 0;
        pid = std::stol(f.substr(prefix.size()), &used);
        if (used != f.size() - prefix.size()) continue;
      } catch (const std::exception&) {
        continue;
      }
      if (processAlive(pid)) continue;
      std::error_code rm;
      if (std::string(kind) == ".old-" && !fs::exists(out, rm)) {
        fs::rename(e.path(), out, rm);  // killed between the two renames of an older avsa
        if (!rm) continue;
      }
      fs::remove_all(e.path(), rm);
    }
  }
}

void requireDirectoryPath(const fs::path& dir, const std::string& what) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw Error(what + " " + dir.string() +
                ": exists and is not a directory (expected a directory to write)");
  for (fs::path up = fs::absolute(dir).parent_path(); !up.empty(); up = up.parent_path()) {
    if (fs::exists(up, ec)) {
      if (!fs::is_directory(up, ec))
        throw Error(what + " " + dir.string() + ": " + up.string() +
                    " is a file (expected a directory to write in)");
      return;
    }
    if (up == up.parent_path()) return;
  }
}

CreatedDirectory::CreatedDirectory(const fs::path& dir) {
  std::error_code ec;
  for (fs::path p = fs::absolute(dir); !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
    outermost_ = p;
    if (p == p.parent_path()) break;
  }
  fs::create_directories(dir);
}

CreatedDirectory::~CreatedDirectory() {
  if (outermost_.empty()) return;
  std::error_code ec;
  fs::remove_all(outermost_, ec);
}

StagedDirectory::StagedDirectory(const fs::path& out) : out_(fs::absolute(out)) {
  requireDirectoryPath(out, "output");
  if (out_.has_parent_path()) fs::create_directories(out_.parent_path());
  removeStaleStaging(out_);
  staging_ = out_;
  staging_ += ".partial-" + std::to_string(::getpid());
  fs::remove_all(staging_);
  fs::create_directories(staging_);
}

StagedDirectory::~StagedDirectory() {
  if (published_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagedDirectory::publish() {
  std::error_code ec;
  if (fs::exists(out_, ec)) {
    // One step: OUT is the new output and the staging name holds the old one, at every instant
    // either complete; then the old one goes (a kill here leaves a stale staging directory,
    // removed by the next run beside it).
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, out_.c_str(), RENAME_EXCHANGE) != 0)
      throw Error(out_.string() + ": cannot replace it: " + std::strerror(errno));
    published_ = true;
    fs::remove_all(staging_, ec);
    return;
  }
  fs::rename(staging_, out_);
  published_ = true;
}

}  // namespace avsa::experiment
