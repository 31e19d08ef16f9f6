#pragma once
// Seeds of every random source (docs/reliability.md, "Checked before any work").
#include <cstdint>
#include <optional>
#include <string_view>

namespace avsa {

/// Seeds are whole numbers 0 to 2^53: the range that a YAML or JSON number, a Python int and the
/// command line all hold exactly. One bound for every front end (scenario files, --seed, --set,
/// sweeps, the Python environment).
inline constexpr std::uint64_t kMaxSeed = 1ULL << 53;

/// A seed written as text: digits only, at most kMaxSeed; nullopt for anything else.
[[nodiscard]] std::optional<std::uint64_t> parseSeed(std::string_view text);

}  // namespace avsa
