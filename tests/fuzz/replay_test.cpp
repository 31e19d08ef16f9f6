// Every input of the committed fuzz corpora (seeds, and every crash libFuzzer ever found) runs
// through its target in the normal suite: each must end as valid input or avsa::Error (exit 1),
// never another exception (exit 3) or a crash.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fuzz_targets.hpp"

namespace {

namespace fs = std::filesystem;

class FuzzCorpus : public testing::TestWithParam<std::string> {};

TEST_P(FuzzCorpus, EveryInputIsValidOrBadInputNeverABug) {
  const auto target = avsa::fuzz::target(GetParam());
  ASSERT_NE(target, nullptr);
  const fs::path dir = fs::path(AVSA_FUZZ_CORPUS) / GetParam();
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW(target(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
    ++n;
  }
  EXPECT_GE(n, 3) << "a corpus of at least three seeds";
}

INSTANTIATE_TEST_SUITE_P(Readers, FuzzCorpus,
                         testing::Values("wav", "scenario", "knowledge", "object_model", "replay",
                                         "visca", "modbus", "sweep", "set", "midi"));

}  // namespace
