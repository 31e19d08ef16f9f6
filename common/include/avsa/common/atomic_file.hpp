#pragma once
// Writes that either replace a file completely or leave what was there: the data goes to a
// temporary file beside the target, is flushed, then renamed over it.
#include <filesystem>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

namespace avsa {

/// Writes `bytes` to `path` atomically. Throws avsa::Error naming the path on failure; the
/// previous content of `path`, if any, is then untouched.
void writeFileAtomically(const std::filesystem::path& path, std::span<const unsigned char> bytes);
void writeFileAtomically(const std::filesystem::path& path, std::string_view text);

/// A new, empty temporary file beside `target` (same directory, so a rename publishes it),
/// for output written piece by piece. publish() flushes it to disk and renames it over the
/// target; unpublished, it is removed with this object. Throws avsa::Error naming the target.
class StagingFile {
 public:
  explicit StagingFile(const std::filesystem::path& target);
  ~StagingFile();
  StagingFile(const StagingFile&) = delete;
  StagingFile& operator=(const StagingFile&) = delete;
  [[nodiscard]] int fd() const { return fd_; }
  [[nodiscard]] const std::filesystem::path& path() const { return tmp_; }
  void publish();

 private:
  std::filesystem::path target_;
  std::filesystem::path tmp_;
  int fd_ = -1;
};

/// Outputs that appear together or not at all: add() writes each to a temporary file beside
/// its target (throwing avsa::Error as writeFileAtomically does); commit() renames them all
/// into place. Files not committed are removed with the set, and their targets stay as they
/// were.
class AtomicFileSet {
 public:
  AtomicFileSet() = default;
  ~AtomicFileSet();
  AtomicFileSet(const AtomicFileSet&) = delete;
  AtomicFileSet& operator=(const AtomicFileSet&) = delete;
  void add(const std::filesystem::path& path, std::span<const unsigned char> bytes);
  void add(const std::filesystem::path& path, std::string_view text);
  void commit();

 private:
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> pending_;  // tmp, target
};

}  // namespace avsa
