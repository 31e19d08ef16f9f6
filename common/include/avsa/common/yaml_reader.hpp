#pragma once
// Reading YAML files with errors that name the file, the line and the field, the way every avsa
// file format (scenarios, sweeps, knowledge, backend configs) reports bad input:
// "FILE:LINE: FIELD: expected WHAT".
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <string_view>

namespace avsa::yaml {

/// Loads a file; a missing file, text that is not UTF-8, a syntax error or a key given twice in
/// one mapping becomes avsa::Error naming it (`what` says which kind of file it is, e.g.
/// "knowledge file").
YAML::Node load(const std::filesystem::path& file, const std::string& what);
/// Whether `text` is valid UTF-8 (RFC 3629). A file's bytes are checked by load(); a scalar's
/// value can still hold other bytes through YAML's escapes ("\xff", "\ud800").
[[nodiscard]] bool isUtf8(std::string_view text);
/// Throws avsa::Error "FILE:LINE: FIELD: expected EXPECTED" (" (missing)" for an absent node).
[[noreturn]] void fail(const std::filesystem::path& file, const YAML::Node& node,
                       const std::string& field, const std::string& expected);

/// The field readers of one file. Every error goes through fail(), which names the file, the
/// node's line and the field. Values that came from somewhere other than the file (a `--set`
/// override) have no line there: `origin` says where such a field came from ("--set PATH=VALUE")
/// and the error names that instead.
class Reader {
 public:
  /// For a field (as the readers name it, e.g. "timeline[3].wait"), where its value came from,
  /// or nothing when it is the file's own.
  using Origin = std::function<std::optional<std::string>(const std::string& field)>;

  explicit Reader(std::filesystem::path file, Origin origin = {});
  [[nodiscard]] const std::filesystem::path& file() const { return file_; }

  [[noreturn]] void fail(const YAML::Node& n, const std::string& field,
                         const std::string& expected) const;
  /// "FILE:LINE: FIELD" (or "FILE: --set ...: FIELD"), for a check made later by what consumes
  /// the value (e.g. a room that must hold the robot, known once the model is loaded).
  [[nodiscard]] std::string where(const YAML::Node& n, const std::string& field) const;
  /// A finite number.
  [[nodiscard]] double number(const YAML::Node& n, const std::string& field) const;
  [[nodiscard]] double positive(const YAML::Node& n, const std::string& field) const;
  /// A positive number at most `max` (`unit` names its unit in the message).
  [[nodiscard]] double positive(const YAML::Node& n, const std::string& field, double max,
                                const std::string& unit) const;
  /// A whole number from lo to hi.
  [[nodiscard]] int integer(const YAML::Node& n, const std::string& field, int lo, int hi) const;
  /// A whole number of magnitude at most 9e15 (exact in a double).
  [[nodiscard]] std::int64_t integer(const YAML::Node& n, const std::string& field) const;
  /// A seed: a whole number 0 to kMaxSeed (2^53), read from its text (a double would round
  /// 2^53 + 1 to 2^53).
  [[nodiscard]] std::uint64_t seed(const YAML::Node& n, const std::string& field) const;
  [[nodiscard]] bool boolean(const YAML::Node& n, const std::string& field) const;
  /// A non-empty string.
  [[nodiscard]] std::string text(const YAML::Node& n, const std::string& field) const;
  /// A mapping whose every key is one of `keys`.
  void keys(const YAML::Node& n, const std::string& where, const std::set<std::string>& keys) const;
  /// The same, but an absent or empty (null) node is accepted as an empty mapping.
  void onlyKeys(const YAML::Node& n, const std::string& where,
                const std::set<std::string>& keys) const;

 private:
  std::filesystem::path file_;
  Origin origin_;
};

}  // namespace avsa::yaml
