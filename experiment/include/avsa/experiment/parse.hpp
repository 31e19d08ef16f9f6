#pragma once
// Parsing helpers for command-line values; errors name the option and what was expected.
#include <charconv>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace avsa::experiment {

/// Parses a whole string as a number; empty if it is not one.
template <typename T>
std::optional<T> parseNumber(std::string_view text) {
  T value{};
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

/// "NAME=VALUE" with a numeric value: {NAME, VALUE}; throws avsa::Error naming `option`.
std::pair<std::string, double> parseNamedNumber(const std::string& option, const std::string& spec,
                                                const std::string& example);

/// "WxH" in pixels; throws avsa::Error naming `option`.
std::pair<int, int> parseSize(const std::string& option, const std::string& text);

}  // namespace avsa::experiment
