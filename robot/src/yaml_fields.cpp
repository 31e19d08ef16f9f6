#include "avsa/robot/yaml_fields.hpp"

#include "avsa/robot/error.hpp"

namespace avsa::yaml {

YAML::Node load(const std::filesystem::path& file, const std::string& what) {
  try {
    return YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    throw Error(file.string() + ": cannot read the " + what);
  } catch (const YAML::ParserException& e) {
    throw Error(file.string() + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax: " + e.msg);
  }
}

void fail(const std::filesystem::path& file, const YAML::Node& node, const std::string& field,
          const std::string& expected) {
  const auto m = node.Mark();
  const std::string line = m.line >= 0 ? ":" + std::to_string(m.line + 1) : "";
  throw Error(file.string() + line + ": " + field + ": expected " + expected);
}

double number(const std::filesystem::path& file, const YAML::Node& n, const std::string& field) {
  try {
    if (n && n.IsScalar()) return n.as<double>();
  } catch (const YAML::Exception&) {
  }
  fail(file, n, field, "a number");
}

std::string text(const std::filesystem::path& file, const YAML::Node& n, const std::string& field) {
  if (!n || !n.IsScalar() || n.as<std::string>().empty())
    fail(file, n, field, "a non-empty string");
  return n.as<std::string>();
}

void onlyKeys(const std::filesystem::path& file, const YAML::Node& node, const std::string& where,
              const std::set<std::string>& keys) {
  for (const auto& kv : node) {
    const auto k = kv.first.as<std::string>();
    if (keys.count(k) == 0)
      fail(file, kv.first, where + "." + k, "one of the known keys (unknown key)");
  }
}

}  // namespace avsa::yaml
