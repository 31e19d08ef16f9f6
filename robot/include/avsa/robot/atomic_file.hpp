#pragma once
// Writes that either replace a file completely or leave what was there: the data goes to a
// temporary file beside the target, is flushed, then renamed over it.
#include <filesystem>
#include <span>
#include <string_view>

namespace avsa {

/// Writes `bytes` to `path` atomically. Throws avsa::Error naming the path on failure; the
/// previous content of `path`, if any, is then untouched.
void writeFileAtomically(const std::filesystem::path& path, std::span<const unsigned char> bytes);
void writeFileAtomically(const std::filesystem::path& path, std::string_view text);

}  // namespace avsa
