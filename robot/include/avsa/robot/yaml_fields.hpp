#pragma once
// Reading YAML configuration with errors that name the file, the line and the field, the way
// every avsa file format reports bad input.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <set>
#include <string>

namespace avsa::yaml {

/// Loads a file; a missing file or a syntax error becomes avsa::Error naming it (`what` says
/// which kind of file it is, e.g. "knowledge file").
YAML::Node load(const std::filesystem::path& file, const std::string& what);
/// Throws avsa::Error "FILE:LINE: FIELD: expected EXPECTED".
[[noreturn]] void fail(const std::filesystem::path& file, const YAML::Node& node,
                       const std::string& field, const std::string& expected);
[[nodiscard]] double number(const std::filesystem::path& file, const YAML::Node& node,
                            const std::string& field);
[[nodiscard]] std::string text(const std::filesystem::path& file, const YAML::Node& node,
                               const std::string& field);
/// Every key of a mapping must be one of `keys`.
void onlyKeys(const std::filesystem::path& file, const YAML::Node& node, const std::string& where,
              const std::set<std::string>& keys);

}  // namespace avsa::yaml
