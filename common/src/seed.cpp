#include "avsa/common/seed.hpp"

namespace avsa {

std::optional<std::uint64_t> parseSeed(std::string_view text) {
  if (text.empty() || text.size() > 16) return std::nullopt;  // 2^53 has 16 digits
  std::uint64_t v = 0;
  for (const char c : text) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + static_cast<std::uint64_t>(c - '0');
  }
  if (v > kMaxSeed) return std::nullopt;
  return v;
}

}  // namespace avsa
