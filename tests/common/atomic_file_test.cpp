#include "avsa/common/atomic_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "avsa/common/error.hpp"

namespace avsa {
namespace {

namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("avsa_atomic_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::size_t entries(const fs::path& dir) {
  return static_cast<std::size_t>(
      std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

TEST(AtomicFile, WritesAndReplacesWholeFiles) {
  const fs::path dir = freshDir("replace");
  writeFileAtomically(dir / "a.txt", std::string_view("first"));
  EXPECT_EQ(slurp(dir / "a.txt"), "first");
  writeFileAtomically(dir / "a.txt", std::string_view("second, longer"));
  EXPECT_EQ(slurp(dir / "a.txt"), "second, longer");
  EXPECT_EQ(entries(dir), 1u);  // no temporary file left behind
  fs::remove_all(dir);
}

TEST(AtomicFile, FailedWriteNamesThePathAndLeavesNothingBehind) {
  const fs::path dir = freshDir("fail");
  // The target is an existing directory: the final rename must fail.
  fs::create_directories(dir / "taken" / "inner");
  try {
    writeFileAtomically(dir / "taken", std::string_view("data"));
    FAIL() << "expected avsa::Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr((dir / "taken").string()));
  }
  EXPECT_TRUE(fs::is_directory(dir / "taken" / "inner"));
  EXPECT_EQ(entries(dir), 1u);
  EXPECT_THROW(writeFileAtomically(dir / "missing" / "x.txt", std::string_view("data")), Error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace avsa
