// The one YAML reader of every avsa file format: errors name the file, the line and the field,
// or the override a value came from.
#include "avsa/common/yaml_reader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "../support/temp_dir.hpp"
#include "avsa/common/error.hpp"

namespace avsa::yaml {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path writeFile(const std::string& name, const std::string& text) {
  const fs::path p = test::processTempDir("avsa_yaml_reader") / name;
  std::ofstream(p) << text;
  return p;
}

/// The message of the avsa::Error that `f` throws ("" when it throws none).
template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(YamlReader, AWrongValueIsNamedByFileLineAndField) {
  const auto file = writeFile("a.yaml", "a: 1\nb:\n  c: text\n  d: 7\n");
  const auto root = load(file, "test file");
  const Reader r(file);
  EXPECT_EQ(r.number(root["a"], "a"), 1.0);
  EXPECT_EQ(errorOf([&] { (void)r.number(root["b"]["c"], "b.c"); }),
            file.string() + ":3: b.c: expected a number");
  EXPECT_EQ(errorOf([&] { (void)r.integer(root["b"]["d"], "b.d", 0, 5); }),
            file.string() + ":4: b.d: expected an integer 0 to 5");
  EXPECT_EQ(errorOf([&] { (void)r.positive(root["b"]["d"], "b.d", 2.5, "m"); }),
            file.string() + ":4: b.d: expected a positive number at most 2.5 m");
  EXPECT_EQ(errorOf([&] { (void)r.text(root["e"], "e"); }),
            file.string() + ": e: expected a non-empty string (missing)");
}

TEST(YamlReader, KeysAreCheckedAndTheUnknownOneNamed) {
  const auto file = writeFile("k.yaml", "x: 1\ny:\n  z: 2\n  w: 3\n");
  const auto root = load(file, "test file");
  const Reader r(file);
  r.keys(root["y"], "y", {"z", "w"});
  EXPECT_EQ(errorOf([&] { r.keys(root["y"], "y", {"z"}); }),
            file.string() + ":4: y.w: expected one of the known keys (unknown key)");
  EXPECT_EQ(errorOf([&] { r.keys(root["x"], "x", {"z"}); }),
            file.string() + ":1: x: expected a mapping");
  // An absent section is an empty one for onlyKeys, a missing mapping for keys.
  r.onlyKeys(root["absent"], "absent", {"z"});
  EXPECT_THAT(errorOf([&] { r.keys(root["absent"], "absent", {"z"}); }),
              HasSubstr("absent: expected a mapping (missing)"));
}

TEST(YamlReader, AValueFromAnOverrideIsNamedByItsOrigin) {
  const auto file = writeFile("o.yaml", "a: 1\nb: 2\n");
  const auto root = load(file, "test file");
  const Reader r(file, [](const std::string& field) -> std::optional<std::string> {
    if (field == "b") return "--set b=two";
    return std::nullopt;
  });
  EXPECT_EQ(errorOf([&] { r.fail(root["b"], "b", "a number"); }),
            file.string() + ": --set b=two: b: expected a number");
  EXPECT_EQ(errorOf([&] { r.fail(root["a"], "a", "a number"); }),
            file.string() + ":1: a: expected a number");
}

TEST(YamlReader, IntegersBooleansAndNonFiniteNumbers) {
  const auto file = writeFile("n.yaml", "i: 9000000000000000\nj: 1.5\nk: .inf\nt: true\nu: 3\n");
  const auto root = load(file, "test file");
  const Reader r(file);
  EXPECT_EQ(r.integer(root["i"], "i"), 9000000000000000LL);
  EXPECT_EQ(errorOf([&] { (void)r.integer(root["j"], "j"); }),
            file.string() + ":2: j: expected an integer");
  EXPECT_EQ(errorOf([&] { (void)r.number(root["k"], "k"); }),
            file.string() + ":3: k: expected a finite number");
  EXPECT_TRUE(r.boolean(root["t"], "t"));
  EXPECT_EQ(errorOf([&] { (void)r.boolean(root["u"], "u"); }),
            file.string() + ":5: u: expected true or false");
}

TEST(YamlReader, LoadRefusesRepeatedKeysAndTextThatIsNotUtf8) {
  const auto twice = writeFile("twice.yaml", "a: 1\nb: 2\na: 3\n");
  EXPECT_EQ(errorOf([&] { (void)load(twice, "test file"); }),
            twice.string() + ":3: a: expected each key once in a mapping (also at line 1)");
  const auto latin1 = writeFile("latin1.yaml", "a: 1\nb: caf\xe9\n");
  EXPECT_EQ(errorOf([&] { (void)load(latin1, "test file"); }),
            latin1.string() + ":2: expected UTF-8 text in the test file");
  EXPECT_EQ(errorOf([&] { (void)load(twice.parent_path() / "none.yaml", "test file"); }),
            (twice.parent_path() / "none.yaml").string() + ": cannot read the test file");
}

// RFC 3629's table: each sequence's first and second bytes.
TEST(YamlReader, Utf8IsCheckedByRfc3629sRangesAndEscapesCannotSlipOtherBytesIn) {
  EXPECT_TRUE(isUtf8("plain, \xC3\xA9, \xE2\x82\xAC, \xF0\x9F\x98\x80, \xF4\x8F\xBF\xBF"));
  EXPECT_FALSE(isUtf8("\xC0\xAF"));          // overlong '/'
  EXPECT_FALSE(isUtf8("\xE0\x8C\x9A"));      // overlong 3-byte form (a fuzzer's find)
  EXPECT_FALSE(isUtf8("\xED\xA0\x80"));      // U+D800, a surrogate
  EXPECT_FALSE(isUtf8("\xF0\x8F\xBF\xBF"));  // overlong 4-byte form
  EXPECT_FALSE(isUtf8("\xF4\x90\x80\x80"));  // above U+10FFFF
  EXPECT_FALSE(isUtf8("\xE2\x82"));          // cut short
  // A file with the fuzzer's overlong form on line 2 is refused by load(), naming the line
  // (it passed the looser check before and reached the JSON writer of a sweep plan).
  const auto f = writeFile("overlong.yaml", "a: 1\nname: \"o\xE0\x8C\x9Ao\"\n");
  try {
    (void)load(f, "test file");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("overlong.yaml:2: expected UTF-8 text"));
  }
}

}  // namespace
}  // namespace avsa::yaml
