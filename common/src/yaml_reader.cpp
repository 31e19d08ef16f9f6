#include "avsa/common/yaml_reader.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "avsa/common/error.hpp"
#include "avsa/common/seed.hpp"

namespace avsa::yaml {
namespace {

/// The 1-based line of the first byte that is not valid UTF-8 (RFC 3629: no overlong forms, no
/// surrogates, nothing above U+10FFFF), or 0.
int invalidUtf8Line(std::string_view s) {
  int line = 1;
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == '\n') ++line;
    std::size_t n = 0;
    unsigned lo = 0x80;  // the second byte's range
    unsigned hi = 0xBF;
    if (c < 0x80) {
      n = 1;
    } else if (c >= 0xC2 && c <= 0xDF) {
      n = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      n = 3;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      n = 4;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    } else {
      return line;
    }
    if (i + n > s.size()) return line;
    for (std::size_t k = 1; k < n; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      if (k == 1 ? (b < lo || b > hi) : (b & 0xC0) != 0x80) return line;
    }
    i += n;
  }
  return 0;
}

}  // namespace

bool isUtf8(std::string_view text) {
  return invalidUtf8Line(text) == 0;
}

namespace {

int lineOf(const YAML::Node& n) {
  try {
    return n.Mark().line + 1;
  } catch (const YAML::Exception&) {
    return 0;
  }
}

/// Every mapping key is a plain value, and no key appears twice in one mapping (yaml-cpp keeps
/// the first silently).
void checkKeys(const std::filesystem::path& file, const YAML::Node& n, const std::string& where) {
  if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i)
      checkKeys(file, n[i], where + "[" + std::to_string(i) + "]");
  } else if (n.IsMap()) {
    std::map<std::string, int> seen;
    for (const auto& kv : n) {
      if (!kv.first.IsScalar())
        fail(file, kv.first, where.empty() ? "a key" : where + ": a key",
             "a plain name, not a list or mapping");
      const auto k = kv.first.as<std::string>();
      const std::string field = where.empty() ? k : where + "." + k;
      const auto [it, fresh] = seen.emplace(k, lineOf(kv.first));
      if (!fresh)
        fail(file, kv.first, field,
             "each key once in a mapping (also at line " + std::to_string(it->second) + ")");
      checkKeys(file, kv.second, field);
    }
  }
}

}  // namespace

YAML::Node load(const std::filesystem::path& file, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw Error(file.string() + ": expected a " + what + ", not a directory");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": cannot read the " + what);
  std::ostringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  if (const int line = invalidUtf8Line(text))
    throw Error(file.string() + ":" + std::to_string(line) + ": expected UTF-8 text in the " +
                what);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw Error(file.string() + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw Error(file.string() + ": YAML: " + e.msg);
  }
  checkKeys(file, root, "");
  return root;
}

void fail(const std::filesystem::path& file, const YAML::Node& node, const std::string& field,
          const std::string& expected) {
  // A field that is absent has no node (and no line): say that it is missing.
  const int line = node.IsDefined() ? lineOf(node) : 0;
  const std::string where = line > 0 ? ":" + std::to_string(line) : "";
  throw Error(file.string() + where + ": " + field + ": expected " + expected +
              (node.IsDefined() ? "" : " (missing)"));
}

Reader::Reader(std::filesystem::path file, Origin origin)
    : file_(std::move(file)), origin_(std::move(origin)) {}

void Reader::fail(const YAML::Node& n, const std::string& field,
                  const std::string& expected) const {
  if (origin_) {
    if (const auto from = origin_(field))
      throw Error(file_.string() + ": " + *from + ": " + field + ": expected " + expected);
  }
  yaml::fail(file_, n, field, expected);
}

std::string Reader::where(const YAML::Node& n, const std::string& field) const {
  if (origin_) {
    if (const auto from = origin_(field)) return file_.string() + ": " + *from + ": " + field;
  }
  const int line = n.IsDefined() ? lineOf(n) : 0;
  return file_.string() + (line > 0 ? ":" + std::to_string(line) : "") + ": " + field;
}

std::uint64_t Reader::seed(const YAML::Node& n, const std::string& field) const {
  if (!n || !n.IsScalar()) fail(n, field, "a whole number from 0 to 2^53");
  const auto v = parseSeed(n.Scalar());
  if (!v) fail(n, field, "a whole number from 0 to 2^53");
  return *v;
}

double Reader::number(const YAML::Node& n, const std::string& field) const {
  double v = 0.0;
  try {
    if (!n || !n.IsScalar()) fail(n, field, "a number");
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(n, field, "a number");
  }
  if (!std::isfinite(v)) fail(n, field, "a finite number");  // NaN and inf reach no model
  return v;
}

double Reader::positive(const YAML::Node& n, const std::string& field) const {
  const double v = number(n, field);
  if (!(v > 0.0)) fail(n, field, "a positive number");
  return v;
}

double Reader::positive(const YAML::Node& n, const std::string& field, double max,
                        const std::string& unit) const {
  const double v = positive(n, field);
  if (v > max) {
    char b[32];
    std::snprintf(b, sizeof(b), "%g", max);
    fail(n, field, "a positive number at most " + std::string(b) + " " + unit);
  }
  return v;
}

int Reader::integer(const YAML::Node& n, const std::string& field, int lo, int hi) const {
  const double v = number(n, field);
  if (v < lo || v > hi || v != std::floor(v))
    fail(n, field, "an integer " + std::to_string(lo) + " to " + std::to_string(hi));
  return static_cast<int>(v);
}

std::int64_t Reader::integer(const YAML::Node& n, const std::string& field) const {
  const double v = number(n, field);
  if (v != std::floor(v) || std::abs(v) > 9e15) fail(n, field, "an integer");
  return static_cast<std::int64_t>(v);
}

bool Reader::boolean(const YAML::Node& n, const std::string& field) const {
  try {
    if (n && n.IsScalar()) return n.as<bool>();
  } catch (const YAML::Exception&) {
  }
  fail(n, field, "true or false");
}

std::string Reader::text(const YAML::Node& n, const std::string& field) const {
  if (!n || !n.IsScalar() || n.as<std::string>().empty()) fail(n, field, "a non-empty string");
  auto s = n.as<std::string>();
  if (!isUtf8(s)) fail(n, field, "UTF-8 text (an escape gave other bytes)");
  return s;
}

void Reader::keys(const YAML::Node& n, const std::string& where,
                  const std::set<std::string>& keys) const {
  if (!n.IsDefined() || !n.IsMap()) fail(n, where, "a mapping");
  onlyKeys(n, where, keys);
}

void Reader::onlyKeys(const YAML::Node& n, const std::string& where,
                      const std::set<std::string>& keys) const {
  if (!n.IsDefined() || n.IsNull()) return;  // absent or empty: no keys
  if (!n.IsMap()) fail(n, where, "a mapping");
  for (const auto& kv : n) {
    if (!kv.first.IsScalar()) fail(kv.first, where, "plain keys");
    const auto k = kv.first.as<std::string>();
    if (keys.count(k) == 0) fail(kv.first, where + "." + k, "one of the known keys (unknown key)");
  }
}

}  // namespace avsa::yaml
