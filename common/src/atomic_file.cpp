#include "avsa/common/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <tuple>
#include <utility>

#include "avsa/common/error.hpp"

namespace avsa {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f != nullptr) std::fclose(f);
  }
};

std::string errnoText() {
  return std::strerror(errno);
}

}  // namespace

namespace {

/// Creates a new temporary file beside `path` (same filesystem, so that a rename publishes it)
/// with the usual permissions for outputs; returns its descriptor and name.
std::pair<int, std::filesystem::path> createTemporary(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) {
    throw Error(path.string() + ": cannot write: directory " + dir.string() + " does not exist");
  }
  std::error_code dir_ec;
  if (fs::is_directory(path, dir_ec))
    throw Error(path.string() + ": cannot write: it is a directory (expected a file name)");
  std::string name = path.filename().string();
  name.insert(0, 1, '.');
  name.append(".XXXXXX");
  std::string tmpl = (dir / name).string();
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) throw Error(path.string() + ": cannot create a temporary file: " + errnoText());
  // mkstemp creates 0600; give the file the usual permissions for outputs.
  std::error_code ec;
  fs::permissions(tmpl,
                  fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                      fs::perms::others_read,
                  ec);
  return {fd, fs::path(tmpl)};
}

/// Writes `bytes` to a new temporary file beside `path` and returns its name.
std::filesystem::path writeTemporary(const std::filesystem::path& path,
                                     std::span<const unsigned char> bytes) {
  namespace fs = std::filesystem;
  const auto [fd, tmp] = createTemporary(path);
  std::unique_ptr<std::FILE, FileCloser> f(::fdopen(fd, "wb"));
  if (!f) {
    ::close(fd);
    fs::remove(tmp);
    throw Error(path.string() + ": cannot open a temporary file: " + errnoText());
  }
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f.get()) == bytes.size() &&
                  std::fflush(f.get()) == 0 && ::fsync(fd) == 0;
  const std::string why = ok ? std::string() : errnoText();
  const bool closed = std::fclose(f.release()) == 0;
  if (!ok || !closed) {
    fs::remove(tmp);
    throw Error(path.string() + ": write failed: " + (why.empty() ? errnoText() : why));
  }
  return tmp;
}

void publishTemporary(const std::filesystem::path& tmp, const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw Error(path.string() + ": cannot replace the file: " + ec.message());
  }
}

}  // namespace

void writeFileAtomically(const std::filesystem::path& path, std::span<const unsigned char> bytes) {
  publishTemporary(writeTemporary(path, bytes), path);
}

StagingFile::StagingFile(const std::filesystem::path& target) : target_(target) {
  std::tie(fd_, tmp_) = createTemporary(target);
}

StagingFile::~StagingFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!tmp_.empty()) {
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

void StagingFile::publish() {
  if (tmp_.empty()) throw Error(target_.string() + ": published twice (a bug)");
  const bool synced = ::fsync(fd_) == 0;
  const std::string why = synced ? std::string() : errnoText();
  const bool closed = ::close(fd_) == 0;
  fd_ = -1;
  if (!synced || !closed)
    throw Error(target_.string() + ": write failed: " + (why.empty() ? errnoText() : why));
  publishTemporary(tmp_, target_);  // renames, or removes it and throws
  tmp_.clear();
}

void AtomicFileSet::add(const std::filesystem::path& path, std::span<const unsigned char> bytes) {
  pending_.emplace_back(writeTemporary(path, bytes), path);
}

void AtomicFileSet::add(const std::filesystem::path& path, std::string_view text) {
  add(path, std::span(reinterpret_cast<const unsigned char*>(text.data()), text.size()));
}

void AtomicFileSet::commit() {
  // Every file is written; renames within a directory do not fail for want of space.
  for (const auto& [tmp, path] : pending_) publishTemporary(tmp, path);
  pending_.clear();
}

AtomicFileSet::~AtomicFileSet() {
  for (const auto& [tmp, path] : pending_) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
  }
}

void writeFileAtomically(const std::filesystem::path& path, std::string_view text) {
  writeFileAtomically(path,
                      std::span(reinterpret_cast<const unsigned char*>(text.data()), text.size()));
}

}  // namespace avsa
