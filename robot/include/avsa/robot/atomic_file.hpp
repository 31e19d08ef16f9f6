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
